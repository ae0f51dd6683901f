#include "learning/final_spec.h"

#include <catch2/catch.hpp>

#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/rules.h"
#include "learning/session_log.h"
#include "tests/test_util.h"
#include "worlds/world.h"

using aplnav::learning::final_weights_for;
using aplnav::learning::read_final_specification;
using aplnav::test::TempDir;

namespace {

struct Tiny {
  aplnav::World world = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  aplnav::planner::LatticeGraph graph = aplnav::planner::build_lattice_graph(world);
  aplnav::planner::RuleSet rules = aplnav::planner::load_rules(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  aplnav::planner::ConstraintSet constraints = aplnav::planner::build_constraints(graph, rules, {});
};

// A log of a finished session over `ids` with final weights `w` (only the fields the reader needs).
std::string log_text(const std::vector<std::string>& ids, const std::vector<double>& w, bool with_final = true) {
  nlohmann::json constraints = nlohmann::json::array();
  for (const auto& id : ids) constraints.push_back({{"id", id}});
  const nlohmann::json header = {{"type", "session"}, {"format", aplnav::learning::kLogFormat},
                                 {"constraints", constraints},
                                 {"context", {{"world", "/somewhere/tiny"}, {"rules_yaml", "rules: []\n"}}}};
  std::string text = header.dump() + "\n";
  if (with_final) {
    text += nlohmann::json({{"type", "final"}, {"w_final", w}, {"iterations", 7}, {"converged", true}}).dump() + "\n";
  }
  return text;
}

}  // namespace

TEST_CASE("final specification: w_final is read with its constraint ids and mapped by id") {
  Tiny t;
  std::vector<std::string> ids;
  std::vector<double> w;
  for (int k = 0; k < t.constraints.size(); ++k) {
    ids.push_back(t.constraints[k].id);
    w.push_back(0.25 * k);
  }
  TempDir dir;
  const auto spec = read_final_specification(dir.write("s.jsonl", log_text(ids, w)));
  CHECK(spec.iterations == 7);
  CHECK(spec.converged);
  CHECK(spec.world() == "/somewhere/tiny");
  CHECK(spec.rules_yaml() == "rules: []\n");
  const Eigen::VectorXd mapped = final_weights_for(spec, t.constraints);
  REQUIRE(mapped.size() == t.constraints.size());
  for (int k = 0; k < t.constraints.size(); ++k) CHECK(mapped[k] == 0.25 * k);
}

TEST_CASE("final specification: unfinished logs and other rules are errors") {
  Tiny t;
  std::vector<std::string> ids;
  for (int k = 0; k < t.constraints.size(); ++k) ids.push_back(t.constraints[k].id);
  TempDir dir;
  REQUIRE_THROWS_WITH(read_final_specification(dir.write("u.jsonl", log_text(ids, {}, false))),
                      Catch::Contains("has no final record") && Catch::Contains("--resume"));
  std::vector<double> w(ids.size(), 1.0);
  REQUIRE_THROWS_WITH(read_final_specification(dir.write("short.jsonl", log_text(ids, {1.0}))),
                      Catch::Contains("one weight per constraint"));
  std::vector<std::string> renamed = ids;
  renamed[0] = "other_rule.penalty";
  const auto spec = read_final_specification(dir.write("o.jsonl", log_text(renamed, w)));
  REQUIRE_THROWS_WITH(final_weights_for(spec, t.constraints), Catch::Contains("other_rule.penalty") &&
                                                                 Catch::Contains("use the rules of that session"));
  const auto fewer = read_final_specification(dir.write("f.jsonl", log_text({ids[0]}, {1.0})));
  REQUIRE_THROWS_WITH(final_weights_for(fewer, t.constraints), Catch::Contains("learned on 1 constraints"));
}
