// Many planned paths driven in parallel on one scene (`aplnav sim batch`): the scene compiled once, one
// Simulation (its own mjData on the shared mjModel) per worker, each path's result kept in its own slot,
// so the results do not depend on the schedule or the number of workers, and equal those of one
// Simulation per path. And the figures a batch is judged by.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "models/robot_model.h"
#include "sim/simulation.h"

namespace aplnav::sim {

struct BatchOptions {
  int jobs = 2;     // simulations in parallel (at most one per path)
  RunOptions run;
};

// Drives every path on the scene; `on_result(i, result)` is called on a worker thread for path i as it
// finishes (e.g. to write its trajectory), so it must be safe to call from several threads.
// Returns the summaries in path order.
// @throws InputError if jobs < 1, and whatever the scene or a run throws (the first error, after every
//   worker stopped).
std::vector<RunSummary> run_batch(const std::string& scene_xml, const models::DiffDriveRobot& robot,
                                  const std::vector<PlannedPath>& paths, const BatchOptions& options,
                                  const std::function<void(std::size_t, const RunResult&)>& on_result = {});

// The same on a scene compiled by the caller (load_shared_mjcf), which every worker shares; `scene_xml`
// names it in messages.
std::vector<RunSummary> run_batch(const SharedModel& model, const std::string& scene_xml,
                                  const models::DiffDriveRobot& robot, const std::vector<PlannedPath>& paths,
                                  const BatchOptions& options,
                                  const std::function<void(std::size_t, const RunResult&)>& on_result = {});

// What a batch came to.
struct BatchFigures {
  int runs = 0;
  int reached = 0;
  int reached_without_collision = 0;
  int collisions = 0;
  double time_ratio_mean = 0;  // executed / planned time
  double time_ratio_max = 0;
  double cross_track_max_m = 0;
  double cross_track_mean_m = 0;  // mean of the runs' means
  double simulated_s = 0;
};
BatchFigures batch_figures(const std::vector<RunSummary>& runs);

// Time driven on the path's slow segments (planned below v_max: the planner's slow edges, at half speed
// or at a speed zone's factor) and their planned time [s].
void half_speed_times(const PlannedPath& path, const RunSummary& run, double v_max_mps, double& executed_s,
                      double& planned_s);

}  // namespace aplnav::sim
