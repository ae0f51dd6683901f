// A specification as an Open-RMF navigation graph (`aplnav export rmf`), in the nav graph format that
// rmf_building_map_tools writes and rmf_fleet_adapter's parse_graph reads (rmf_traffic_editor 1.x /
// rmf_ros2 2.x, the Open-RMF Humble and Jazzy releases):
//   building_name: <world>
//   levels:
//     L1:
//       vertices: [[x, y, {name: <area id or "">, ...}], ...]
//       lanes: [[from vertex index, to vertex index, {speed_limit: <m/s>}], ...]
// A lane is one-directional (parse_graph adds it from its first to its second vertex); building_map_tools
// writes a bidirectional lane as two lanes, one each way, and so do we.
//
// RMF has no lane costs: it plans by time. So the specification goes in as structure, by the enforced
// penalties (deploy/enforcement.h): the lattice's moves become lanes, except the moves whose full-speed
// edge lies in an enforced penalty of an avoid zone or of a road driven the wrong way (so a one-way road
// keeps only the lanes along it, a two-way road's halves one direction each); a lane touching an enforced
// speed-limit zone gets speed_limit = factor * v_max of the slowest such zone, every other lane v_max.
// When every zone a move touches is enforced that is the speed of the planner's slow edge of the move
// (planner/constraints.h); a zone left out does not slow the lane, though the slow edge obeys it too.
// Vertices are the lattice vertices some lane touches; those the task endpoint areas snap to are named
// by the area id (is_parking_spot for robot parking areas), the others have an empty name. Road rewards
// (where to prefer driving) have no RMF counterpart and are left out.
#pragma once

#include <string>
#include <vector>

#include "deploy/enforcement.h"
#include "planner/scenario.h"
#include "planner/weights.h"

namespace aplnav::deploy {

struct RmfOptions {
  std::string level = "L1";  // the level's name
  double threshold = kDefaultEnforceThreshold;
};

// What the graph holds.
struct RmfGraph {
  std::string yaml;
  int vertices = 0;
  int lanes = 0;
  int dropped_moves = 0;                  // moves left out for enforced avoid zones and roads
  int slowed_lanes = 0;                   // lanes with a speed limit below v_max
  std::vector<std::string> unreachable;   // tasks whose goal the lanes do not reach from the start
  std::vector<std::string> warnings;      // e.g. two endpoint areas on one vertex
};

// The nav graph of weights w on the scenario.
// @throws InputError for a bad threshold or level name; InternalError if w does not fit the scenario.
RmfGraph rmf_nav_graph(const planner::Scenario& scenario, const planner::Weights& w, const RmfOptions& options = {});

// Writes rmf_nav_graph(...).yaml to `path`.
// @throws InputError naming the file if it cannot be written, and as rmf_nav_graph.
RmfGraph write_rmf_nav_graph(const planner::Scenario& scenario, const planner::Weights& w, const RmfOptions& options,
                             const std::string& path);

}  // namespace aplnav::deploy
