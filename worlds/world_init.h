// A starting world.yaml for a ROS map: `aplnav world init MAP.yaml -o world.yaml`. The skeleton names
// the map relative to the file it is written to, describes the map and its connected parts of free space
// in comments (with a point inside each large part), holds one example area of each kind placed in open
// free space of the largest part, and explains the task rule. It loads as written, so a researcher edits
// a working file: moving the examples onto the site's real areas keeps it valid step by step.
#pragma once

#include <string>
#include <vector>

#include "worlds/world.h"

namespace aplnav {

// A connected part of free space (World::component_of), as the skeleton describes it.
struct FreePart {
  int component = -1;          // its label in the map's world
  long long cells = 0;
  double area_m2 = 0.0;
  Vec2 inside = Vec2::Zero();  // the centre of its cell farthest from any obstacle [m], map frame
  double clearance_m = 0.0;    // free space around `inside` at least this far in every direction [m]
};

// The parts of free space the skeleton lists by name: the largest, and every other of at least this
// area [m^2] (smaller ones are counted together).
inline constexpr double kListedPartMinAreaM2 = 1.0;

struct WorldSkeleton {
  std::string text;                 // the world.yaml
  World map;                        // the map as a world without areas (its grid and components)
  std::vector<FreePart> parts;      // every connected part of free space, largest first
  std::vector<Area> examples;       // the example areas, one per kind, in all_area_kinds() order
};

struct WorldInitOptions {
  // unknown cells as obstacles (world.yaml's unknown_is_obstacle, written into the skeleton)
  bool unknown_is_obstacle = true;
};

// The skeleton world.yaml for the ROS map `map_yaml`, to be written at `out_path` (the map is named
// relative to its folder). The example areas are squares axis-aligned in the map frame, each lying in
// free space of the largest part with room around it, spread out over that part; the assembly line's
// example (impassable) is smaller, with free space all round so that it splits no part.
// @throws InputError naming the file when `map_yaml` is not a readable ROS map.yaml (a folder, a
//   world.yaml, a broken map) or the map has no free space with room for an example area.
WorldSkeleton world_skeleton(const std::string& map_yaml, const std::string& out_path,
                             const WorldInitOptions& options = {});

// Writes world_skeleton(map_yaml, out_path) to `out_path`.
// @throws InputError as world_skeleton, when `out_path` exists and `force` is false (naming it and
//   --force), is a folder, or cannot be written.
WorldSkeleton write_world_skeleton(const std::string& map_yaml, const std::string& out_path, bool force,
                                   const WorldInitOptions& options = {});

}  // namespace aplnav
