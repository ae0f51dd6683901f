// The study design (study/design.h): reading design.yaml with errors naming file:line, and the
// assignments (balanced blocks, the Latin square, the table) and seed rules.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "study/design.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav::study;
using aplnav::test::TempDir;

namespace {

std::string write(TempDir& dir, const std::string& text) {
  const std::string path = dir.file("design.yaml");
  std::ofstream(path) << text;
  return path;
}

StudyDesign of_three(AssignmentRule rule) {
  StudyDesign d;
  for (const char* n : {"a", "b", "c"}) {
    StudyCondition c;
    c.name = n;
    d.conditions.push_back(c);
  }
  d.assignment = rule;
  return d;
}

}  // namespace

TEST_CASE("design: a file of two conditions and a table is read with every field") {
  TempDir dir;
  const StudyDesign d = load_design(write(dir,
                                          "conditions:\n"
                                          "  - name: paper\n"
                                          "    policy: minvertex\n"
                                          "    sample: 5\n"
                                          "    iterations: 12\n"
                                          "  - name: bayes_random\n"
                                          "    policy: random\n"
                                          "    learner: bayes\n"
                                          "    sample: all\n"
                                          "    seed: 42\n"
                                          "assignment: table\n"
                                          "table:\n"
                                          "  p01: paper\n"
                                          "  P02: bayes_random\n"));
  REQUIRE(d.conditions.size() == 2);
  CHECK(d.conditions[0].iterations == 12);
  CHECK(d.conditions[0].seed_rule == SeedRule::kParticipant);
  CHECK(d.conditions[1].learner == "bayes");
  CHECK(d.conditions[1].sample == 0);
  CHECK(d.conditions[1].seed_rule == SeedRule::kFixed);
  CHECK(d.conditions[1].fixed_seed == 42);
  CHECK(d.assignment == AssignmentRule::kTable);
  CHECK(d.table == std::map<std::string, std::string>{{"P01", "paper"}, {"P02", "bayes_random"}});
  CHECK(d.assign(0, "P02", 1)->name == "bayes_random");
  CHECK(d.assign(5, "P01", 1)->name == "paper");
  CHECK(d.assign(0, "P03", 1) == nullptr);
  CHECK(session_seed(d.conditions[1], 1, "P02") == 42);
}

TEST_CASE("design: the participant's SUS score is shown only when show_sus_score says so") {
  TempDir dir;
  CHECK_FALSE(load_design(write(dir, "conditions:\n  - name: a\n")).show_sus_score);
  CHECK_FALSE(single_condition_design(StudyCondition{}).show_sus_score);
  CHECK(load_design(write(dir, "show_sus_score: true\nconditions:\n  - name: a\n")).show_sus_score);
  CHECK_FALSE(load_design(write(dir, "conditions:\n  - name: a\nshow_sus_score: false\n")).show_sus_score);
}

TEST_CASE("design: a condition's scenario fields are read, paths from the design file's folder") {
  TempDir dir;
  std::filesystem::create_directories(dir.file("site"));
  std::ofstream(dir.file("robot.urdf")) << "<robot name='r'/>\n";
  const StudyDesign d = load_design(write(dir,
                                          "conditions:\n"
                                          "  - name: coarse\n"
                                          "    lattice: 1.0\n"
                                          "  - name: fine\n"
                                          "    world: site\n"
                                          "    lattice: 0.5\n"
                                          "    radius: 0.25\n"
                                          "    v_max: 0.8\n"
                                          "    connectivity: 8\n"
                                          "    eps: 0.02\n"
                                          "    robot: robot.urdf\n"));
  REQUIRE(d.conditions.size() == 2);
  CHECK(d.conditions[0].scenario == nlohmann::json{{"lattice", 1.0}});
  CHECK(d.conditions[0].robot.empty());
  CHECK_THAT(d.conditions[0].where, Catch::EndsWith("design.yaml:2"));
  const std::string site = std::filesystem::path(dir.file("site")).lexically_normal().string();
  CHECK(d.conditions[1].scenario == nlohmann::json{{"world", site}, {"lattice", 0.5}, {"radius", 0.25},
                                                   {"v_max", 0.8}, {"connectivity", 8}, {"eps", 0.02}});
  CHECK(d.conditions[1].robot == std::filesystem::path(dir.file("robot.urdf")).lexically_normal().string());
  CHECK_THAT(d.conditions[1].field_where.at("lattice"), Catch::EndsWith("design.yaml:6:14"));
  // the settings the database compares do not hold the scenario (it is kept apart)
  CHECK(d.conditions[1].settings_json() == StudyCondition{}.settings_json());
}

TEST_CASE("design: malformed scenario fields are refused naming the line and the field") {
  TempDir dir;
  const auto fails = [&](const std::string& field, const std::string& message) {
    INFO(field);
    CHECK_THROWS_WITH(load_design(write(dir, "conditions:\n  - name: a\n    " + field + "\n")),
                      Catch::Contains("design.yaml:3:") && Catch::Contains(message));
  };
  fails("lattice: fine", "lattice");
  fails("lattice: 0", "lattice is 0; give a positive lattice step [m]");
  fails("lattice: -0.5", "lattice is -0.5");
  fails("radius: -1", "radius is -1; give a clearance of 0 or more");
  fails("v_max: 0", "v_max is 0; give a positive speed");
  fails("connectivity: 12", "connectivity is 12; give 8 or 16");
  fails("connectivity: 8.5", "connectivity");
  fails("eps: 1", "eps is 1; give a number between 0 and 1");
  fails("world: nowhere", "world 'nowhere' not found");
  fails("world: [a]", "world");
  fails("robot: none.urdf", "robot 'none.urdf' not found");
  fails("snap: 1", "snap");
  fails("unknown_is_obstacle: false", "unknown_is_obstacle");
}

TEST_CASE("design: malformed files are refused naming the line and the field") {
  TempDir dir;
  const auto fails = [&](const std::string& text, const std::string& message) {
    INFO(text);
    CHECK_THROWS_WITH(load_design(write(dir, text)),
                      Catch::Contains("design.yaml") && Catch::Contains(message));
  };
  fails("assignment: balanced\n", "conditions");
  fails("conditions: []\n", "one or more conditions");
  fails("conditions:\n  - name: a\n    polcy: random\n", "polcy");
  fails("conditions:\n  - name: a b\n", "condition name 'a b'");
  fails("conditions:\n  - name: a\n  - name: a\n", ":3:5: condition 'a' is named twice");
  fails("conditions:\n  - name: a\n    policy: nosuch\n", ":3:");
  fails("conditions:\n  - name: a\n    learner: nosuch\n", ":3:");
  fails("conditions:\n  - name: a\n    policy: volume\n", "condition 'a'");  // volume needs the bayes learner
  fails("conditions:\n  - name: a\n    iterations: 21\n", "iterations is 21; the study allows 1 to 20");
  fails("conditions:\n  - name: a\n    iterations: 0\n", "iterations is 0");
  fails("conditions:\n  - name: a\n    sample: 0\n", "sample must be a positive number");
  fails("conditions:\n  - name: a\n    seed: -3\n", "seed must be participant, condition or a number");
  fails("conditions:\n  - name: a\n    seed: [1]\n", "18 digits, not a list");
  fails("conditions:\n  - name: a\nassignment: random\n", "assignment 'random' is not one of");
  fails("conditions:\n  - name: a\nshow_sus_score: sometimes\n", ":3:17: show_sus_score must be true or false");
  fails("conditions:\n  - name: a\nshow_sus_score: [true]\n", ":3:17: show_sus_score must be true or false");
  fails("conditions:\n  - name: a\nshow_sus: true\n", "show_sus");
  fails("conditions:\n  - name: a\ntable:\n  P1: a\n", "only read with 'assignment: table'");
  fails("conditions:\n  - name: a\nassignment: table\n", "table");
  fails("conditions:\n  - name: a\nassignment: table\ntable:\n  P1: b\n", ":5:7: participant P1: no condition is named 'b'");
  fails("conditions:\n  - name: a\nassignment: table\ntable:\n  P1: a\n  p1: a\n", "listed twice");
  fails("conditions:\n  - name: a\nassignment: table\ntable:\n  P 1: a\n", "participant id 'P 1'");
}

TEST_CASE("design: balanced blocks hold each condition once, in orders that vary and repeat after a restart") {
  const StudyDesign d = of_three(AssignmentRule::kBalanced);
  std::set<std::string> orders;
  for (std::int64_t block = 0; block < 40; ++block) {
    std::string order;
    for (std::int64_t place = 0; place < 3; ++place) order += d.assign(block * 3 + place, "X", 7)->name;
    std::string sorted = order;
    std::sort(sorted.begin(), sorted.end());
    CHECK(sorted == "abc");
    orders.insert(order);
  }
  CHECK(orders.size() == 6);  // every order of three turns up in 40 blocks
  // the same study seed gives the same sequence; another seed another one
  std::string first, again, other;
  for (std::int64_t i = 0; i < 30; ++i) {
    first += d.assign(i, "X", 7)->name;
    again += d.assign(i, "Y", 7)->name;
    other += d.assign(i, "X", 8)->name;
  }
  CHECK(first == again);
  CHECK(first != other);
}

TEST_CASE("design: the latin square puts every condition at every place of a block equally often") {
  const StudyDesign d = of_three(AssignmentRule::kLatinSquare);
  std::map<std::pair<std::int64_t, std::string>, int> at;  // (place, condition) -> count
  for (std::int64_t i = 0; i < 9; ++i) ++at[{i % 3, d.assign(i, "X", 1)->name}];
  CHECK(at.size() == 9);
  for (const auto& [key, n] : at) CHECK(n == 1);
  CHECK(d.assign(0, "X", 1)->name == "a");
  CHECK(d.assign(3, "X", 1)->name == "b");
  CHECK(d.assign(6, "X", 1)->name == "c");
}

TEST_CASE("design: seed rules: per participant, per condition, fixed") {
  StudyCondition c;
  c.name = "a";
  CHECK(session_seed(c, 1, "P1") != session_seed(c, 1, "P2"));
  CHECK(session_seed(c, 1, "P1") != session_seed(c, 2, "P1"));
  c.seed_rule = SeedRule::kCondition;
  CHECK(session_seed(c, 1, "P1") == session_seed(c, 1, "P2"));
  StudyCondition b = c;
  b.name = "b";
  CHECK(session_seed(c, 1, "P1") != session_seed(b, 1, "P1"));
  c.seed_rule = SeedRule::kFixed;
  c.fixed_seed = 99;
  CHECK(session_seed(c, 1, "P1") == 99);
  CHECK(session_seed(c, 1, "P2") == 99);
  // every seed fits SQLite's signed integers
  for (std::uint64_t s = 0; s < 100; ++s) CHECK(session_seed(b, s, "P") <= 0x7fffffffffffffffULL);
}
