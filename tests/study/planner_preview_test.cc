// The specification phase's preview (study/planner_preview.h): the initial-specification path of up to
// five tasks spread over the world's list, for the rules being drawn, on the study's graph.
#include "study/planner_preview.h"

#include <catch2/catch.hpp>

#include "planner/scenario.h"
#include "tests/study/tiny_study.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::study;

TEST_CASE("planner preview: up to five tasks spread over the list, each planned for the rules drawn") {
  const PlannerPreview preview(testing::tiny_base());
  const auto tasks = preview.preview_tasks("default");
  REQUIRE(tasks.size() == 5);  // the tiny world has 6 tasks: every one but one, in order
  CHECK(tasks.front() == testing::tiny_base().graph().tasks().front().name);

  // no rules: the initial path is the base one
  PlannerPreview p(testing::tiny_base());
  const nlohmann::json none = p.preview("default", "rules: []\n", {tasks[0]});
  REQUIRE(none["tasks"].size() == 1);
  CHECK(none["tasks"][0]["time_s"] == none["tasks"][0]["base_time_s"]);
  CHECK(none["tasks"][0]["violated"].empty());

  // an avoid zone across the south route: the initial path goes round it, so it takes longer
  const std::string rules =
      "rules:\n  - {id: south, type: avoid, polygon: [[0.5, 0.3], [11.5, 0.3], [11.5, 2.4], [0.5, 2.4]]}\n";
  const nlohmann::json with = p.preview("default", rules, tasks);
  REQUIRE(with["tasks"].size() == tasks.size());
  int longer = 0;
  for (const auto& t : with["tasks"]) {
    CHECK(t["time_s"].get<double>() >= t["base_time_s"].get<double>() - 1e-9);
    CHECK(t["points"].size() >= 2);
    longer += t["time_s"].get<double>() > t["base_time_s"].get<double>() + 1e-9;
  }
  CHECK(longer >= 1);
  CHECK_THROWS_WITH(p.preview("default", rules, {"nowhere->else"}), Catch::Contains("not one of the preview tasks"));
  CHECK_THROWS_AS(p.preview("default", "rules:\n  - {id: x, type: wall, polygon: [[1, 1], [2, 1], [2, 2]]}\n", {tasks[0]}),
                  InputError);
}
