// Parallel runs of planned paths (see batch.h).
#include "sim/batch.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "worlds/errors.h"

namespace aplnav::sim {

std::vector<RunSummary> run_batch(const std::string& scene_xml, const models::DiffDriveRobot& robot,
                                  const std::vector<PlannedPath>& paths, const BatchOptions& options,
                                  const std::function<void(std::size_t, const RunResult&)>& on_result) {
  if (options.jobs < 1) throw InputError("--jobs must be at least 1");
  if (paths.empty()) return {};
  return run_batch(load_shared_mjcf(scene_xml), scene_xml, robot, paths, options, on_result);
}

std::vector<RunSummary> run_batch(const SharedModel& model, const std::string& scene_xml,
                                  const models::DiffDriveRobot& robot, const std::vector<PlannedPath>& paths,
                                  const BatchOptions& options,
                                  const std::function<void(std::size_t, const RunResult&)>& on_result) {
  if (options.jobs < 1) throw InputError("--jobs must be at least 1");
  std::vector<RunSummary> results(paths.size());
  if (paths.empty()) return results;

  // one simulation (one mjData) per worker, all on the one compiled model
  const int workers = std::min<int>(options.jobs, static_cast<int>(paths.size()));
  std::vector<std::unique_ptr<Simulation>> sims;
  for (int i = 0; i < workers; ++i) sims.push_back(std::make_unique<Simulation>(model, robot, scene_xml));

  // the paths in parallel, each result into its slot; the first error stops the others
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&](int id) {
    for (std::size_t i = next++; i < paths.size(); i = next++) {
      try {
        RunResult r = sims[static_cast<std::size_t>(id)]->run(paths[i], options.run);
        if (on_result) on_result(i, r);
        results[i] = std::move(r.summary);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = paths.size();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < workers; ++i) threads.emplace_back(worker, i);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

BatchFigures batch_figures(const std::vector<RunSummary>& runs) {
  BatchFigures f;
  f.runs = static_cast<int>(runs.size());
  double ratio_sum = 0, xte_mean_sum = 0;
  for (const RunSummary& r : runs) {
    f.reached += r.outcome == Outcome::kReached;
    f.reached_without_collision += r.outcome == Outcome::kReached && r.collisions == 0;
    f.collisions += r.collisions;
    const double ratio = r.executed_time_s / r.planned_time_s;
    ratio_sum += ratio;
    f.time_ratio_max = std::max(f.time_ratio_max, ratio);
    f.cross_track_max_m = std::max(f.cross_track_max_m, r.cross_track_max_m);
    xte_mean_sum += r.cross_track_mean_m;
    f.simulated_s += r.executed_time_s;
  }
  const double n = static_cast<double>(runs.size());
  f.time_ratio_mean = ratio_sum / n;
  f.cross_track_mean_m = xte_mean_sum / n;
  return f;
}

void half_speed_times(const PlannedPath& p, const RunSummary& r, double v_max, double& executed, double& planned) {
  executed = planned = 0;
  for (std::size_t i = 0; i < p.segment_speed_mps.size(); ++i) {
    // below full speed by more than rounding: a slow edge of any factor below 1
    if (p.segment_speed_mps[i] < v_max * (1.0 - 1e-9)) {
      executed += r.segment_time_s[i];
      planned += (p.points[i + 1] - p.points[i]).norm() / p.segment_speed_mps[i];
    }
  }
}

}  // namespace aplnav::sim
