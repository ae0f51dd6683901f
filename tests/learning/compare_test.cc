// Comparing methods (learning/compare.h) on the tiny world: arms are paired on the same participants,
// the outputs do not depend on the number of threads, a resumed comparison gives the same files, and
// the table and CSVs hold what they promise.
#include "learning/compare.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::learning;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

CompareOptions tiny_grid(const fs::path& out, int jobs) {
  CompareOptions o;
  o.world_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.policies = {"minvertex", "random"};
  o.learners = {"feasible"};
  o.users = {"sim", "noisy"};
  o.participants = 3;
  o.seeds = 2;
  o.session.iterations = 4;
  o.session.sample = 2;
  o.session.diagnostics = 4;
  o.jobs = jobs;
  o.out_dir = out.string();
  o.plots = false;
  return o;
}

}  // namespace

TEST_CASE("compare: the grid's arms, with posterior policies only beside a learner that keeps one") {
  CompareOptions o;
  o.policies = {"minvertex", "volume"};
  o.learners = {"feasible", "bayes"};
  o.users = {"sim"};
  const auto arms = compare_arms(o);
  std::set<std::string> names;
  for (const Arm& a : arms) names.insert(a.name());
  CHECK(names == std::set<std::string>{"minvertex/feasible/sim", "minvertex/bayes/sim", "volume/bayes/sim"});
  o.learners = {"feasible"};
  o.policies = {"volume"};
  CHECK_THROWS_WITH(compare_arms(o), Contains("need a posterior"));
  o.policies = {"greedy"};
  CHECK_THROWS_WITH(compare_arms(o), Contains("'greedy'"));
  o.policies = {"minvertex"};
  o.users = {"oracle"};
  CHECK_THROWS_WITH(compare_arms(o), Contains("unknown user 'oracle'"));
  o.users = {"sim"};
  o.learners = {"psychic"};
  CHECK_THROWS_AS(compare_arms(o), InputError);
}

TEST_CASE("compare: every (seed, participant, arm) runs once, on the same participant whatever the arm") {
  test::TempDir dir;
  const CompareResult r = run_compare(tiny_grid(dir.path(), 2));
  REQUIRE(r.arms.size() == 4);
  REQUIRE(r.runs.size() == 2 * 3 * 4);
  std::set<std::tuple<std::uint64_t, int, std::size_t>> seen;
  for (const ArmRun& run : r.runs) {
    CHECK(seen.insert({run.study_seed, run.participant, run.arm}).second);
    // iteration 0 (the no-learning start) and one row per answer
    CHECK(run.diagnostics.size() == static_cast<std::size_t>(run.row.iterations) + 1);
    CHECK(run.diagnostics.front().iteration == 0);
    CHECK(run.diagnostics.front().regret == Approx(run.row.hidden_cost_excess_no_learning));
  }
  // paired: the same participant draws the same rules and specification in every arm
  for (const ArmRun& a : r.runs) {
    for (const ArmRun& b : r.runs) {
      if (a.study_seed != b.study_seed || a.participant != b.participant) continue;
      CHECK(a.row.n_rules == b.row.n_rules);
      CHECK(a.row.time_ratio_task_initial == b.row.time_ratio_task_initial);
      if (r.arms[a.arm].user == r.arms[b.arm].user) {
        CHECK(a.row.hidden_cost_excess_initial == b.row.hidden_cost_excess_initial);
      }
    }
  }
  // the files
  const std::string long_csv = test::read_file(dir.file("long.csv"));
  CHECK_THAT(long_csv, Catch::StartsWith("seed,participant,policy,learner,user,iteration,regret,time_ratio_task,"));
  std::size_t rows = 0;
  for (const ArmRun& run : r.runs) rows += run.diagnostics.size();
  CHECK(static_cast<std::size_t>(std::count(long_csv.begin(), long_csv.end(), '\n')) == rows + 1);
  const std::string table = test::read_file(dir.file("table.txt"));
  for (const Arm& a : r.arms) CHECK_THAT(table, Contains(a.name()));
  CHECK_THAT(table, Contains("against the reference method minvertex/feasible on the same user") && Contains("Holm") &&
                        Contains("no-learning"));
  CHECK(fs::exists(dir.file("arms.csv")));
  CHECK(fs::exists(dir.file("logs/s1/p01/minvertex-feasible-sim.jsonl")));
  CHECK(fs::exists(dir.file("rules/s2/p03.yaml")));
}

TEST_CASE("compare: the outputs do not depend on the thread count, and a resumed comparison gives the same") {
  test::TempDir one, two;
  run_compare(tiny_grid(one.path(), 1));
  run_compare(tiny_grid(two.path(), 3));
  for (const char* f : {"long.csv", "arms.csv", "table.txt"}) {
    INFO(f);
    CHECK(test::read_file(one.file(f)) == test::read_file(two.file(f)));
  }
  // cut one log after its header, drop another's final record: resumed, the same files
  const std::string cut = one.file("logs/s1/p02/random-feasible-noisy.jsonl");
  std::string text = test::read_file(cut);
  std::ofstream(cut, std::ios::binary) << text.substr(0, text.find('\n') + 1);
  const std::string open = one.file("logs/s2/p01/minvertex-feasible-sim.jsonl");
  text = test::read_file(open);
  std::ofstream(open, std::ios::binary) << text.substr(0, text.rfind("{\"", text.size() - 2));
  CompareOptions again = tiny_grid(one.path(), 2);
  again.resume = true;
  run_compare(again);
  for (const char* f : {"long.csv", "arms.csv", "table.txt"}) {
    INFO(f);
    CHECK(test::read_file(one.file(f)) == test::read_file(two.file(f)));
  }
  CHECK(test::read_file(cut) == test::read_file(two.file("logs/s1/p02/random-feasible-noisy.jsonl")));
}

TEST_CASE("compare: bad options are input errors naming the flag") {
  test::TempDir dir;
  CompareOptions o = tiny_grid(dir.path(), 1);
  o.participants = 0;
  CHECK_THROWS_WITH(run_compare(o), Contains("--participants"));
  o = tiny_grid(dir.path(), 1);
  o.reference = "nope/feasible";
  CHECK_THROWS_WITH(run_compare(o), Contains("--reference nope/feasible"));
  o.reference = "random/feasible/sim";  // an arm, not a method
  CHECK_THROWS_WITH(run_compare(o), Contains("give policy/learner"));
  o = tiny_grid(dir.path(), 1);
  o.out_dir.clear();
  CHECK_THROWS_WITH(run_compare(o), Contains("--out"));
}
