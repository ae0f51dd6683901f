// Implementation of map_server map loading.
#include "worlds/occupancy_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "worlds/image_io.h"
#include "worlds/errors.h"
#include "worlds/yaml_io.h"

namespace aplnav {
namespace {

// sane ranges of a map.yaml's numbers: cells of 1 mm to 100 m, origins within 10000 km
constexpr double kMinResolutionM = 1e-3;
constexpr double kMaxResolutionM = 100.0;
constexpr double kMaxOriginM = 1e7;

}  // namespace

OccupancyGrid::OccupancyGrid(int width, int height, double resolution_m, Vec2 origin_m,
                             std::vector<std::int8_t> data, double yaw_rad)
    : width_(width),
      height_(height),
      resolution_m_(resolution_m),
      origin_m_(origin_m),
      yaw_rad_(yaw_rad),
      data_(std::move(data)) {
  APLNAV_DEMAND(data_.size() == static_cast<std::size_t>(width) * height);
  APLNAV_DEMAND(std::isfinite(yaw_rad));
}

void OccupancyGrid::cell_of(const Vec2& p, int& ix, int& iy) const {
  const Vec2 q = grid_coords(p);
  // clamped far outside, so that the int conversion is defined for any point
  const double fx = std::clamp(std::floor(q.x() / resolution_m_), -1e9, 1e9);
  const double fy = std::clamp(std::floor(q.y() / resolution_m_), -1e9, 1e9);
  ix = std::isnan(fx) ? -1 : static_cast<int>(fx);
  iy = std::isnan(fy) ? -1 : static_cast<int>(fy);
}

void OccupancyGrid::cell_bounds(const std::vector<Vec2>& points, int& x0, int& y0, int& x1, int& y1) const {
  x0 = y0 = 0;
  x1 = y1 = -1;
  if (points.empty()) return;
  Vec2 lo = grid_coords(points.front()), hi = lo;
  for (const Vec2& p : points) {
    const Vec2 q = grid_coords(p);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  int ax = 0, ay = 0, bx = 0, by = 0;
  cell_of(rect().to_map(lo), ax, ay);
  cell_of(rect().to_map(hi), bx, by);
  x0 = std::max(0, std::min(ax, bx));
  y0 = std::max(0, std::min(ay, by));
  x1 = std::min(width_ - 1, std::max(ax, bx));
  y1 = std::min(height_ - 1, std::max(ay, by));
}

bool OccupancyGrid::contains(const Vec2& p) const { return rect().contains(p); }

const char* to_string(MapMode mode) {
  switch (mode) {
    case MapMode::kTrinary: return "trinary";
    case MapMode::kScale: return "scale";
    case MapMode::kRaw: return "raw";
  }
  return "?";
}

namespace {

// Levenshtein distance (insertions, deletions, substitutions), for "did you mean"
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string lower_case(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

MapMetadata map_metadata(const YamlDoc& doc) {
  const std::string& yaml_path = doc.path;
  const YAML::Node& root = require_map(doc, doc.root, "the map description");
  // map_server reads these seven and ignores anything else. A misspelt optional field (`mdoe: scale`)
  // would silently give another grid, so a field within two edits of one of them (or equal but for
  // case) is an error; other fields (a tool's own, `map_id: 3`) are ignored as map_server does, with
  // a warning, since real maps carry them.
  MapMetadata meta;
  static const std::vector<std::string> kFields = {"image",  "resolution",      "origin",     "negate",
                                                   "occupied_thresh", "free_thresh", "mode"};
  for (const auto& entry : root) {
    if (!entry.first.IsScalar()) {
      throw InputError(where(doc, entry.first) + ": the map has a list or mapping as a field name; fields are "
                       "written `name: value`");
    }
    const std::string key = entry.first.Scalar();
    if (std::find(kFields.begin(), kFields.end(), key) != kFields.end()) continue;
    for (const std::string& f : kFields) {
      if (edit_distance(lower_case(key), f) <= 2) {
        throw InputError(where(doc, entry.first) + ": the map has unknown field '" + key + "'; did you mean '" + f +
                         "'? (map_server's fields: image, resolution, origin, negate, occupied_thresh, free_thresh, "
                         "mode)");
      }
    }
    meta.warnings.push_back(where(doc, entry.first) + ": field '" + key +
                            "' is not one of map_server's and is ignored");
  }
  meta.yaml_path = yaml_path;

  // image, resolved against the folder of the YAML file as map_server does
  const std::string image = read_string(doc, require_field(doc, root, "image", "the map"), "image");
  std::filesystem::path image_path(image);
  if (image_path.is_relative()) image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  meta.image_path = image_path.lexically_normal().string();

  // resolution and origin
  const YAML::Node res = require_field(doc, root, "resolution", "the map");
  meta.resolution_m = read_double(doc, res, "resolution");
  if (meta.resolution_m <= 0) {
    throw InputError(where(doc, res) + ": resolution must be a positive cell size in metres, found " +
                     res.Scalar());
  }
  if (meta.resolution_m < kMinResolutionM || meta.resolution_m > kMaxResolutionM) {
    throw InputError(where(doc, res) + ": resolution " + res.Scalar() +
                     " m per cell lies outside 0.001..100 m; the cell size is in metres (e.g. 0.05)");
  }
  const YAML::Node origin = require_field(doc, root, "origin", "the map");
  if (!origin.IsSequence() || origin.size() != 3) {
    throw InputError(where(doc, origin) + ": origin must be [x, y, yaw] (metres, metres, radians)");
  }
  meta.origin_m = Vec2(read_double(doc, origin[0], "origin x"), read_double(doc, origin[1], "origin y"));
  for (int k = 0; k < 2; ++k) {
    if (std::abs(meta.origin_m[k]) > kMaxOriginM) {
      throw InputError(where(doc, origin[k]) + ": origin " + (k == 0 ? "x " : "y ") + origin[k].Scalar() +
                       " m lies farther than 10000 km from the map frame's origin; give the map's own origin");
    }
  }
  // the yaw turns the grid about the origin (Nav2 puts it into the OccupancyGrid's origin pose); it is in
  // radians, so a value beyond a full turn is most likely degrees
  meta.origin_yaw_rad = read_double(doc, origin[2], "origin yaw");
  if (std::abs(meta.origin_yaw_rad) > 2 * M_PI) {
    throw InputError(where(doc, origin[2]) + ": origin yaw " + origin[2].Scalar() +
                     " lies outside [-2 pi, 2 pi]; the yaw is in radians (e.g. 1.5708 for 90 degrees)");
  }

  // negate and thresholds
  if (root["negate"].IsDefined()) {
    const YAML::Node n = root["negate"];
    int v = 0;
    bool b = false;
    if (YAML::convert<int>::decode(n, v) && (v == 0 || v == 1)) {
      meta.negate = v == 1;
    } else if (YAML::convert<bool>::decode(n, b)) {
      meta.negate = b;
    } else {
      throw InputError(where(doc, n) + ": negate must be 0 or 1, found '" + n.Scalar() + "'");
    }
  } else {
    throw InputError(where(doc, root) + ": the map has no field 'negate', which map_server requires (0 or 1)");
  }
  const YAML::Node occ = require_field(doc, root, "occupied_thresh", "the map");
  const YAML::Node fre = require_field(doc, root, "free_thresh", "the map");
  meta.occupied_thresh = read_double(doc, occ, "occupied_thresh");
  meta.free_thresh = read_double(doc, fre, "free_thresh");
  for (const auto& [node, value, name] :
       {std::tuple{occ, meta.occupied_thresh, "occupied_thresh"}, std::tuple{fre, meta.free_thresh, "free_thresh"}}) {
    if (value < 0.0 || value > 1.0) {
      throw InputError(where(doc, node) + ": " + name + " must lie in [0, 1], found " + node.Scalar());
    }
  }
  if (meta.free_thresh >= meta.occupied_thresh) {
    throw InputError(where(doc, fre) + ": free_thresh (" + fre.Scalar() +
                     ") must be below occupied_thresh (" + occ.Scalar() + ")");
  }

  // mode, trinary unless given
  if (root["mode"].IsDefined()) {
    const std::string mode = read_string(doc, root["mode"], "mode");
    if (mode == "trinary") meta.mode = MapMode::kTrinary;
    else if (mode == "scale") meta.mode = MapMode::kScale;
    else if (mode == "raw") meta.mode = MapMode::kRaw;
    else {
      throw InputError(where(doc, root["mode"]) + ": unknown mode '" + mode +
                       "'; expected trinary, scale or raw");
    }
  }
  return meta;
}

}  // namespace

MapMetadata load_map_metadata(const std::string& yaml_path) { return map_metadata(load_yaml_file(yaml_path)); }

MapMetadata parse_map_metadata(const std::string& text, const std::string& yaml_path) {
  return map_metadata(parse_yaml_text(text, yaml_path));
}

namespace {

// One cell's value as ROS 1 map_server (map_server/src/image_loader.cpp) computes it.
std::int8_t ros1_cell(const std::uint8_t* p, int n_channels, bool has_alpha, const MapMetadata& meta) {
  // trinary mode averages the alpha channel in with the colours; the other modes leave it out
  const int avg_channels = (meta.mode == MapMode::kTrinary || !has_alpha) ? n_channels : n_channels - 1;
  int color_sum = 0;
  for (int k = 0; k < avg_channels; ++k) color_sum += p[k];
  double color_avg = color_sum / static_cast<double>(avg_channels);
  // map_server takes the last channel as alpha whenever there is more than one channel
  const int alpha = n_channels == 1 ? 1 : p[n_channels - 1];
  if (meta.negate) color_avg = 255 - color_avg;
  if (meta.mode == MapMode::kRaw) return static_cast<std::int8_t>(static_cast<int>(color_avg));
  const double occ = (255 - color_avg) / 255.0;
  if (occ > meta.occupied_thresh) return 100;
  if (occ < meta.free_thresh) return 0;
  if (meta.mode == MapMode::kTrinary || alpha < 1.0) return -1;
  const double ratio = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
  return static_cast<std::int8_t>(1 + 98 * ratio);
}

// One cell's value as Nav2's map_server (nav2_map_server/src/map_io.cpp) computes it: from the red,
// green and blue samples (a grey image has all three equal), alpha averaged in only in trinary mode,
// and scale mode marking every pixel that is not fully opaque unknown.
std::int8_t nav2_cell(const std::uint8_t* p, int n_channels, bool has_alpha, const MapMetadata& meta) {
  const int colours = n_channels >= 3 ? 3 : 1;
  const int alpha = has_alpha ? p[n_channels - 1] : 255;
  double sum = colours == 3 ? p[0] + p[1] + p[2] : 3.0 * p[0];
  int count = 3;
  if (meta.mode == MapMode::kTrinary && has_alpha) {
    sum += alpha;
    ++count;
  }
  const double shade = sum / count / 255.0;
  const double occ = meta.negate ? shade : 1.0 - shade;
  switch (meta.mode) {
    case MapMode::kTrinary:
      if (meta.occupied_thresh < occ) return 100;
      if (occ < meta.free_thresh) return 0;
      return -1;
    case MapMode::kScale:
      if (alpha != 255) return -1;
      if (meta.occupied_thresh < occ) return 100;
      if (occ < meta.free_thresh) return 0;
      return static_cast<std::int8_t>(
          std::rint((occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh) * 100.0));
    case MapMode::kRaw: {
      const double v = std::round(shade * 255);
      return v >= 0 && v <= 100 ? static_cast<std::int8_t>(v) : std::int8_t{-1};
    }
  }
  return -1;
}

// Image row j of `header` into grid row h - j - 1 of `data` (the grid starts at the bottom).
void convert_row(const ImageHeader& header, int j, const std::uint8_t* row, const MapMetadata& meta,
                 MapConvention convention, std::vector<std::int8_t>& data) {
  const int w = header.width;
  std::int8_t* out = data.data() + static_cast<std::size_t>(header.height - j - 1) * w;
  for (int i = 0; i < w; ++i) {
    const std::uint8_t* p = row + static_cast<std::size_t>(i) * header.channels;
    out[i] = convention == MapConvention::kNav2 ? nav2_cell(p, header.channels, header.has_alpha, meta)
                                                : ros1_cell(p, header.channels, header.has_alpha, meta);
  }
}

}  // namespace

OccupancyGrid image_to_grid(const Image& image, const MapMetadata& meta, MapConvention convention) {
  const ImageHeader header{image.width, image.height, image.channels, image.has_alpha};
  std::vector<std::int8_t> data(static_cast<std::size_t>(image.width) * image.height);
  for (int j = 0; j < image.height; ++j) convert_row(header, j, image.pixel(0, j), meta, convention, data);
  return OccupancyGrid(image.width, image.height, meta.resolution_m, meta.origin_m, std::move(data),
                       meta.origin_yaw_rad);
}

OccupancyGrid load_map(const std::string& yaml_path, MapMetadata* meta_out, MapConvention convention) {
  const MapMetadata meta = load_map_metadata(yaml_path);
  std::error_code ec;  // a name the file system refuses (too long) is an input error too
  if (!std::filesystem::exists(meta.image_path, ec)) {
    throw InputError(yaml_path + ": image '" + meta.image_path + "' does not exist" +
                     (ec ? " (" + ec.message() + ")" : ""));
  }
  if (!std::filesystem::is_regular_file(meta.image_path, ec)) {
    throw InputError(yaml_path + ": image '" + meta.image_path + "' is " +
                     (std::filesystem::is_directory(meta.image_path, ec) ? "a folder" : "not a regular file") +
                     "; 'image' names the map's picture (PGM, PNG, ...) relative to this file");
  }
  // row by row into the grid, so that the load holds the grid and a few rows, not the decoded image
  // as well (which has up to four bytes a cell); an interlaced PNG holds one byte a cell besides the grid
  ImageHeader header;
  std::vector<std::int8_t> data;
  read_image_rows(
      meta.image_path, convention,
      [&](const ImageHeader& h) {
        header = h;
        data.resize(static_cast<std::size_t>(h.width) * h.height);
      },
      [&](int j, const std::uint8_t* row) {
        if (header.reduced) {
          // already cells (an interlaced PNG, reduced pixel by pixel below)
          std::memcpy(data.data() + static_cast<std::size_t>(header.height - j - 1) * header.width, row,
                      static_cast<std::size_t>(header.width));
        } else {
          convert_row(header, j, row, meta, convention, data);
        }
      },
      // an interlaced PNG, held as cells rather than pixels until its last pass
      [&](const std::uint8_t* p) {
        const std::int8_t cell = convention == MapConvention::kNav2 ? nav2_cell(p, header.channels, header.has_alpha, meta)
                                                                    : ros1_cell(p, header.channels, header.has_alpha, meta);
        return static_cast<std::uint8_t>(cell);
      });
  if (meta_out) *meta_out = meta;
  return OccupancyGrid(header.width, header.height, meta.resolution_m, meta.origin_m, std::move(data),
                       meta.origin_yaw_rad);
}

void write_grid_csv(const OccupancyGrid& grid, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write file");
  std::string line;
  for (int iy = 0; iy < grid.height(); ++iy) {
    line.clear();
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (ix) line.push_back(',');
      line += std::to_string(static_cast<int>(grid.at(ix, iy)));
    }
    line.push_back('\n');
    out << line;
  }
  if (!out) throw InputError(path + ": write failed");
}

}  // namespace aplnav
