#include "deploy/enforcement.h"

#include <catch2/catch.hpp>

#include "tests/deploy/deploy_test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::deploy;
using Catch::Matchers::Contains;

TEST_CASE("enforcement: initial weights enforce every penalty, base weights none", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  const planner::ConstraintSet& c = s.constraints();
  const Enforcement init = enforcement(s, c.initial_weights());
  const Enforcement base = enforcement(s, c.base_weights());
  int penalties = 0;
  for (int k = 0; k < c.size(); ++k) {
    const bool penalty = c[k].kind == planner::ConstraintKind::kPenalty;
    penalties += penalty;
    CHECK(init.constraint[static_cast<std::size_t>(k)] == penalty);
    CHECK(init.importance[static_cast<std::size_t>(k)] == (penalty ? 1.0 : 0.0));
    CHECK_FALSE(base.constraint[static_cast<std::size_t>(k)]);
  }
  CHECK(penalties > 0);
  for (std::size_t r = 0; r < s.rules().rules.size(); ++r) {
    CHECK(init.rule[r]);
    CHECK(init.rule_importance[r] == 1.0);
    CHECK_FALSE(base.rule[r]);
    CHECK(base.rule_importance[r] == 0.0);
  }
}

TEST_CASE("enforcement: a rule is enforced when w / u reaches the threshold", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  const planner::ConstraintSet& c = s.constraints();
  const int k = c.find("walkway_avoid.penalty");
  REQUIRE(k >= 0);
  planner::Weights w = c.initial_weights();
  w[k] = 0.25 * c[k].upper;
  const int r = s.rules().find("walkway_avoid");
  CHECK(enforcement(s, w, 0.25).rule[static_cast<std::size_t>(r)]);
  CHECK_FALSE(enforcement(s, w, 0.26).rule[static_cast<std::size_t>(r)]);
  CHECK(enforcement(s, w, 0.26).rule_importance[static_cast<std::size_t>(r)] == Approx(0.25));
  // the other rules keep theirs
  CHECK(enforcement(s, w, 0.26).rule[static_cast<std::size_t>(s.rules().find("dock_slow"))]);
}

TEST_CASE("enforcement: a threshold outside 0 < t <= 1 is refused naming the flag", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  const planner::Weights w = s.constraints().initial_weights();
  REQUIRE_THROWS_WITH(enforcement(s, w, 0.0), Contains("--threshold"));
  REQUIRE_THROWS_AS(enforcement(s, w, 1.5), InputError);
  CHECK(enforcement(s, w, 1.0).rule[0]);
}
