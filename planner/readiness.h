// Whether a world is ready for a study on given lattice options: every task endpoint snaps within the
// snap tolerance to a vertex it can see, every task has a path, and no point of interest is enclosed;
// and the coarsest lattice of a fixed list at which all that holds, with the time its graph takes to
// build. `aplnav world check` prints the result; the study server runs the same check before it
// listens and refuses with message().
//
// "Enclosed" on a real map: a point of interest that lies in an obstacle (a shelf drawn solid), in a
// free region that the graph's free space does not reach (the inside of a shelf or a room whose door is
// drawn closed), or whose straight way to the vertex it snaps to crosses an obstacle (a wall or shelf
// between the point and the vertex: the task would start on the other side). Only endpoint areas'
// points of interest are judged: the others only place labels.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "planner/lattice_graph.h"
#include "planner/scenario.h"
#include "worlds/world.h"

namespace aplnav::planner {

// An endpoint area whose point of interest a study cannot use.
struct AreaFault {
  std::string area;             // the area's id
  Vec2 poi = Vec2::Zero();      // its point of interest [m], map frame
  int vertex = -1;              // the vertex it snaps to (the nearest one)
  Vec2 snapped = Vec2::Zero();  // that vertex's position [m]
  double snap_m = 0.0;          // |poi - snapped| [m]
  std::string problem;          // what is wrong and what would fix it
  // False when no lattice can help: the point lies off the map, in an obstacle or enclosed.
  bool lattice_can_fix = true;
};

// A task a study cannot ask about.
struct TaskFault {
  std::string task;     // the world's task name, "from->to"
  std::string problem;  // an endpoint area at fault, or both ends on one vertex
};

// One lattice spacing of the search for the coarsest at which every task works.
struct LatticeTrial {
  double spacing_m = 0.0;
  bool ready = false;      // every task works at this spacing
  int vertices = 0;        // of the graph built; 0 when none was
  int areas_at_fault = 0;
  int tasks_at_fault = 0;
  double build_s = 0.0;    // wall time of building the graph [s]
  std::string refused;     // why no graph was built (too many lattice points, no vertex), else ""
};

// The readiness of a world on lattice options.
struct Readiness {
  std::string world;              // the world's name
  LatticeOptions lattice;         // the options checked
  double snap_limit_m = 0.0;      // the snap tolerance in effect (snap_limit_m(lattice)) [m]
  int vertices = 0;               // of the graph at `lattice`
  double build_s = 0.0;           // wall time of building it [s]
  int endpoint_areas = 0;         // areas judged
  int tasks = 0;                  // tasks judged
  double farthest_snap_m = 0.0;   // the largest distance from an endpoint's point of interest to its vertex
  std::string farthest_area;      // whose it is
  // Non-empty when the world has no task (a bare map.yaml, or a world.yaml without endpoint areas): a
  // study asks about tasks, so there is nothing it could ask; says what to add.
  std::string no_tasks;
  std::vector<AreaFault> areas;   // in the world's order
  std::vector<TaskFault> task_faults;
  // The spacings tried, coarsest first, up to the first at which every task works (the given spacing is
  // tried like any other); empty for a world without tasks and when an area's fault is one no lattice
  // can fix (AreaFault::lattice_can_fix).
  std::vector<LatticeTrial> search;
  std::optional<LatticeTrial> coarsest;  // the first of `search` that is ready

  bool ready() const { return no_tasks.empty() && areas.empty() && task_faults.empty(); }

  // Why the world is not usable for a study, for an error message: a headline with the lattice options,
  // a line per area and task at fault, and the coarsest lattice that works (or that none does); ""
  // when ready.
  std::string message() const;
};

// The spacings the search tries, coarsest first [m]: 1.0, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1 (the
// paper's 1 m down to where a 0.3 m robot fits between shelves on SLAM maps at 5 cm), with `given_m`
// put in its place when it is not one of them.
std::vector<double> readiness_spacings(double given_m);

// Checks `world` for a study on options.lattice (spacing, radius, v_max, connectivity, snap tolerance;
// eps is checked as the constraint builder checks it) and searches the coarsest spacing that works with
// the other options unchanged. Builds the lattice graph once per spacing tried; never refuses an
// endpoint for its snap distance the way Scenario::load does, so that every area at fault is named.
// @throws InputError for lattice options or an eps out of range, or a graph that cannot be built at
//   options.lattice (no vertex, too many lattice points), as Scenario::load would.
Readiness check_readiness(const World& world, const ScenarioOptions& options);

// The same on the world options.world names, loaded with options.world_options.
// @throws InputError as load_world and as above.
Readiness check_readiness(const ScenarioOptions& options);

}  // namespace aplnav::planner
