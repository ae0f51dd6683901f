// The skeleton world.yaml of `aplnav world init` (see world_init.h).
#include "worlds/world_init.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "worlds/errors.h"
#include "worlds/input_file.h"
#include "worlds/yaml_io.h"

namespace fs = std::filesystem;

namespace aplnav {
namespace {

// Free space a cell needs around it to be a place for an example area: the default robot's radius
// (0.3 m, `--radius`) and a margin, so that the examples' points of interest snap to the lattice.
constexpr double kRobotRoomM = 0.35;
// The examples' largest half side [m]: 2 m squares, a size that reads well on a site's map.
constexpr double kMaxHalfSideM = 1.0;
// Rounding of the coordinates written [m], and the margin kept for it.
constexpr double kRoundM = 0.01;

// One example per kind: its id, its display name and whether it is a task endpoint or impassable, as in the study's
// facility (docks, storage, parking and work areas are endpoints; the assembly line is impassable).
struct ExampleKind {
  AreaKind kind;
  const char* id;
  const char* name;
  bool endpoint;
  bool impassable;
  const char* note;
};
constexpr std::array<ExampleKind, 7> kExamples{{
    {AreaKind::kHighPedestrianTraffic, "corridor_1", "Corridor 1", false, false, "a corridor where many people walk"},
    {AreaKind::kLoadingDock, "dock_1", "Loading dock 1", true, false, "a loading dock: a task endpoint"},
    {AreaKind::kStorage, "storage_1", "Storage 1", true, false, "storage racks: a task endpoint"},
    {AreaKind::kRobotParkingCharging, "parking_1", "Robot parking 1", true, false, "robot parking and charging: a task endpoint"},
    {AreaKind::kHumanWorkArea, "work_1", "Work area 1", true, false, "a work area: a task endpoint"},
    {AreaKind::kHumanBreakArea, "break_1", "Break room 1", false, false, "a break room"},
    {AreaKind::kAssemblyLine, "line_1", "Assembly line 1", false, true, "an assembly line: robots may never enter"},
}};

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  // no "-0.00"
  if (std::strcmp(buf, "-0.00") == 0) return "0.00";
  return buf;
}

double round_to(double v, double step) { return std::round(v / step) * step; }

// A YAML scalar as text, quoted where YAML needs it.
std::string yaml_scalar(const std::string& s) {
  YAML::Emitter e;
  e << s;
  return e.c_str();
}

// The free square around every cell: the chessboard distance in cells to the nearest cell a robot may
// not occupy (or to outside the grid), so that every cell less than that many cells away is free.
std::vector<int> free_distance(const World& w) {
  const OccupancyGrid& g = w.grid;
  const int width = g.width(), height = g.height();
  const std::size_t n = static_cast<std::size_t>(width) * height;
  constexpr int kFar = std::numeric_limits<int>::max();
  std::vector<int> d(n, kFar);
  std::vector<int> queue;
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) {
      if (!w.traversable(ix, iy)) {
        d[static_cast<std::size_t>(iy) * width + ix] = 0;
        queue.push_back(iy * width + ix);
      }
    }
  }
  // breadth first from every blocked cell, 8-connected
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int c = queue[q];
    const int cx = c % width, cy = c / width;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy;
        if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
        const int k = ny * width + nx;
        if (d[k] == kFar) {
          d[k] = d[c] + 1;
          queue.push_back(k);
        }
      }
    }
  }
  // outside the grid is blocked too
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) {
      const int border = std::min({ix + 1, iy + 1, width - ix, height - iy});
      int& v = d[static_cast<std::size_t>(iy) * width + ix];
      v = std::min(v, border);
    }
  }
  return d;
}

// The free space around a cell at free distance d: a square of this half side [m] along the grid's
// axes about its centre.
double free_half_side(int d, double resolution) { return d > 0 ? (d - 0.5) * resolution : 0.0; }

// 4-connected components of the cells in `mask`: labels (-1 outside the mask) and their sizes.
std::vector<int> components(const std::vector<std::uint8_t>& mask, int width, int height, std::vector<long long>& sizes) {
  const std::size_t n = mask.size();
  std::vector<int> label(n, -1);
  std::vector<int> queue;
  sizes.clear();
  for (std::size_t start = 0; start < n; ++start) {
    if (!mask[start] || label[start] >= 0) continue;
    const int l = static_cast<int>(sizes.size());
    sizes.push_back(0);
    queue.assign(1, static_cast<int>(start));
    label[start] = l;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int c = queue[q];
      ++sizes[l];
      const int cx = c % width, cy = c / width;
      const int nbr[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
      for (const auto& nb : nbr) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= width || nb[1] >= height) continue;
        const int k = nb[1] * width + nb[0];
        if (mask[k] && label[k] < 0) {
          label[k] = l;
          queue.push_back(k);
        }
      }
    }
  }
  return label;
}

// The map as a world without areas, as `world check` loads a bare map.yaml.
World load_map_world(const std::string& map_yaml, const WorldInitOptions& options) {
  reject_non_regular_file(map_yaml, "map");
  std::error_code ec;
  if (!fs::exists(map_yaml, ec)) {
    throw InputError("map '" + map_yaml + "' does not exist; world init takes a ROS map_server map.yaml");
  }
  const YamlDoc doc = load_yaml_file(map_yaml);
  if (doc.root.IsMap() && (doc.root["map"].IsDefined() || doc.root["areas"].IsDefined())) {
    throw InputError(map_yaml + " is a world.yaml (it has '" + std::string(doc.root["map"].IsDefined() ? "map" : "areas") +
                     "'), not a map; world init takes the ROS map.yaml a world is built on");
  }
  World w;
  w.grid = load_map(map_yaml, &w.map);
  w.name = fs::path(map_yaml).stem().string();
  w.dir = fs::path(map_yaml).parent_path().string();
  w.unknown_is_obstacle = options.unknown_is_obstacle;
  w.finalize();
  return w;
}

// The world's name: the map's file name, or its folder's when the file is just "map.yaml".
std::string world_name(const std::string& map_yaml) {
  const fs::path p = fs::absolute(map_yaml).lexically_normal();
  const std::string stem = p.stem().string();
  if (stem == "map" && !p.parent_path().filename().empty()) return p.parent_path().filename().string();
  return stem;
}

// The map as world.yaml at `out_path` names it: relative to its folder when the two share a folder
// below the root (a world beside its map, or in a sibling folder), else absolute.
std::string map_reference(const std::string& map_yaml, const std::string& out_path) {
  const fs::path map = fs::absolute(map_yaml).lexically_normal();
  const fs::path dir = fs::absolute(out_path).lexically_normal().parent_path();
  auto m = map.begin(), d = dir.begin();
  int shared = 0;
  for (; m != map.end() && d != dir.end() && *m == *d; ++m, ++d) ++shared;
  const fs::path rel = map.lexically_relative(dir);
  return shared <= 1 || rel.empty() ? map.string() : rel.string();
}

}  // namespace

WorldSkeleton world_skeleton(const std::string& map_yaml, const std::string& out_path, const WorldInitOptions& options) {
  WorldSkeleton out;
  out.map = load_map_world(map_yaml, options);
  const World& w = out.map;
  const OccupancyGrid& g = w.grid;
  const int width = g.width(), height = g.height();
  const double res = g.resolution();
  const std::vector<int> dist = free_distance(w);

  // the connected parts of free space, each with its most open cell
  const int nparts = w.component_count();
  out.parts.resize(nparts);
  for (int k = 0; k < nparts; ++k) out.parts[k].component = k;
  std::vector<int> best(nparts, -1);
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) {
      const int k = w.component_of(ix, iy);
      if (k < 0) continue;
      const int c = iy * width + ix;
      ++out.parts[k].cells;
      if (best[k] < 0 || dist[c] > dist[best[k]]) best[k] = c;
    }
  }
  for (int k = 0; k < nparts; ++k) {
    FreePart& p = out.parts[k];
    p.area_m2 = static_cast<double>(p.cells) * res * res;
    p.inside = g.cell_center(best[k] % width, best[k] / width);
    p.clearance_m = free_half_side(dist[best[k]], res);
  }
  std::stable_sort(out.parts.begin(), out.parts.end(),
                   [](const FreePart& a, const FreePart& b) { return a.cells > b.cells; });
  if (out.parts.empty()) {
    throw InputError(map_yaml + ": the map has no free cells" +
                     std::string(w.unknown_is_obstacle ? " (unknown cells count as obstacles; --unknown-free counts them as free)" : "") +
                     "; check its image, negate and thresholds");
  }

  // where a robot has room: the largest connected part of cells with room for the default robot
  const double yaw = g.yaw();
  const double turn = std::abs(std::cos(yaw)) + std::abs(std::sin(yaw));  // a map-frame square's extent on the grid
  std::vector<std::uint8_t> roomy(dist.size(), 0);
  for (std::size_t c = 0; c < dist.size(); ++c) roomy[c] = free_half_side(dist[c], res) >= kRobotRoomM;
  std::vector<long long> sizes;
  const std::vector<int> room_label = components(roomy, width, height, sizes);
  if (sizes.empty()) {
    throw InputError(map_yaml + ": no free space of the map is " + num(2 * kRobotRoomM) +
                     " m wide, the room a robot of radius 0.3 m needs; the largest open spot has " +
                     num(out.parts.front().clearance_m) + " m free around it" +
                     (w.unknown_is_obstacle ? " (unknown cells count as obstacles; --unknown-free counts them as free)"
                                            : ""));
  }
  const int room = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());

  // candidates: cells of that part with a good deal of room (1 m, or half the most it has)
  int most = 0;
  for (std::size_t c = 0; c < dist.size(); ++c) {
    if (room_label[c] == room) most = std::max(most, dist[c]);
  }
  const double wanted = std::min(kMaxHalfSideM * turn + 2 * kRoundM, 0.5 * free_half_side(most, res));
  const double threshold = std::max(kRobotRoomM, wanted);
  std::vector<int> candidates;
  for (std::size_t c = 0; c < dist.size(); ++c) {
    if (room_label[c] == room && free_half_side(dist[c], res) >= threshold) candidates.push_back(static_cast<int>(c));
  }
  APLNAV_DEMAND(!candidates.empty());

  // spread over the part: the most open cell first, then each time the candidate farthest from those
  // taken (farthest-point sampling, ties to the lowest cell index)
  std::vector<int> chosen;
  chosen.push_back(candidates.front());
  for (int c : candidates) {
    if (dist[c] > dist[chosen.front()]) chosen.front() = c;
  }
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  while (chosen.size() < kExamples.size()) {
    const Vec2 last = g.cell_center(chosen.back() % width, chosen.back() / width);
    std::size_t far = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const Vec2 p = g.cell_center(candidates[i] % width, candidates[i] / width);
      nearest[i] = std::min(nearest[i], (p - last).norm());
      if (nearest[i] > nearest[far]) far = i;
    }
    if (!(nearest[far] > 0)) {
      throw InputError(map_yaml + ": the largest open part of the map has room for " + std::to_string(chosen.size()) +
                       " example areas, not " + std::to_string(kExamples.size()) + "; a world needs more free space");
    }
    chosen.push_back(candidates[far]);
  }

  // one half side for all: each square in its free space and apart from the others, with room to round
  double min_gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    for (std::size_t j = i + 1; j < chosen.size(); ++j) {
      const Vec2 a = g.cell_center(chosen[i] % width, chosen[i] / width);
      const Vec2 b = g.cell_center(chosen[j] % width, chosen[j] / width);
      min_gap = std::min(min_gap, (a - b).norm());
    }
  }
  double half = kMaxHalfSideM;
  for (int c : chosen) half = std::min(half, free_half_side(dist[c], res) / turn - 2 * kRoundM);
  half = std::min(half, 0.5 * min_gap / std::sqrt(2.0) - 2 * kRoundM);
  half = std::floor(half / kRoundM) * kRoundM;
  if (half < kRoundM) half = kRoundM;

  // the example areas
  for (std::size_t i = 0; i < kExamples.size(); ++i) {
    const ExampleKind& e = kExamples[i];
    const Vec2 c = g.cell_center(chosen[i] % width, chosen[i] / width);
    const Vec2 poi(round_to(c.x(), kRoundM), round_to(c.y(), kRoundM));
    const double h = e.impassable ? std::max(kRoundM, std::floor(0.5 * half / kRoundM) * kRoundM) : half;
    Area a;
    a.id = e.id;
    a.name = e.name;
    a.kind = e.kind;
    a.poi = poi;
    a.endpoint = e.endpoint;
    a.impassable = e.impassable;
    a.polygon.points = {poi + Vec2(-h, -h), poi + Vec2(h, -h), poi + Vec2(h, h), poi + Vec2(-h, h)};
    out.examples.push_back(a);
  }

  // the part the examples lie in, as the list below numbers it
  int example_part = 0;
  for (std::size_t i = 0; i < out.parts.size(); ++i) {
    if (out.parts[i].component == w.component_of(out.examples.front().poi)) example_part = static_cast<int>(i) + 1;
  }
  APLNAV_DEMAND(example_part > 0);

  // the text: what the map is, then the world's fields with what each means
  std::ostringstream t;
  const std::string map_ref = map_reference(map_yaml, out_path);
  const Vec2 lo = g.rect().bounds_min(), hi = g.rect().bounds_max();
  t << "# A world for the ROS map " << map_ref << ",\n"
    << "# written by `aplnav world init` as a start: move the example areas below onto your site's areas\n"
    << "# (or delete them) and add your own. After each edit,\n"
    << "#   aplnav world check " << out_path << "\n"
    << "# checks the file, and\n"
    << "#   aplnav render map --world " << out_path << " --grid -o grid.png\n"
    << "# draws the map with a metre grid of the map frame and the areas labelled, to read coordinates off.\n"
    << "#\n"
    << "# The map: " << num(g.width_m()) << " x " << num(g.height_m()) << " m, " << width << " x " << height
    << " cells of " << shortest_number(res) << " m";
  if (yaw == 0.0) {
    t << "; map frame x " << num(lo.x()) << " .. " << num(hi.x()) << ", y " << num(lo.y()) << " .. " << num(hi.y())
      << " m.\n";
  } else {
    t << ", turned by yaw " << shortest_number(yaw) << " rad about its origin (" << num(g.origin().x()) << ", "
      << num(g.origin().y()) << "):\n# it covers x " << num(lo.x()) << " .. " << num(hi.x()) << ", y " << num(lo.y())
      << " .. " << num(hi.y()) << " m of the map frame, in which every coordinate below is given.\n";
  }
  double free_m2 = 0.0;
  for (const FreePart& p : out.parts) free_m2 += p.area_m2;
  t << "# Free space: " << num(free_m2) << " m^2, " << num(100.0 * w.free_fraction()) << "% of the map"
    << (w.unknown_is_obstacle ? " (unknown cells counted as obstacles)" : " (unknown cells counted as free)")
    << ",\n# in " << out.parts.size() << " connected part" << (out.parts.size() == 1 ? "" : "s")
    << " (cells joined by their sides). The two areas of a task must have their\n"
    << "# points of interest in one part. Each part of at least " << shortest_number(kListedPartMinAreaM2)
    << " m^2 with a point inside it and the free\n# space around that point:\n";
  int small = 0;
  double small_m2 = 0.0;
  for (std::size_t i = 0; i < out.parts.size(); ++i) {
    const FreePart& p = out.parts[i];
    if (i > 0 && p.area_m2 < kListedPartMinAreaM2) {
      ++small;
      small_m2 += p.area_m2;
      continue;
    }
    t << "#   part " << i + 1 << ": " << num(p.area_m2) << " m^2, e.g. [" << num(p.inside.x()) << ", "
      << num(p.inside.y()) << "] (" << num(p.clearance_m) << " m free around it)\n";
  }
  if (small) {
    t << "#   and " << small << " smaller part" << (small == 1 ? "" : "s") << " (" << num(small_m2)
      << " m^2 in all)\n";
  }
  t << "\nname: " << yaml_scalar(world_name(map_yaml)) << "\n"
    << "map: " << yaml_scalar(map_ref) << "    # the ROS map_server map.yaml, relative to this file's folder\n"
    << "unknown_is_obstacle: " << (w.unknown_is_obstacle ? "true" : "false")
    << "    # unknown cells (grey in the map image) as obstacles; false: as free space\n"
    << "\n"
    << "# Areas. id: unique, names the area in tasks, logs and exports; name: what participants read (plain\n"
    << "# text on one line, at most " << kMaxAreaNameLength << " characters; the id when left out); kind: one of\n"
    << "# high_pedestrian_traffic, loading_dock, storage, robot_parking_charging, human_work_area,\n"
    << "# human_break_area, assembly_line; polygon: at least three\n"
    << "# [x, y] points in metres in the map frame, a simple polygon on the map; poi: the point of interest\n"
    << "# where tasks start and end, inside the polygon and in free space; endpoint: true makes the area a\n"
    << "# start and goal of transport tasks; impassable: true keeps robots out (never with endpoint).\n"
    << "# The examples, one of each kind, are " << num(2 * half) << " m squares in open free space of part "
    << example_part
    << ".\nareas:\n";
  for (std::size_t i = 0; i < kExamples.size(); ++i) {
    const Area& a = out.examples[i];
    t << "  - id: " << a.id << "    # " << kExamples[i].note << "\n"
      << "    name: " << a.name << "\n"
      << "    kind: " << to_string(a.kind) << "\n"
      << "    polygon: [";
    for (std::size_t k = 0; k < a.polygon.points.size(); ++k) {
      t << (k ? ", " : "") << "[" << num(a.polygon.points[k].x()) << ", " << num(a.polygon.points[k].y()) << "]";
    }
    t << "]\n    poi: [" << num(a.poi.x()) << ", " << num(a.poi.y()) << "]\n";
    if (a.endpoint) t << "    endpoint: true\n";
    if (a.impassable) t << "    impassable: true\n";
  }
  int endpoints = 0;
  for (const Area& a : out.examples) endpoints += a.endpoint;
  t << "\n# Tasks. Without a 'tasks' list every ordered pair of endpoint areas is a task (here " << endpoints
    << " endpoint\n# areas: " << endpoints * (endpoints - 1) << " tasks). To study only some, list them as [from, to] "
    << "pairs of area ids, e.g.\n# tasks:\n#   - [dock_1, storage_1]\n#   - [storage_1, dock_1]\n";
  out.text = t.str();

  // the skeleton must load as written: anything else is a bug of ours
  try {
    const World loaded = parse_world(out.text, out_path, WorldOptions{options.unknown_is_obstacle});
    APLNAV_DEMAND(loaded.areas.size() == kExamples.size());
  } catch (const InputError& e) {
    APLNAV_FAIL(std::string("world init wrote a skeleton that does not load: ") + e.what());
  }
  return out;
}

WorldSkeleton write_world_skeleton(const std::string& map_yaml, const std::string& out_path, bool force,
                                   const WorldInitOptions& options) {
  // the output first: a refusal costs nothing
  require_output_file(out_path, "world.yaml");
  std::error_code ec;
  if (fs::exists(out_path, ec) && !force) {
    throw InputError(out_path + " exists; world init does not overwrite it (give --force to replace it, or another -o)");
  }
  WorldSkeleton s = world_skeleton(map_yaml, out_path, options);
  // --force must not replace the map itself
  for (const std::string& input : {s.map.map.yaml_path, s.map.map.image_path}) {
    if (fs::exists(out_path, ec) && fs::equivalent(out_path, input, ec)) {
      throw InputError(out_path + " is the map's own " + (input == s.map.map.yaml_path ? "map.yaml" : "image") +
                       "; write the world.yaml to another file");
    }
  }
  std::ofstream f(out_path, std::ios::binary | std::ios::trunc);
  f << s.text;
  f.close();
  if (!f) throw InputError(out_path + ": cannot write the world.yaml (" + std::strerror(errno) + ")");
  return s;
}

}  // namespace aplnav
