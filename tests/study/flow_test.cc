// Phases, questionnaires, SUS scoring and the checking of drawn rules.
#include <catch2/catch.hpp>

#include "study/flow.h"
#include "worlds/errors.h"

using namespace aplnav::study;
using nlohmann::json;

namespace {
const aplnav::World& tiny() {
  static const aplnav::World w = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  return w;
}
json one_rule(json rule) { return json{{"rules", json::array({rule})}}; }
}  // namespace

TEST_CASE("study flow: phases run in study order and names round-trip") {
  Phase p = Phase::kTrust;
  std::vector<std::string> order;
  while (p != Phase::kDone) {
    order.push_back(to_string(p));
    CHECK(phase_from_string(to_string(p)) == p);
    p = next_phase(p);
  }
  CHECK(order == std::vector<std::string>{"trust", "specification", "specification_assessment", "interaction",
                                          "interaction_assessment", "sus"});
  CHECK(next_phase(Phase::kDone) == Phase::kDone);
  CHECK_THROWS_AS(phase_from_string("lunch"), aplnav::InputError);
}

TEST_CASE("study flow: questionnaires are asked in the trust, assessment and SUS phases only") {
  CHECK(questionnaire_for(Phase::kTrust)->items.size() == 1);
  CHECK(questionnaire_for(Phase::kSpecificationAssessment)->items.size() == 2);
  CHECK(questionnaire_for(Phase::kInteractionAssessment)->items.at(0).max == 10);
  CHECK(questionnaire_for(Phase::kSus)->items.size() == 10);
  CHECK_FALSE(questionnaire_for(Phase::kSpecification));
  CHECK_FALSE(questionnaire_for(Phase::kInteraction));
  CHECK(questionnaires_json().size() == 4);
}

TEST_CASE("study flow: questionnaire answers must cover every item within its scale") {
  const Questionnaire q = *questionnaire_for(Phase::kSpecificationAssessment);
  const auto items = read_questionnaire_answers(q, json{{"answers", {{"confidence", 3}, {"how_well", 10}}}});
  CHECK(items == std::vector<std::pair<std::string, int>>{{"how_well", 10}, {"confidence", 3}});
  CHECK_THROWS_WITH(read_questionnaire_answers(q, json{{"answers", {{"how_well", 10}}}}),
                    Catch::Contains("'confidence' is not answered"));
  CHECK_THROWS_WITH(read_questionnaire_answers(q, json{{"answers", {{"how_well", 11}, {"confidence", 3}}}}),
                    Catch::Contains("from 1 to 10"));
  CHECK_THROWS_WITH(read_questionnaire_answers(q, json{{"answers", {{"how_well", 2.5}, {"confidence", 3}}}}),
                    Catch::Contains("integer"));
  CHECK_THROWS_WITH(read_questionnaire_answers(q, json{{"answers", {{"how_well", 2}, {"confidence", 3}, {"x", 1}}}}),
                    Catch::Contains("unknown item 'x'"));
  CHECK_THROWS_WITH(read_questionnaire_answers(q, json::array()), Catch::Contains("expected"));
}

TEST_CASE("sus: scores follow Brooke's rule") {
  CHECK(sus_score({5, 1, 5, 1, 5, 1, 5, 1, 5, 1}) == 100.0);
  CHECK(sus_score({1, 5, 1, 5, 1, 5, 1, 5, 1, 5}) == 0.0);
  CHECK(sus_score({3, 3, 3, 3, 3, 3, 3, 3, 3, 3}) == 50.0);
  // odd items: answer - 1 = 3, 2, 4, 0, 1; even items: 5 - answer = 3, 1, 2, 4, 0; sum 20
  CHECK(sus_score({4, 2, 3, 4, 5, 3, 1, 1, 2, 5}) == 50.0);
  CHECK(sus_score({4, 1, 4, 2, 4, 2, 5, 1, 4, 2}) == 2.5 * (3 + 4 + 3 + 3 + 3 + 3 + 4 + 4 + 3 + 3));
  CHECK_THROWS_WITH(sus_score({3, 3, 3}), Catch::Contains("10 answers"));
  CHECK_THROWS_WITH(sus_score({3, 3, 3, 3, 3, 6, 3, 3, 3, 3}), Catch::Contains("item 6"));
}

TEST_CASE("study flow: a reason is asked every third iteration") {
  CHECK_FALSE(reason_asked(1));
  CHECK_FALSE(reason_asked(2));
  CHECK(reason_asked(3));
  CHECK(reason_asked(6));
  CHECK_FALSE(reason_asked(0));
}

TEST_CASE("rules: a valid rule set is returned canonical, with the speed factor defaulted") {
  const json body = {{"rules",
                      {{{"id", "aisle"}, {"type", "one_way_road"}, {"polygon", {{3, 3}, {9, 3}, {9, 5}, {3, 5}}},
                        {"direction", {{3, 4}, {9, 4}}}},
                       {{"id", "slow-1"}, {"type", "speed_limit"}, {"polygon", {{1, 1}, {2, 1}, {2, 2}}}},
                       {{"id", "z"}, {"type", "avoid"}, {"polygon", {{4, 6.5}, {5.5, 6.5}, {5, 7.5}}}}}}};
  const CheckedRules checked = check_rules(body, tiny());
  const json& out = checked.json;
  REQUIRE(out["rules"].size() == 3);
  CHECK(out["rules"][1]["factor"] == 0.5);
  CHECK_FALSE(out["rules"][2].contains("factor"));
  const std::string& yaml = checked.yaml;
  CHECK_THAT(yaml, Catch::Contains("  - id: aisle\n    type: one_way_road\n    polygon: [[3, 3], [9, 3], [9, 5], [3, 5]]\n"
                                   "    direction: [[3, 4], [9, 4]]\n"));
  CHECK_THAT(yaml, Catch::Contains("  - id: z\n    type: avoid\n    polygon: [[4, 6.5], [5.5, 6.5], [5, 7.5]]\n"));
  CHECK_THAT(yaml, Catch::Contains("factor: 0.5\n"));
  CHECK(check_rules(json{{"rules", json::array()}}, tiny()).yaml ==
        "# rules drawn by a participant in the study interface (aplnav serve)\nrules: []\n");
}

TEST_CASE("rules: every kind of bad rule is refused naming the rule and the problem") {
  const json tri = {{1, 1}, {2, 1}, {2, 2}};
  const auto bad = [](json rule) { return check_rules(one_rule(std::move(rule)), tiny()); };
  CHECK_THROWS_WITH(check_rules(json{{"rule", 1}}, tiny()), Catch::Contains("expected {\"rules\""));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", {{1, 1}, {2, 1}, {20, 2}}}}),
                    Catch::Contains("rule 1 ('a'): rule 'a' polygon point 3 (20, 2) lies off the map"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", {{1, 1}, {2, 1}}}}),
                    Catch::Contains("3 to 64 points"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", {{1, 1}, {3, 3}, {3, 1}, {1, 3}}}}),
                    Catch::Contains("rule 1 ('a'): rule 'a' polygon"));
  CHECK_THROWS_WITH(bad({{"id", "a b"}, {"type", "avoid"}, {"polygon", tri}}), Catch::Contains("id 'a b' is invalid"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "wall"}, {"polygon", tri}}), Catch::Contains("unknown type 'wall'"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "one_way_road"}, {"polygon", tri}}), Catch::Contains("one-way road needs a direction"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "one_way_road"}, {"polygon", tri}, {"direction", {{1, 1}, {1, 1}}}}),
                    Catch::Contains("two equal points"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", tri}, {"direction", {{1, 1}, {2, 1}}}}),
                    Catch::Contains("which has no direction"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "speed_limit"}, {"polygon", tri}, {"factor", 1.0}}),
                    Catch::Contains("outside [0.05, 1)"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "speed_limit"}, {"polygon", tri}, {"factor", "half"}}),
                    Catch::Contains("rule 1 ('a'): factor must be a number"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", tri}, {"factor", 0.5}}),
                    Catch::Contains("which has no speed factor"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", tri}, {"colour", "red"}}),
                    Catch::Contains("unknown field 'colour'"));
  CHECK_THROWS_WITH(bad({{"id", "a"}, {"type", "avoid"}, {"polygon", {{1, 1}, {2, "x"}, {2, 2}}}}),
                    Catch::Contains("point 2: a point must be [x, y]"));
  const json twice = {{"rules", {{{"id", "a"}, {"type", "avoid"}, {"polygon", tri}},
                                 {{"id", "a"}, {"type", "avoid"}, {"polygon", tri}}}}};
  CHECK_THROWS_WITH(check_rules(twice, tiny()), Catch::Contains("rule 2 ('a'): rule 'a' is defined twice"));
  json many = {{"rules", json::array()}};
  for (int i = 0; i < 101; ++i) many["rules"].push_back({{"id", "r" + std::to_string(i)}, {"type", "avoid"}, {"polygon", tri}});
  CHECK_THROWS_WITH(check_rules(many, tiny()), Catch::Contains("at most 100"));
}
