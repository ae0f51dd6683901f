// ROS map_server maps: the map.yaml metadata and the occupancy grid it describes, converted exactly
// as ROS 1 map_server's image loader does.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "worlds/geometry.h"
#include "worlds/image_io.h"

namespace aplnav {

enum class MapMode { kTrinary, kScale, kRaw };

// The fields of a map_server map.yaml.
struct MapMetadata {
  std::string yaml_path;        // the map.yaml itself
  std::string image_path;       // resolved against the YAML's folder
  double resolution_m = 0.0;    // cell size [m]
  Vec2 origin_m = Vec2::Zero(); // position of the lower-left pixel's lower-left corner [m]
  double origin_yaw_rad = 0.0;  // the grid's turn about origin_m, counter-clockwise [rad]
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
  // fields beside map_server's seven, which it and aplnav ignore ("file:line:col: ..."); a field that
  // looks like a misspelt one of the seven is an error instead
  std::vector<std::string> warnings;
};

// An occupancy grid in map_server's OccupancyGrid convention: 0 free, 100 occupied, -1 unknown,
// 1..99 intermediate (scale mode); raw mode keeps the grey value cast to int8 as map_server does.
// Cell (0, 0) is the lower-left cell: row 0 is the bottom row of the image. The grid lies in the map
// frame as its map.yaml places it: from `origin` and turned by `yaw` about it (MapRect); every point
// this class takes or gives is in the map frame, and grid_coords() are metres along the grid's axes.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(int width, int height, double resolution_m, Vec2 origin_m, std::vector<std::int8_t> data,
                double yaw_rad = 0.0);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_m_; }  // [m]
  const Vec2& origin() const { return origin_m_; }     // [m], map frame
  double yaw() const { return yaw_rad_; }              // [rad]
  // The rectangle the grid covers in the map frame.
  MapRect rect() const { return MapRect{origin_m_, yaw_rad_, Vec2(width_m(), height_m())}; }
  // A map point in metres along the grid's axes from the origin.
  Vec2 grid_coords(const Vec2& p) const { return rect().to_grid(p); }
  double width_m() const { return width_ * resolution_m_; }
  double height_m() const { return height_ * resolution_m_; }
  const std::vector<std::int8_t>& data() const { return data_; }

  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  std::int8_t at(int ix, int iy) const { return data_[static_cast<std::size_t>(iy) * width_ + ix]; }
  // Centre of a cell [m], map frame.
  Vec2 cell_center(int ix, int iy) const {
    return rect().to_map(Vec2((ix + 0.5) * resolution_m_, (iy + 0.5) * resolution_m_));
  }
  // Cell containing the map point p; may be out of bounds.
  void cell_of(const Vec2& p, int& ix, int& iy) const;
  // The cells spanned by a set of map points: their bounding box along the grid's axes, clamped to
  // the grid; x1 < x0 when it misses the grid.
  void cell_bounds(const std::vector<Vec2>& points, int& x0, int& y0, int& x1, int& y1) const;
  // True if p lies within the map's rectangle.
  bool contains(const Vec2& p) const;

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.0;
  Vec2 origin_m_ = Vec2::Zero();
  double yaw_rad_ = 0.0;
  std::vector<std::int8_t> data_;
};

// Reads and validates a map.yaml (image, resolution, origin, negate, thresholds, mode).
// @throws InputError naming the file and field for a missing file, a YAML syntax error, a missing
//   or non-numeric field, resolution <= 0, thresholds outside [0, 1] or free_thresh >= occupied_thresh,
//   an unknown mode or a non-finite origin.
MapMetadata load_map_metadata(const std::string& yaml_path);
// The same from the text of a map.yaml at `yaml_path` (which names it in messages and resolves the image).
MapMetadata parse_map_metadata(const std::string& text, const std::string& yaml_path);

// Converts an image to an occupancy grid exactly as the map server of `convention` does. The two
// differ (MapConvention in worlds/image_io.h): in scale mode ROS 1 gives 1 + 98 ratio (truncated) and
// Nav2 rint(100 ratio); in raw mode ROS 1 keeps the negated grey value cast to int8, Nav2 the grey
// value when it is 0..100 and -1 otherwise; in trinary mode an image with alpha averages it in with
// its colour channels in both, as grey + alpha (ROS 1) or as R, G, B + alpha (Nav2).
OccupancyGrid image_to_grid(const Image& image, const MapMetadata& meta,
                            MapConvention convention = MapConvention::kRos1);

// load_map_metadata + read_image + image_to_grid.
// @throws InputError for any problem with the YAML or the image.
OccupancyGrid load_map(const std::string& yaml_path, MapMetadata* meta_out = nullptr,
                       MapConvention convention = MapConvention::kRos1);

// Writes the grid as CSV in OccupancyGrid convention, one line per row, bottom row first.
// @throws InputError if the file cannot be written.
void write_grid_csv(const OccupancyGrid& grid, const std::string& path);

const char* to_string(MapMode mode);

}  // namespace aplnav
