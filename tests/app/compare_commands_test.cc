// `aplnav compare`, run as a researcher runs it on the tiny world: the files it writes, the table it
// prints, --resume, and flags that cannot work named with what would.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::read_file;
using aplnav::test::run;
using aplnav::test::TempDir;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

std::string compare(const TempDir& dir, const std::string& flags) {
  return aplnav_binary() + " compare --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --participants 2 --iterations 3 " +
         "--sample 2 --no-plots --out " + dir.file("cmp") + " " + flags;
}

}  // namespace

TEST_CASE("compare command: a small grid writes the long and arms CSVs and the table it prints") {
  TempDir dir;
  const auto r = run(compare(dir, "--policies minvertex,random --learners feasible --users sim,rule"));
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("aplnav compare: 4 arms x 2 participants x 1 seed(s)"));
  CHECK_THAT(r.output, Contains("against the reference method minvertex/feasible on the same user"));
  // each arm against the reference method on its own user, never across users
  const std::string against = r.output.substr(r.output.find("against the reference method"));
  CHECK_THAT(against, Contains("random/feasible/sim") && Contains("random/feasible/rule"));
  CHECK(against.find("minvertex/feasible/rule") == std::string::npos);
  CHECK_THAT(r.output, Contains("baselines"));
  const std::string table = read_file(dir.file("cmp/table.txt"));
  CHECK_THAT(r.output, Contains(table.substr(0, table.find('\n'))));
  for (const char* arm : {"minvertex/feasible/sim", "random/feasible/sim", "minvertex/feasible/rule",
                          "random/feasible/rule"}) {
    CHECK_THAT(table, Contains(arm));
  }
  // long.csv: a header and, per participant and arm, iteration 0 and one row per answer
  const std::string long_csv = read_file(dir.file("cmp/long.csv"));
  CHECK_THAT(long_csv.substr(0, long_csv.find('\n')), Contains("iteration") && Contains("regret"));
  CHECK(fs::exists(dir.file("cmp/arms.csv")));
  CHECK(fs::exists(dir.file("cmp/logs/s1/p01/minvertex-feasible-sim.jsonl")));
  CHECK(fs::exists(dir.file("cmp/rules/s1/p02.yaml")));
  CHECK_FALSE(fs::exists(dir.file("cmp/plots")));

  // --resume on the finished folder reads the logs back and writes the same files
  const auto again = run(compare(dir, "--policies minvertex,random --learners feasible --users sim,rule --resume"));
  REQUIRE(again.exit_code == 0);
  CHECK(read_file(dir.file("cmp/table.txt")) == table);
  CHECK(read_file(dir.file("cmp/long.csv")) == long_csv);
}

TEST_CASE("compare command: flags that cannot work are errors naming the flag and what would be right") {
  TempDir dir;
  const auto no_out = run(aplnav_binary() + " compare --world " + APLNAV_SOURCE_DIR + "/worlds/tiny");
  CHECK(no_out.exit_code == 2);
  CHECK_THAT(no_out.output, Contains("aplnav: error:") && Contains("--out"));

  const auto policy = run(compare(dir, "--policies minvertex,greedy"));
  CHECK(policy.exit_code == 2);
  CHECK_THAT(policy.output, Contains("greedy") && Contains("maxregret"));

  const auto empty = run(compare(dir, "--policies minvertex,,random"));
  CHECK(empty.exit_code == 2);
  CHECK_THAT(empty.output, Contains("--policies") && Contains("empty"));

  const auto user = run(compare(dir, "--users oracle"));
  CHECK(user.exit_code == 2);
  CHECK_THAT(user.output, Contains("unknown user 'oracle'") && Contains("lexicographic"));

  const auto posterior = run(compare(dir, "--policies volume --learners feasible"));
  CHECK(posterior.exit_code == 2);
  CHECK_THAT(posterior.output, Contains("need a posterior"));

  const auto reference = run(compare(dir, "--policies minvertex --learners feasible --users sim --reference x/y"));
  CHECK(reference.exit_code == 2);
  CHECK_THAT(reference.output, Contains("x/y") && Contains("policy/learner"));
}

TEST_CASE("compare command: two shards and compare merge give the single run's table and CSVs") {
  TempDir dir;
  const std::string grid = "--policies minvertex,random --learners feasible --users sim";
  REQUIRE(run(compare(dir, grid)).exit_code == 0);
  for (int i = 0; i < 2; ++i) {
    const auto r = run(aplnav_binary() + " compare --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --participants 2 " +
                       "--iterations 3 --sample 2 --no-plots " + grid + " --shard " + std::to_string(i) + "/2 --out " +
                       dir.file("shard" + std::to_string(i)));
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("shard " + std::to_string(i) + "/2: 2 sessions") && Contains("compare merge"));
  }
  const auto merged = run(aplnav_binary() + " compare merge " + dir.file("merged") + " " + dir.file("shard0") + " " +
                          dir.file("shard1") + " --no-plots");
  REQUIRE(merged.exit_code == 0);
  CHECK_THAT(merged.output, Contains("merged 2 shard(s), 4 sessions"));
  for (const char* f : {"table.txt", "long.csv", "arms.csv", "logs/s1/p02/random-feasible-sim.jsonl"}) {
    INFO(f);
    CHECK(read_file(dir.file(std::string("merged/") + f)) == read_file(dir.file(std::string("cmp/") + f)));
  }
  const auto missing = run(aplnav_binary() + " compare merge " + dir.file("m2") + " " + dir.file("shard0"));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, Contains("aplnav: error:") && Contains("in no shard given") && Contains("1/2"));
  const auto bad = run(aplnav_binary() + " compare --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --shard 2/2 --out " +
                       dir.file("x"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Contains("--shard 2/2"));
}
