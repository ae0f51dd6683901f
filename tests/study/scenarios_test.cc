// The scenarios of a study's conditions (study/scenarios.h): their database record, the refusal of a
// changed scenario once participants are in a condition, a database from before scenarios were kept,
// and conditions with equal scenarios sharing one graph.
#include "study/scenarios.h"

#include <catch2/catch.hpp>

#include <filesystem>

#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::study;
using aplnav::test::TempDir;
using Catch::Contains;
using nlohmann::json;

namespace {

planner::ScenarioOptions tiny(double lattice_m = 1.0) {
  planner::ScenarioOptions o;
  o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.rules_path = "none";
  o.lattice.spacing_m = lattice_m;
  return o;
}

}  // namespace

TEST_CASE("study scenarios: a record holds every field but the rules and reads back") {
  planner::ScenarioOptions o = tiny(0.5);
  o.lattice.robot_radius_m = 0.25;
  o.lattice.v_max_mps = 0.8;
  o.lattice.connectivity = 8;
  o.eps = 0.02;
  o.lattice.snap_tolerance_m = 1.5;
  o.world_options.unknown_is_obstacle = false;
  o.rules_path = "some/rules.yaml";
  const json r = json::parse(scenario_record(o));
  CHECK(r == json{{"world", std::filesystem::path(o.world).lexically_normal().string()},
                  {"unknown_is_obstacle", false},
                  {"lattice", 0.5},
                  {"radius", 0.25},
                  {"v_max", 0.8},
                  {"connectivity", 8},
                  {"eps", 0.02},
                  {"snap_tolerance", 1.5}});
  const planner::ScenarioOptions back = scenario_from_record(r.dump(), "s.db");
  CHECK(back.rules_path == "none");
  CHECK(scenario_record(back) == scenario_record(o));
  // the embedded facility stays "" (not the installation's folder)
  CHECK(json::parse(scenario_record(planner::ScenarioOptions{}))["world"] == "");

  // a malformed record names the field
  json bad = r;
  bad["lattice"] = "fine";
  CHECK_THROWS_WITH(scenario_from_record(bad.dump(), "s.db: condition 'a'"),
                    Contains("s.db: condition 'a'") && Contains("lattice must be a number"));
  // a record written before a field was added: that field's default, and no change
  json older = r;
  older.erase("eps");
  CHECK(scenario_from_record(older.dump(), "s.db").eps == planner::ScenarioOptions{}.eps);
  planner::ScenarioOptions same = o;
  same.eps = planner::ScenarioOptions{}.eps;
  CHECK(scenario_change(older.dump(), scenario_record(same)).empty());
  CHECK(scenario_change(older.dump(), scenario_record(o)) == "eps 0.01 (stored) and 0.02 (given)");
}

TEST_CASE("study scenarios: a change names the first field that differs with both values") {
  CHECK(scenario_change(scenario_record(tiny()), scenario_record(tiny())).empty());
  CHECK(scenario_change(scenario_record(tiny(1.0)), scenario_record(tiny(0.5))) ==
        "lattice 1 (stored) and 0.5 (given)");
  planner::ScenarioOptions facility;
  CHECK_THAT(scenario_change(scenario_record(facility), scenario_record(tiny())),
             Contains("world (the embedded facility) (stored) and ") && Contains("worlds/tiny (given)"));
}

TEST_CASE("study scenarios: design fields set the options, unknown keys and wrong types are refused") {
  planner::ScenarioOptions o = tiny();
  apply_scenario_fields(o, json{{"lattice", 0.5}, {"connectivity", 8}}, "d.yaml:3");
  CHECK(o.lattice.spacing_m == 0.5);
  CHECK(o.lattice.connectivity == 8);
  CHECK(o.lattice.robot_radius_m == 0.3);
  CHECK_THROWS_WITH(apply_scenario_fields(o, json{{"latice", 0.5}}, "d.yaml:3"),
                    Contains("d.yaml:3") && Contains("'latice'"));
  CHECK_THROWS_WITH(apply_scenario_fields(o, json{{"unknown_is_obstacle", false}}, "d.yaml:3"),
                    Contains("'unknown_is_obstacle' is not a field"));
  CHECK_THROWS_WITH(apply_scenario_fields(o, json{{"connectivity", 8.5}}, "d.yaml:3"),
                    Contains("connectivity must be an integer"));
  CHECK(scenario_field_problem("lattice", 0.5).empty());
  CHECK(scenario_field_problem("lattice", 0) == "is 0; give a positive lattice step [m], e.g. 0.5");
  CHECK(scenario_field_problem("radius", 0).empty());
  CHECK(scenario_field_problem("eps", 1.0) == "is 1; give a number between 0 and 1, e.g. 0.01");
  CHECK(scenario_field_problem("connectivity", 12) == "is 12; give 8 or 16 neighbours per vertex");
}

TEST_CASE("study scenarios: conditions with equal scenarios share one graph, others get their own") {
  const StudyScenarios s = StudyScenarios::build(
      {{"coarse", tiny(1.0), "d.yaml:2"}, {"fine", tiny(0.5), "d.yaml:5"}, {"coarse_too", tiny(1.0), "d.yaml:8"}});
  REQUIRE(s.size() == 2);
  CHECK(s.index_of("coarse") == 0);
  CHECK(s.index_of("fine") == 1);
  CHECK(s.index_of("coarse_too") == 0);
  CHECK(&s.of("coarse").graph() == &s.of("coarse_too").graph());
  CHECK(s.of("fine").lattice().spacing_m == 0.5);
  CHECK(s.of("fine").graph().num_vertices() > s.of("coarse").graph().num_vertices());
  CHECK(&s.default_scenario().graph() == &s.of("coarse").graph());
  CHECK_THROWS_WITH(s.of("other"), Contains("condition 'other' has no scenario"));
  // one map under both lattices: the page and the images draw one world
  const ConditionWorlds worlds = s.worlds();
  CHECK(worlds.all().size() == 1);
  CHECK(s.world_names() == "tiny");
  // a scenario that does not load names its condition and where it came from
  planner::ScenarioOptions bad = tiny();
  bad.lattice.spacing_m = -1;
  CHECK_THROWS_WITH(StudyScenarios::build({{"a", tiny(), "d.yaml:2"}, {"b", bad, "d.yaml:5"}}),
                    Contains("d.yaml:5: condition 'b': lattice spacing -1"));
  // one scenario for every condition (the callers of one world)
  const StudyScenarios one(s.of("fine"));
  CHECK(&one.of("anything").graph() == &s.of("fine").graph());
}

TEST_CASE("study scenarios: kept with the study, a changed scenario is refused once the condition has participants") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  keep_condition_scenarios(db, {{"coarse", tiny(1.0), "flags"}, {"fine", tiny(0.5), "d.yaml:5"}});
  CHECK(scenario_change(*db.condition_scenario("fine"), scenario_record(tiny(0.5))).empty());

  // no participant yet: the new scenario replaces the stored one
  keep_condition_scenarios(db, {{"coarse", tiny(1.0), "flags"}, {"fine", tiny(0.25), "d.yaml:5"}});
  CHECK(json::parse(*db.condition_scenario("fine"))["lattice"] == 0.25);

  // with a participant in it: refused naming the condition, the field and both values, nothing stored
  db.define_condition("fine", "{}");
  REQUIRE(db.create_participant("P01", "t1", "tiny", 1, "trust", "", "fine"));
  CHECK_THROWS_WITH(keep_condition_scenarios(db, {{"coarse", tiny(2.0), "flags"}, {"fine", tiny(0.5), "d.yaml:5"}}),
                    Contains("condition 'fine' has 1 participant(s) who ran on lattice 0.25 (stored) and 0.5 (given)") &&
                        Contains("d.yaml:5"));
  CHECK(json::parse(*db.condition_scenario("coarse"))["lattice"] == 1.0);
  // the same scenario again is fine
  keep_condition_scenarios(db, {{"fine", tiny(0.25), "d.yaml:5"}});
}

TEST_CASE("study scenarios: a database from before scenarios were kept takes the given one and keeps it") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  db.define_condition("default", "{}");
  REQUIRE(db.create_participant("P01", "t1", "tiny", 1, "trust", "", "default"));
  CHECK_FALSE(db.condition_scenario("default"));
  // the export falls back for it
  bool fell_back = false;
  auto stored = stored_condition_scenarios(db, tiny(0.5), &fell_back);
  CHECK(fell_back);
  REQUIRE(stored.size() == 1);
  CHECK(stored[0].condition == "default");
  CHECK(stored[0].options.lattice.spacing_m == 0.5);

  // a server keeps the flags' scenario, which the export then reads
  keep_condition_scenarios(db, {{"default", tiny(1.0), "the server's flags"}});
  stored = stored_condition_scenarios(db, tiny(0.5), &fell_back);
  CHECK_FALSE(fell_back);
  CHECK(stored[0].options.lattice.spacing_m == 1.0);
  CHECK_THROWS_WITH(keep_condition_scenarios(db, {{"default", tiny(0.5), "the server's flags"}}),
                    Contains("condition 'default'") && Contains("lattice 1 (stored) and 0.5 (given)"));
}
