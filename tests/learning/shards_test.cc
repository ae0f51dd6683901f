// Shards and their merge (learning/shards.h) on the tiny world: the merged study and comparison are the
// single-machine run byte for byte, a shard cut mid-way and resumed ends the same, and every way the
// shards can fail to fit is an input error naming what is wrong.
#include "learning/shards.h"

#include <filesystem>
#include <fstream>
#include <map>

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::learning;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

StudyOptions small_study(const std::string& out) {
  StudyOptions o;
  o.world_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.participants = 5;
  o.session.iterations = 3;
  o.session.sample = 2;
  o.session.diagnostics = 3;
  o.jobs = 2;
  o.out_dir = out;
  return o;
}

CompareOptions small_compare(const std::string& out) {
  CompareOptions o;
  o.world_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.policies = {"minvertex", "random"};
  o.users = {"sim", "rule"};
  o.participants = 3;
  o.seeds = 2;
  o.session.iterations = 3;
  o.session.sample = 2;
  o.session.diagnostics = 3;
  o.jobs = 2;
  o.out_dir = out;
  return o;
}

// Every file under `dir`, relative path -> contents.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = test::read_file(e.path().string());
  }
  return out;
}

// The whole run's files (everything but the shards' own manifests and rows).
void check_same(const fs::path& whole, const fs::path& merged) {
  const auto a = files_of(whole), b = files_of(merged);
  REQUIRE(a.size() == b.size());
  for (const auto& [name, text] : a) {
    INFO(name);
    REQUIRE(b.count(name));
    CHECK(b.at(name) == text);
  }
}

}  // namespace

TEST_CASE("shards: a study in three shards merges to the single-machine study, byte for byte") {
  test::TempDir dir;
  run_study(small_study(dir.file("whole")));
  std::vector<std::string> shards;
  std::size_t total = 0;
  for (int i = 0; i < 3; ++i) {
    StudyOptions o = small_study(dir.file("shard" + std::to_string(i)));
    o.shard = Shard{i, 3};
    o.jobs = 1 + i % 2;  // the number of threads never matters
    const StudyResult r = run_study(o);
    total += r.rows.size();
    CHECK(r.rows.size() == (i < 2 ? 2u : 1u));  // participants i with i mod 3 = I
    CHECK(fs::exists(dir.file("shard" + std::to_string(i) + "/shard.json")));
    CHECK_FALSE(fs::exists(dir.file("shard" + std::to_string(i) + "/results.txt")));
    shards.push_back(dir.file("shard" + std::to_string(i)));
  }
  CHECK(total == 5);
  // any order of the shards
  const StudyResult merged = merge_study(dir.file("merged"), {shards[2], shards[0], shards[1]}, 2, true);
  CHECK(merged.rows.size() == 5);
  check_same(dir.file("whole"), dir.file("merged"));
}

TEST_CASE("shards: a comparison in four shards merges to the single-machine comparison, byte for byte") {
  test::TempDir dir;
  CompareOptions whole = small_compare(dir.file("whole"));
  whole.plots = false;
  run_compare(whole);
  std::vector<std::string> shards;
  for (int i = 0; i < 4; ++i) {
    CompareOptions o = small_compare(dir.file("shard" + std::to_string(i)));
    o.shard = Shard{i, 4};
    const CompareResult r = run_compare(o);
    CHECK(r.runs.size() == 6u);  // 2 seeds x 3 participants x 4 arms = 24 sessions over 4 shards
    shards.push_back(dir.file("shard" + std::to_string(i)));
  }
  merge_compare(dir.file("merged"), shards, 1, false);
  check_same(dir.file("whole"), dir.file("merged"));
}

TEST_CASE("shards: a shard killed mid-way and run again with --resume ends as if never interrupted") {
  test::TempDir dir;
  StudyOptions o = small_study(dir.file("shard"));
  o.shard = Shard{1, 2};
  run_study(o);
  const std::string log = dir.file("shard/logs/p02.jsonl");
  const std::string full = test::read_file(log);
  // cut inside the third record, as a kill would leave it
  std::size_t cut = full.find('\n', full.find('\n', full.find('\n') + 1) + 1) + 7;
  std::ofstream(log, std::ios::binary | std::ios::trunc) << full.substr(0, cut);
  // merging it now is refused, naming the session
  StudyOptions first = small_study(dir.file("first"));
  first.shard = Shard{0, 2};
  run_study(first);
  CHECK_THROWS_WITH(merge_study(dir.file("m1"), {dir.file("first"), dir.file("shard")}, 1, false),
                    Contains("p02.jsonl") && Contains("not ended"));
  // and the next participant had not started
  fs::remove(dir.file("shard/logs/p04.jsonl"));
  CHECK_THROWS_WITH(merge_study(dir.file("m1"), {dir.file("first"), dir.file("shard")}, 1, false),
                    Contains("p04.jsonl is missing"));
  // requeued with --resume
  o.resume = true;
  run_study(o);
  CHECK(test::read_file(log) == full);
  run_study(small_study(dir.file("whole")));
  merge_study(dir.file("merged"), {dir.file("first"), dir.file("shard")}, 2, true);
  check_same(dir.file("whole"), dir.file("merged"));
}

TEST_CASE("shards: shards that do not fit together are refused, naming what is wrong") {
  test::TempDir dir;
  auto shard = [&](const std::string& name, int i, int n, int iterations) {
    StudyOptions o = small_study(dir.file(name));
    o.participants = 4;
    o.session.iterations = iterations;
    o.shard = Shard{i, n};
    o.plots = false;
    run_study(o);
    return dir.file(name);
  };
  const std::string a = shard("a", 0, 2, 2), b = shard("b", 1, 2, 2);
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a}, 1, false),
                    Contains("2 of 4 sessions are in no shard given") && Contains("logs/p02.jsonl") &&
                        Contains("shards not given: 1/2"));
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, a}, 1, false), Contains("shard 0/2 given twice"));
  const std::string c = shard("c", 1, 2, 3);
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, c}, 1, false),
                    Contains("another configuration") && Contains("config.session.iterations: 2 vs 3"));
  const std::string d = shard("d", 1, 3, 2);
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, d}, 1, false), Contains("shard of 3"));
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, dir.file("nothing")}, 1, false), Contains("has no shard.json"));
  // a comparison's shard is not a study's
  CompareOptions co = small_compare(dir.file("cmp"));
  co.shard = Shard{0, 2};
  co.plots = false;
  run_compare(co);
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, dir.file("cmp")}, 1, false),
                    Contains("shard of aplnav compare, not of aplnav study"));
  // a log listed but gone
  fs::remove(dir.file("b/logs/p02.jsonl"));
  CHECK_THROWS_WITH(merge_study(dir.file("m"), {a, b}, 1, false), Contains("b/logs/p02.jsonl is missing"));
  CHECK_THROWS_WITH(parse_shard("4/4", "--shard"), Contains("0 <= I < N"));
  CHECK_THROWS_WITH(parse_shard("1", "--shard"), Contains("I/N"));
  CHECK_THROWS_WITH(parse_shard("1/2x", "--shard"), Contains("I/N"));
  CHECK(parse_shard("3/8", "--shard").index == 3);
}
