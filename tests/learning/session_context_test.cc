// What a session log records about its problem (learning/session_context.h): one writer, one reader,
// and the scenario they rebuild.
#include "learning/session_context.h"

#include <catch2/catch.hpp>

#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::learning;

namespace {

planner::Scenario tiny_scenario() {
  planner::ScenarioOptions o;
  o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.rules_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml";
  return planner::Scenario::load(o);
}

}  // namespace

TEST_CASE("session context: the context written is read back field by field and rebuilds the scenario") {
  const planner::Scenario s = tiny_scenario();
  SessionContext c = SessionContext::of(s, true);
  c.study_participant = 3;
  c.study_seed = 42;
  const SessionContext back = SessionContext::from_json(c.to_json(), "here");
  CHECK(back.to_json() == c.to_json());
  CHECK(back.world == s.world_path());
  CHECK(back.rules_yaml == s.rules_yaml());
  CHECK(back.lattice.spacing_m == s.lattice().spacing_m);
  CHECK(*back.study_participant == 3);
  const planner::Scenario rebuilt = planner::Scenario::load(back.scenario_options());
  REQUIRE(rebuilt.constraints().size() == s.constraints().size());
  for (int k = 0; k < s.constraints().size(); ++k) CHECK(rebuilt.constraints()[k].id == s.constraints()[k].id);
  CHECK_THROWS_WITH(SessionContext::from_json(nlohmann::json::object(), "log.jsonl:1"),
                    Catch::Contains("log.jsonl:1") && Catch::Contains("lacks world"));
  nlohmann::json bad = c.to_json();
  bad["lattice"]["connectivity"] = "sixteen";
  CHECK_THROWS_WITH(SessionContext::from_json(bad, "log.jsonl:1"), Catch::Contains("connectivity"));
}

TEST_CASE("session context: the keys are those logs have always had, the study's only for study sessions") {
  const planner::Scenario s = tiny_scenario();
  SessionContext c = SessionContext::of(s, false);
  nlohmann::json j = c.to_json();
  for (const char* key : {"world", "world_name", "rules", "rules_yaml", "lattice", "eps", "global_metrics"}) {
    CHECK(j.contains(key));
  }
  CHECK_FALSE(j.contains("study"));
  CHECK(j["lattice"].size() == 4);
  CHECK(j["global_metrics"] == false);
  c.study_participant = 1;
  c.study_seed = 7;
  CHECK(c.to_json()["study"] == nlohmann::json{{"participant", 1}, {"seed", 7}});
  // a log without eps or global_metrics reads with the defaults
  j.erase("eps");
  j.erase("global_metrics");
  const SessionContext back = SessionContext::from_json(j, "old.jsonl:1");
  CHECK(back.eps == 0.01);
  CHECK(back.global_metrics);
  CHECK(back.scenario_options().rules_yaml == s.rules_yaml());
}

TEST_CASE("session context: a snap tolerance is recorded only when it is not the default, and read back") {
  planner::ScenarioOptions o;
  o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.rules_path = "none";
  o.lattice.snap_tolerance_m = 1.5;
  const SessionContext c = SessionContext::of(planner::Scenario::load(o), false);
  const nlohmann::json j = c.to_json();
  CHECK(j["lattice"]["snap_tolerance_m"] == 1.5);
  CHECK(SessionContext::from_json(j, "here").lattice.snap_tolerance_m == 1.5);
  CHECK(SessionContext::from_json(j, "here").scenario_options().lattice.snap_tolerance_m == 1.5);
  nlohmann::json bad = j;
  bad["lattice"]["snap_tolerance_m"] = "far";
  CHECK_THROWS_WITH(SessionContext::from_json(bad, "log.jsonl:1"), Catch::Contains("lattice.snap_tolerance_m"));
  // the default leaves the lattice's four keys as they were
  CHECK_FALSE(SessionContext::of(tiny_scenario(), false).to_json()["lattice"].contains("snap_tolerance_m"));
}

TEST_CASE("session context: a study participant's id and condition are written only for their logs and read back") {
  const planner::Scenario s = tiny_scenario();
  SessionContext c = SessionContext::of(s, false);
  CHECK_FALSE(c.to_json().contains("participant"));
  c.participant_id = "P007";
  c.condition = "paper";
  const nlohmann::json j = c.to_json();
  CHECK(j["participant"] == nlohmann::json{{"id", "P007"}, {"condition", "paper"}});
  const SessionContext back = SessionContext::from_json(j, "P007.jsonl:1");
  CHECK(back.participant_id == std::optional<std::string>("P007"));
  CHECK(back.condition == std::optional<std::string>("paper"));
  CHECK(back.to_json() == j);
  nlohmann::json bad = j;
  bad["participant"] = {{"id", 7}, {"condition", "paper"}};
  CHECK_THROWS_WITH(SessionContext::from_json(bad, "P007.jsonl:1"),
                    Catch::Contains("P007.jsonl:1") && Catch::Contains("context.participant"));
}
