// A world: a map_server occupancy map plus the study's labelled areas and its transport tasks.
// Immutable after loading (STYLE.md: description apart from state).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "worlds/geometry.h"
#include "worlds/occupancy_map.h"

namespace aplnav {

// The area kinds of the study's facility description (paper section 4.1, Fig. 3).
enum class AreaKind {
  kHighPedestrianTraffic,
  kLoadingDock,
  kStorage,
  kRobotParkingCharging,
  kHumanWorkArea,
  kHumanBreakArea,
  kAssemblyLine,
};

// The YAML spelling of a kind, e.g. "loading_dock".
const char* to_string(AreaKind kind);
// All kinds, in declaration order.
const std::vector<AreaKind>& all_area_kinds();
std::optional<AreaKind> area_kind_from_string(const std::string& name);

// Longest display name of an area, in characters (UTF-8 code points).
inline constexpr std::size_t kMaxAreaNameLength = 60;

struct Area {
  std::string id;             // identifies the area in tasks, logs, exports and the database
  std::string name;           // display name for participants; empty when world.yaml gives none
  AreaKind kind = AreaKind::kStorage;
  Polygon polygon;            // [m], map frame
  Vec2 poi = Vec2::Zero();    // point of interest [m]: where tasks start and end
  bool endpoint = false;      // a start or goal of transport tasks
  bool impassable = false;    // robots may never enter (the assembly line)

  // What a participant reads: the name, or the id when the area has none.
  const std::string& display_name() const { return name.empty() ? id : name; }
};

// A transport task between two endpoint areas (by index into World::areas).
struct Task {
  int from = -1;
  int to = -1;
};

// Options for loading a world.
struct WorldOptions {
  // Treat unknown cells (-1) as obstacles; overridable per world by `unknown_is_obstacle` in world.yaml.
  bool unknown_is_obstacle = true;
};

class World {
 public:
  std::string name;
  std::string dir;        // folder of the world (or of the bare map.yaml)
  std::string world_yaml; // empty for a bare map
  MapMetadata map;
  OccupancyGrid grid;
  std::vector<Area> areas;
  std::vector<Task> tasks;
  bool unknown_is_obstacle = true;

  // The file the world was loaded from: its world.yaml, or the bare map's YAML (whatever its name).
  // Loading this file gives the same world, and two worlds are the same when their files are.
  const std::string& source_file() const { return world_yaml.empty() ? map.yaml_path : world_yaml; }

  // True if a robot may occupy cell (ix, iy): a free cell (value 0; -1 too when unknown cells are not
  // obstacles) whose centre lies in no impassable area. Out-of-bounds cells are blocked.
  bool traversable(int ix, int iy) const {
    return grid.in_bounds(ix, iy) && traversable_[static_cast<std::size_t>(iy) * grid.width() + ix] != 0;
  }
  bool traversable(const Vec2& p) const;
  // True if the cell is an obstacle or unknown-as-obstacle, regardless of areas.
  bool obstacle(int ix, int iy) const;

  int find_area(const std::string& id) const;  // index or -1
  std::string task_name(const Task& task) const;  // "from->to" (ids)
  std::string task_display_name(const Task& task) const;  // "South dock -> Storage B" (display names)

  // Free-space connectivity: 4-connected components of traversable cells, labelled 0..n-1, -1 blocked.
  int component_count() const { return component_count_; }
  int component_of(int ix, int iy) const {
    return grid.in_bounds(ix, iy) ? component_[static_cast<std::size_t>(iy) * grid.width() + ix] : -1;
  }
  int component_of(const Vec2& p) const;
  double free_fraction() const;  // share of cells that are traversable

  // Recomputes the traversable mask and the components; called by the loaders.
  void finalize();

 private:
  std::vector<std::uint8_t> traversable_;
  std::vector<int> component_;
  int component_count_ = 0;
};

// Loads a world from a folder holding world.yaml (which names its map.yaml), from a world.yaml file, or
// from a bare ROS map.yaml (a world without areas or tasks).
// @throws InputError with file:line, field and the fix, for every invalid input listed in the README.
World load_world(const std::string& path, const WorldOptions& options = {});

// A world.yaml from its text; `path` names it in messages, and its folder is where the map is found.
// @throws InputError as load_world().
World parse_world(const std::string& text, const std::string& path, const WorldOptions& options = {});

// The embedded default facility: `worlds/facility` of the data folder (see worlds/data_dir.h), e.g.
// `/usr/share/aplnav/worlds/facility` when installed, `<source tree>/worlds/facility` in the build tree.
// @throws InputError when the data folder is not found.
std::string default_world_dir();

}  // namespace aplnav
