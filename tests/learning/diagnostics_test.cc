// Per-iteration diagnostics (learning/diagnostics.h) on enumerated small problems: the width of F only
// shrinks, the regret is the hidden-cost excess of the current specification, the records are logged
// and a resumed log reproduces them.
#include "learning/diagnostics.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "learning/session_log.h"
#include "tests/learning/enumerated_problem.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::learning;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;
namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

SessionOptions with_diagnostics(std::uint64_t seed) {
  SessionOptions o;
  o.iterations = 8;
  o.sample = 2;
  o.seed = seed;
  o.diagnostics = 6;
  return o;
}

}  // namespace

TEST_CASE("diagnostics: the box has width 1, a point 0, and answers only narrow F") {
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
  FeasibleSpace box(problem.lower(), problem.upper());
  CHECK(normalised_width(box) == Approx(1.0));
  CHECK(distinct_optimal_paths(box, problem, {0, 1}, 6, 3) >= 1.0);
  CHECK(distinct_optimal_paths(box, problem, {}, 6, 3) == 0.0);
  FeasibleSpace point(problem.lower(), problem.lower());
  CHECK(normalised_width(point) == Approx(0.0).margin(1e-12));
  CHECK(distinct_optimal_paths(point, problem, {0, 1, 2}, 6, 3) == Approx(1.0));
}

TEST_CASE("diagnostics: logged after every answer, the width never grows, the regret is the hidden-cost excess") {
  const fs::path dir = fs::temp_directory_path() / ("aplnav_diag_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
  const planner::Weights w_star = hidden_weight(problem, 4);
  auto user = make_simulated_user("sim", w_star, SimulatedUserParams{}, 4);
  RunOptions run;
  run.log_path = (dir / "d.jsonl").string();
  const SessionReport r = run_session(problem, with_diagnostics(4), *user, {{"world", "grid"}}, run);
  REQUIRE(r.iterations >= 2);
  REQUIRE(r.diagnostics.size() == static_cast<std::size_t>(r.iterations));
  const auto records = read_log(run.log_path, false);
  CHECK(records.front()["diagnostics"]["samples"] == 6);
  int logged = 0;
  for (const auto& rec : records) logged += rec["type"] == "diagnostics";
  CHECK(logged == r.iterations);
  double width = 1.0 + 1e-12;
  for (std::size_t i = 0; i < r.diagnostics.size(); ++i) {
    const Diagnostics& d = r.diagnostics[i];
    CHECK(d.iteration == static_cast<int>(i) + 1);
    CHECK(d.width <= width);
    width = d.width;
    CHECK(d.regret >= -1e-12);
    CHECK(d.time_ratio_task > 0);
    CHECK(d.distinct_paths >= 1.0);
  }
  // the last diagnostics judge the final specification, as the final record does
  CHECK(r.diagnostics.back().regret == Approx(r.hidden_excess_final).margin(1e-12));
  CHECK(r.diagnostics.back().alpha_all == r.alpha_all);

  // cut after every record and resumed: the same log, diagnostics included
  const std::string full = read_all(run.log_path);
  std::size_t cut = full.find('\n', full.find("\"diagnostics\"", full.find('\n') + 1));
  REQUIRE(cut != std::string::npos);
  const fs::path part = dir / "part.jsonl";
  std::ofstream(part, std::ios::binary) << full.substr(0, cut + 1);
  RunOptions again;
  again.log_path = part.string();
  again.resume = true;
  auto user2 = make_simulated_user("sim", w_star, SimulatedUserParams{}, 4);
  run_session(problem, with_diagnostics(4), *user2, {{"world", "grid"}}, again);
  CHECK(read_all(part) == full);
  fs::remove_all(dir);
}
