// Parallel runs of planned paths (sim/batch.h): the same summaries whatever the number of workers,
// every result handed over once, and the batch's figures from the summaries.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/batch.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <mutex>
#include <set>

#include "models/robot_model.h"
#include "sim/scene_builder.h"
#include "tests/test_util.h"
#include "worlds/errors.h"
#include "worlds/world.h"

namespace fs = std::filesystem;
using namespace aplnav;
using namespace aplnav::sim;

namespace {

PlannedPath make_path(std::vector<Vec2> points, std::vector<double> speeds) {
  PlannedPath p;
  p.points = std::move(points);
  p.segment_speed_mps = std::move(speeds);
  return p;
}

// The tiny world's scene in a folder of its own (CTest runs this file's test cases as parallel
// processes: a shared folder would be removed under another one's feet).
struct Tiny {
  World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  test::TempDir dir;
  SceneInfo scene;
  Tiny() { scene = write_scene(world, robot, SceneOptions{}, dir.path().string()); }
};

}  // namespace

TEST_CASE("batch: summaries come in path order and do not depend on the number of workers") {
  Tiny t;
  // west -> east below the block at two speeds, the second path with a half-speed stretch
  const std::vector<PlannedPath> paths = {
      make_path({{1.2, 4.0}, {2.5, 1.6}, {9.0, 1.6}, {10.8, 3.0}}, {0.6, 0.6, 0.6}),
      make_path({{1.2, 4.0}, {2.5, 1.6}, {9.0, 1.6}, {10.8, 3.0}}, {0.6, 0.3, 0.6}),
      make_path({{1.2, 4.0}, {2.5, 1.6}, {6.0, 1.6}}, {0.5, 0.5})};
  BatchOptions one;
  one.jobs = 1;
  BatchOptions two;
  two.jobs = 2;
  std::mutex m;
  std::set<std::size_t> seen;
  const auto serial = run_batch(t.scene.xml_path, t.robot, paths, one);
  const auto parallel = run_batch(t.scene.xml_path, t.robot, paths, two, [&](std::size_t i, const RunResult& r) {
    std::lock_guard lock(m);
    CHECK(seen.insert(i).second);
    CHECK_FALSE(r.trajectory.empty());
  });
  CHECK(seen.size() == paths.size());
  REQUIRE(serial.size() == paths.size());
  REQUIRE(parallel.size() == paths.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    CHECK(serial[i].outcome == Outcome::kReached);
    CHECK(serial[i].executed_time_s == parallel[i].executed_time_s);
    CHECK(serial[i].cross_track_max_m == parallel[i].cross_track_max_m);
    CHECK(serial[i].steps == parallel[i].steps);
  }
  // the slower second path takes longer than the first
  CHECK(serial[1].executed_time_s > serial[0].executed_time_s);

  // the figures of the batch
  const BatchFigures f = batch_figures(serial);
  CHECK(f.runs == 3);
  CHECK(f.reached == 3);
  CHECK(f.reached_without_collision == 3);
  double sim = 0, ratio_max = 0;
  for (const RunSummary& r : serial) {
    sim += r.executed_time_s;
    ratio_max = std::max(ratio_max, r.executed_time_s / r.planned_time_s);
  }
  CHECK(f.simulated_s == Approx(sim));
  CHECK(f.time_ratio_max == ratio_max);

  // slow segments: of the paths at v_max = 0.6 only the second has one (planned below v_max)
  double executed = 0, planned = 0;
  half_speed_times(paths[0], serial[0], 0.6, executed, planned);
  CHECK(planned == 0);
  half_speed_times(paths[1], serial[1], 0.6, executed, planned);
  CHECK(planned == Approx(6.5 / 0.3));
  CHECK(executed > 0);
}

TEST_CASE("batch: the workers share one compiled model, and each result equals a simulation of its own") {
  Tiny t;
  const std::vector<PlannedPath> paths = {
      make_path({{1.2, 4.0}, {2.5, 1.6}, {9.0, 1.6}, {10.8, 3.0}}, {0.6, 0.6, 0.6}),
      make_path({{1.2, 4.0}, {2.5, 1.6}, {6.0, 1.6}}, {0.5, 0.5}),
      make_path({{1.2, 4.0}, {2.5, 1.6}, {9.0, 1.6}, {10.8, 3.0}}, {0.6, 0.3, 0.6})};
  const SharedModel model = load_shared_mjcf(t.scene.xml_path);
  BatchOptions two;
  two.jobs = 2;
  std::mutex m;
  std::vector<RunResult> batch_results(paths.size());
  long max_owners = 0;
  const auto summaries = run_batch(model, t.scene.xml_path, t.robot, paths, two, [&](std::size_t i, const RunResult& r) {
    std::lock_guard lock(m);
    batch_results[i] = r;
    max_owners = std::max(max_owners, model.use_count());
  });
  // while a result comes in, this test's handle and those of the workers still running (the worker
  // reporting it among them; a worker out of paths may already have let go, so 2 or 3): the workers run
  // on this model, none compiled one of its own
  CHECK(max_owners >= 2);
  CHECK(max_owners <= 3);
  CHECK(model.use_count() == 1);

  // one fresh simulation (own compile) per path gives bit-identical summaries and trajectories
  REQUIRE(summaries.size() == paths.size());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    Simulation alone(t.scene.xml_path, t.robot);
    const RunResult r = alone.run(paths[i]);
    const RunSummary& a = r.summary;
    const RunSummary& b = summaries[i];
    CHECK(a.outcome == b.outcome);
    CHECK(a.executed_time_s == b.executed_time_s);
    CHECK(a.steps == b.steps);
    CHECK(a.driven_distance_m == b.driven_distance_m);
    CHECK(a.cross_track_max_m == b.cross_track_max_m);
    CHECK(a.cross_track_mean_m == b.cross_track_mean_m);
    CHECK(a.goal_error_m == b.goal_error_m);
    CHECK(a.collisions == b.collisions);
    CHECK(a.segment_time_s == b.segment_time_s);
    const auto& ta = r.trajectory;
    const auto& tb = batch_results[i].trajectory;
    REQUIRE(ta.size() == tb.size());
    for (std::size_t k = 0; k < ta.size(); ++k) {
      CHECK(ta[k].x_m == tb[k].x_m);
      CHECK(ta[k].y_m == tb[k].y_m);
      CHECK(ta[k].theta_rad == tb[k].theta_rad);
    }
  }
}

TEST_CASE("batch: no worker is an input error, no path gives no summary") {
  Tiny t;
  BatchOptions none;
  none.jobs = 0;
  CHECK_THROWS_AS(run_batch(t.scene.xml_path, t.robot, {}, none), InputError);
  CHECK(run_batch(t.scene.xml_path, t.robot, {}, BatchOptions{}).empty());
}
