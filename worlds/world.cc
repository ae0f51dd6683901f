// Loading and validating worlds (world.yaml + map_server map).
#include "worlds/world.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>

#include "worlds/data_dir.h"
#include "worlds/errors.h"
#include "worlds/yaml_io.h"

namespace fs = std::filesystem;

namespace aplnav {
namespace {

constexpr std::array<std::pair<AreaKind, const char*>, 7> kKindNames{{
    {AreaKind::kHighPedestrianTraffic, "high_pedestrian_traffic"},
    {AreaKind::kLoadingDock, "loading_dock"},
    {AreaKind::kStorage, "storage"},
    {AreaKind::kRobotParkingCharging, "robot_parking_charging"},
    {AreaKind::kHumanWorkArea, "human_work_area"},
    {AreaKind::kHumanBreakArea, "human_break_area"},
    {AreaKind::kAssemblyLine, "assembly_line"},
}};

std::string kind_list() {
  std::string out;
  for (const auto& [kind, name] : kKindNames) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

Area parse_area(const YamlDoc& doc, const YAML::Node& node, std::size_t index, const OccupancyGrid& grid) {
  const std::string ordinal = "area " + std::to_string(index + 1);
  require_map(doc, node, ordinal);
  reject_unknown_keys(doc, node, {"id", "name", "kind", "polygon", "poi", "endpoint", "impassable"}, ordinal);
  Area area;
  area.id = read_string(doc, require_field(doc, node, "id", ordinal), ordinal + " id");
  const std::string ctx = "area '" + area.id + "'";

  // kind
  const YAML::Node kind_node = require_field(doc, node, "kind", ctx);
  const std::string kind = read_string(doc, kind_node, ctx + " kind");
  const auto parsed = area_kind_from_string(kind);
  if (!parsed) {
    throw InputError(where(doc, kind_node) + ": " + ctx + " has unknown kind '" + kind +
                     "'; known kinds: " + kind_list());
  }
  area.kind = *parsed;

  // polygon: simple and inside the map
  const YAML::Node poly_node = require_field(doc, node, "polygon", ctx);
  area.polygon.points = read_points(doc, poly_node, ctx + " polygon");
  if (auto defect = polygon_defect(area.polygon)) {
    throw InputError(where(doc, poly_node) + ": " + ctx + " polygon " + *defect);
  }
  for (std::size_t i = 0; i < area.polygon.points.size(); ++i) {
    const Vec2& p = area.polygon.points[i];
    if (!grid.contains(p)) {
      throw InputError(where(doc, poly_node[i]) + ": " + ctx + " polygon point " + std::to_string(i + 1) +
                       " (" + fmt(p.x()) + ", " + fmt(p.y()) + ") lies outside the map, which spans " +
                       grid.rect().describe());
    }
  }

  // point of interest: inside the area and not in an obstacle
  const YAML::Node poi_node = require_field(doc, node, "poi", ctx);
  area.poi = read_point(doc, poi_node, ctx + " poi");
  if (!area.polygon.contains(area.poi)) {
    throw InputError(where(doc, poi_node) + ": " + ctx + " point of interest (" + fmt(area.poi.x()) + ", " +
                     fmt(area.poi.y()) + ") lies outside its polygon; place it inside the area");
  }
  int ix = 0, iy = 0;
  grid.cell_of(area.poi, ix, iy);
  if (!grid.in_bounds(ix, iy) || grid.at(ix, iy) != 0) {
    throw InputError(where(doc, poi_node) + ": " + ctx + " point of interest (" + fmt(area.poi.x()) + ", " +
                     fmt(area.poi.y()) + ") lies in an obstacle or unknown cell; move it into free space");
  }

  // display name: plain text a participant can read on one line
  if (node["name"].IsDefined()) {
    const YAML::Node name_node = node["name"];
    area.name = read_string(doc, name_node, ctx + " name");
    if (area.name.empty() || area.name.find_first_not_of(' ') == std::string::npos) {
      throw InputError(where(doc, name_node) + ": " + ctx +
                       " name is empty; give a display name such as \"South dock\" or leave name out");
    }
    // characters as UTF-8 code points: every byte but the continuation bytes 10xxxxxx starts one
    const auto characters = static_cast<std::size_t>(std::count_if(
        area.name.begin(), area.name.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
    if (characters > kMaxAreaNameLength) {
      throw InputError(where(doc, name_node) + ": " + ctx + " name has " + std::to_string(characters) +
                       " characters; a display name has at most " + std::to_string(kMaxAreaNameLength));
    }
    for (const char c : area.name) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) {
        throw InputError(where(doc, name_node) + ": " + ctx +
                         " name holds a control character (tab, newline, ...); a display name is plain text "
                         "on one line");
      }
    }
  }

  // flags
  if (node["endpoint"].IsDefined()) area.endpoint = read_bool(doc, node["endpoint"], ctx + " endpoint");
  if (node["impassable"].IsDefined()) area.impassable = read_bool(doc, node["impassable"], ctx + " impassable");
  if (area.endpoint && area.impassable) {
    throw InputError(where(doc, node) + ": " + ctx +
                     " is both an endpoint and impassable; a task cannot start or end where robots may not go");
  }
  return area;
}

World load_bare_map(const std::string& yaml_path, const WorldOptions& options) {
  World world;
  world.grid = load_map(yaml_path, &world.map);
  world.name = fs::path(yaml_path).stem().string();
  world.dir = fs::path(yaml_path).parent_path().string();
  world.unknown_is_obstacle = options.unknown_is_obstacle;
  world.finalize();
  return world;
}

World load_world_yaml(const YamlDoc& doc, const WorldOptions& options) {
  const YAML::Node& root = require_map(doc, doc.root, "the world description");
  reject_unknown_keys(doc, root, {"name", "map", "unknown_is_obstacle", "areas", "tasks", "props"}, "the world");
  World world;
  world.world_yaml = doc.path;
  world.dir = fs::path(doc.path).parent_path().string();
  world.name = root["name"].IsDefined() ? read_string(doc, root["name"], "name")
                                        : fs::path(world.dir).filename().string();
  world.unknown_is_obstacle = root["unknown_is_obstacle"].IsDefined()
                                  ? read_bool(doc, root["unknown_is_obstacle"], "unknown_is_obstacle")
                                  : options.unknown_is_obstacle;

  // the map, relative to the world folder
  const YAML::Node map_node = require_field(doc, root, "map", "the world");
  fs::path map_path = read_string(doc, map_node, "map");
  if (map_path.is_relative()) map_path = fs::path(world.dir) / map_path;
  std::error_code ec;  // a name the file system refuses (too long) is an input error too
  if (!fs::exists(map_path, ec)) {
    throw InputError(where(doc, map_node) + ": map '" + map_path.string() + "' does not exist" +
                     (ec ? " (" + ec.message() + ")" : "") +
                     "; 'map' names a ROS map_server map.yaml relative to the world folder");
  }
  world.grid = load_map(map_path.lexically_normal().string(), &world.map);

  // areas, with unique ids
  std::map<std::string, int> line_of_id;
  if (root["areas"].IsDefined() && !root["areas"].IsNull()) {
    const YAML::Node areas = root["areas"];
    if (!areas.IsSequence()) throw InputError(where(doc, areas) + ": areas must be a list of areas");
    for (std::size_t i = 0; i < areas.size(); ++i) {
      Area area = parse_area(doc, areas[i], i, world.grid);
      const int line = areas[i].Mark().line + 1;
      if (auto it = line_of_id.find(area.id); it != line_of_id.end()) {
        throw InputError(where(doc, areas[i]) + ": duplicate area id '" + area.id + "' (first defined at line " +
                         std::to_string(it->second) + "); every area needs its own id");
      }
      line_of_id[area.id] = line;
      world.areas.push_back(std::move(area));
    }
  }
  world.finalize();

  // points of interest must be in traversable space (not inside another, impassable area)
  for (const Area& area : world.areas) {
    if (area.impassable) continue;
    if (!world.traversable(area.poi)) {
      std::string blocker;
      for (const Area& other : world.areas) {
        if (other.impassable && other.polygon.contains(area.poi)) blocker = other.id;
      }
      throw InputError(doc.path + ": area '" + area.id + "' point of interest lies in impassable area '" +
                       blocker + "'; move it out");
    }
  }

  // tasks: given, or every ordered pair of endpoint areas
  const YAML::Node tasks = root["tasks"];
  if (tasks.IsDefined() && !tasks.IsNull()) {
    if (!tasks.IsSequence()) {
      throw InputError(where(doc, tasks) + ": tasks must be a list of [from, to] area id pairs");
    }
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const YAML::Node t = tasks[i];
      const std::string ctx = "task " + std::to_string(i + 1);
      if (!t.IsSequence() || t.size() != 2) {
        throw InputError(where(doc, t) + ": " + ctx + " must be a pair [from, to] of area ids");
      }
      Task task;
      for (int k = 0; k < 2; ++k) {
        const std::string id = read_string(doc, t[k], ctx + (k == 0 ? " start" : " goal"));
        const int index = world.find_area(id);
        if (index < 0) {
          throw InputError(where(doc, t[k]) + ": " + ctx + " names unknown area '" + id +
                           "'; tasks name areas defined under 'areas'");
        }
        if (world.areas[index].impassable) {
          throw InputError(where(doc, t[k]) + ": " + ctx + " names impassable area '" + id +
                           "'; a task cannot start or end where robots may not go");
        }
        (k == 0 ? task.from : task.to) = index;
      }
      if (task.from == task.to) {
        throw InputError(where(doc, t) + ": " + ctx + " starts and ends in the same area '" +
                         world.areas[task.from].id + "'");
      }
      // a task listed twice would count twice in every mean over tasks
      for (std::size_t k = 0; k < world.tasks.size(); ++k) {
        if (world.tasks[k].from == task.from && world.tasks[k].to == task.to) {
          throw InputError(where(doc, t) + ": " + ctx + " " + world.task_name(task) + " repeats task " +
                           std::to_string(k + 1) + " (line " + std::to_string(tasks[k].Mark().line + 1) +
                           "); list each task once");
        }
      }
      world.tasks.push_back(task);
    }
  } else {
    for (int a = 0; a < static_cast<int>(world.areas.size()); ++a) {
      for (int b = 0; b < static_cast<int>(world.areas.size()); ++b) {
        if (a != b && world.areas[a].endpoint && world.areas[b].endpoint) world.tasks.push_back({a, b});
      }
    }
  }

  // every task's endpoints must lie in one free-space component
  for (const Task& task : world.tasks) {
    const Area& from = world.areas[task.from];
    const Area& to = world.areas[task.to];
    if (world.component_of(from.poi) != world.component_of(to.poi)) {
      throw InputError(doc.path + ": task " + world.task_name(task) + ": areas '" + from.id + "' and '" + to.id +
                       "' cannot reach each other: their points of interest lie in different connected parts "
                       "of free space; open a passage or move a point of interest");
    }
  }
  return world;
}

}  // namespace

const char* to_string(AreaKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) return name;
  }
  return "?";
}

const std::vector<AreaKind>& all_area_kinds() {
  static const std::vector<AreaKind> kinds = [] {
    std::vector<AreaKind> out;
    for (const auto& [k, name] : kKindNames) out.push_back(k);
    return out;
  }();
  return kinds;
}

std::optional<AreaKind> area_kind_from_string(const std::string& name) {
  for (const auto& [k, n] : kKindNames) {
    if (name == n) return k;
  }
  return std::nullopt;
}

bool World::traversable(const Vec2& p) const {
  int ix = 0, iy = 0;
  grid.cell_of(p, ix, iy);
  return traversable(ix, iy);
}

bool World::obstacle(int ix, int iy) const {
  if (!grid.in_bounds(ix, iy)) return true;
  const std::int8_t v = grid.at(ix, iy);
  if (v == 0) return false;
  if (v == -1) return unknown_is_obstacle;
  return true;
}

int World::component_of(const Vec2& p) const {
  int ix = 0, iy = 0;
  grid.cell_of(p, ix, iy);
  return component_of(ix, iy);
}

int World::find_area(const std::string& id) const {
  for (std::size_t i = 0; i < areas.size(); ++i) {
    if (areas[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

std::string World::task_name(const Task& task) const {
  return areas[task.from].id + "->" + areas[task.to].id;
}

std::string World::task_display_name(const Task& task) const {
  return areas[task.from].display_name() + " -> " + areas[task.to].display_name();
}

double World::free_fraction() const {
  if (traversable_.empty()) return 0.0;
  std::size_t free = 0;
  for (auto t : traversable_) free += t;
  return static_cast<double>(free) / static_cast<double>(traversable_.size());
}

void World::finalize() {
  const int w = grid.width();
  const int h = grid.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;

  // free cells, minus every cell whose centre lies in an impassable area
  traversable_.assign(n, 0);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) traversable_[static_cast<std::size_t>(iy) * w + ix] = !obstacle(ix, iy);
  }
  for (const Area& area : areas) {
    if (!area.impassable) continue;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    grid.cell_bounds(area.polygon.points, x0, y0, x1, y1);
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        if (area.polygon.contains(grid.cell_center(ix, iy))) traversable_[static_cast<std::size_t>(iy) * w + ix] = 0;
      }
    }
  }

  // 4-connected components by breadth-first flood fill
  component_.assign(n, -1);
  component_count_ = 0;
  std::vector<int> queue;
  queue.reserve(1024);
  for (std::size_t start = 0; start < n; ++start) {
    if (!traversable_[start] || component_[start] >= 0) continue;
    const int label = component_count_++;
    queue.clear();
    queue.push_back(static_cast<int>(start));
    component_[start] = label;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int c = queue[q];
      const int cx = c % w;
      const int cy = c / w;
      const int nbr[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
      for (const auto& nb : nbr) {
        if (nb[0] < 0 || nb[1] < 0 || nb[0] >= w || nb[1] >= h) continue;
        const int k = nb[1] * w + nb[0];
        if (traversable_[k] && component_[k] < 0) {
          component_[k] = label;
          queue.push_back(k);
        }
      }
    }
  }
}

World load_world(const std::string& path, const WorldOptions& options) {
  fs::path p(path);
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    throw InputError(path + ": no such file or folder" + (ec ? " (" + ec.message() + ")" : "") +
                     "; a world is a folder with world.yaml, or a ROS map.yaml");
  }
  if (fs::is_directory(p, ec)) {
    if (fs::exists(p / "world.yaml", ec)) {
      p /= "world.yaml";
    } else if (fs::exists(p / "map.yaml", ec)) {
      p /= "map.yaml";
    } else {
      throw InputError(path + ": folder has neither world.yaml nor map.yaml");
    }
  }
  const YamlDoc doc = load_yaml_file(p.string());
  // a map.yaml (even one that lacks its image, which load_map_metadata then names) rather than a world
  if (doc.root.IsMap() && !doc.root["map"].IsDefined() && !doc.root["areas"].IsDefined() &&
      (doc.root["image"].IsDefined() || doc.root["resolution"].IsDefined() || doc.root["origin"].IsDefined())) {
    return load_bare_map(p.string(), options);
  }
  return load_world_yaml(doc, options);
}

World parse_world(const std::string& text, const std::string& path, const WorldOptions& options) {
  return load_world_yaml(parse_yaml_text(text, path), options);
}

std::string default_world_dir() { return data_path("worlds/facility"); }

}  // namespace aplnav
