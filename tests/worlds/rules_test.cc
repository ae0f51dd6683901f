// Tests of rules.yaml parsing and its errors.
#include "worlds/rules.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "worlds/errors.h"
#include "worlds/yaml_io.h"

using namespace aplnav;
using Catch::Matchers::Contains;

namespace {

const char* kSquare = "polygon: [[1, 1], [3, 1], [3, 3], [1, 3]]";

std::string one(const std::string& fields) { return "rules:\n  - {" + fields + "}\n"; }

}  // namespace

TEST_CASE("rules: every type parses with its fields") {
  const RuleSet set = parse_rules(
      "rules:\n"
      "  - {id: r1, type: one_way_road, heading_deg: 90, polygon: [[0, 0], [2, 0], [2, 4], [0, 4]]}\n"
      "  - {id: r2, type: two_way_road, direction: [[0, 0], [3, 4]], polygon: [[0, 0], [2, 0], [2, 4]]}\n"
      "  - {id: a-1, type: avoid, polygon: [[0, 0], [2, 0], [2, 4]]}\n"
      "  - {id: s_1, type: speed_limit, factor: 0.3, polygon: [[0, 0], [2, 0], [2, 4]]}\n"
      "  - {id: s_2, type: speed_limit, polygon: [[0, 0], [2, 0], [2, 4]]}\n",
      "inline.yaml");
  REQUIRE(set.rules.size() == 5);
  REQUIRE(set.rules[0].type == RuleType::kOneWayRoad);
  REQUIRE(set.rules[0].direction.x() == Approx(0.0).margin(1e-12));
  REQUIRE(set.rules[0].direction.y() == Approx(1.0));
  REQUIRE(set.rules[1].type == RuleType::kTwoWayRoad);
  REQUIRE(set.rules[1].direction.isApprox(Vec2(0.6, 0.8)));
  REQUIRE(set.rules[2].type == RuleType::kAvoid);
  REQUIRE(set.rules[2].direction.isZero());
  REQUIRE(set.rules[3].speed_factor == 0.3);
  REQUIRE(set.rules[4].speed_factor == 0.5);
  REQUIRE_THAT(set.rules[3].source, Contains("inline.yaml:5"));
  REQUIRE(set.find("a-1") == 2);
  REQUIRE(set.find("nope") == -1);
  REQUIRE(std::string(to_string(RuleType::kSpeedLimit)) == "speed_limit");
}

TEST_CASE("rules: a bare list and an empty list are accepted, an empty file is refused") {
  REQUIRE(parse_rules("- {id: z, type: avoid, polygon: [[0, 0], [1, 0], [1, 1]]}\n", "x").rules.size() == 1);
  REQUIRE_THROWS_WITH(parse_rules("", "x.yaml"), Contains("x.yaml: the rules file is empty") && Contains("rules: []"));
  REQUIRE(parse_rules("rules: []\n", "x").rules.empty());
}

TEST_CASE("rules: a list as a field name (a comma too many) is refused naming the place (found by fuzzing)") {
  REQUIRE_THROWS_WITH(parse_rules("rules:\n  - {id: a, type: avoid, polygon:, [[0, 0], [1, 0], [1, 1]]}\n", "k.yaml"),
                      Contains("k.yaml:2") && Contains("a list as a field name"));
}

TEST_CASE("rules: a heading beyond a full turn and YAML nested too deep are refused naming the place") {
  REQUIRE_THROWS_WITH(parse_rules("rules:\n  - {id: r, type: one_way_road, heading_deg: 1e300, polygon: [[0, 0], [4, 0], [4, 4]]}\n", "h.yaml"),
                      Contains("h.yaml:2") && Contains("heading_deg 1e+300 lies outside [-360, 360]"));
  const std::string deep = "rules: " + std::string(10000, '[') + std::string(10000, ']') + "\n";
  REQUIRE_THROWS_WITH(parse_rules(deep, "d.yaml"), Contains("d.yaml:1:72") && Contains("nested deeper than 64 levels"));
  // quotes and apostrophes do not count as nesting
  REQUIRE(parse_rules("# Bob's [rules\nrules: [{id: 'a', type: avoid, polygon: [[0, 0], [1, 0], [1, 1]]}]\n", "q").rules.size() == 1);
  REQUIRE(aplnav::parse_yaml_text("name: '" + std::string(100, '[') + "'\nnote: Bob's " + std::string(100, '{') + "\n", "n")
              .root["name"].as<std::string>() == std::string(100, '['));
}

TEST_CASE("rules: bad input is an error naming the rule and the fix") {
  SECTION("unknown type") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: r7, type: one_way, " + std::string(kSquare)), "f.yaml"),
                        Contains("f.yaml:2") && Contains("rule 'r7'") && Contains("unknown type 'one_way'") &&
                            Contains("two_way_road"));
  }
  SECTION("road without direction") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: r7, type: one_way_road, " + std::string(kSquare)), "f.yaml"),
                        Contains("rule 'r7'") && Contains("without direction") && Contains("heading_deg"));
    REQUIRE_THROWS_WITH(parse_rules(one("id: r8, type: two_way_road, " + std::string(kSquare)), "f.yaml"),
                        Contains("rule 'r8'") && Contains("without direction"));
  }
  SECTION("both heading and direction, or a zero-length direction") {
    REQUIRE_THROWS_WITH(
        parse_rules(one("id: r7, type: one_way_road, heading_deg: 0, direction: [[0,0],[1,0]], " + std::string(kSquare)), "f"),
        Contains("rule 'r7'") && Contains("both"));
    REQUIRE_THROWS_WITH(parse_rules(one("id: r7, type: one_way_road, direction: [[1,1],[1,1]], " + std::string(kSquare)), "f"),
                        Contains("rule 'r7'") && Contains("two equal points"));
  }
  SECTION("a direction on a zone") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: z, type: avoid, heading_deg: 0, " + std::string(kSquare)), "f"),
                        Contains("rule 'z'") && Contains("no direction"));
  }
  SECTION("degenerate polygons") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: p1, type: avoid, polygon: [[0, 0], [1, 1]]"), "f"),
                        Contains("rule 'p1'") && Contains("polygon"));
    REQUIRE_THROWS_WITH(parse_rules(one("id: p2, type: avoid, polygon: [[0, 0], [1, 1], [2, 2]]"), "f"),
                        Contains("rule 'p2'") && Contains("polygon"));
  }
  SECTION("self-intersecting polygon") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: bow, type: avoid, polygon: [[0, 0], [2, 2], [2, 0], [0, 2]]"), "f"),
                        Contains("rule 'bow'") && Contains("polygon"));
  }
  SECTION("speed factor outside [0.05, 1)") {
    for (const char* f : {"0", "0.049", "1e-300", "1", "1.5", "-0.2"}) {
      REQUIRE_THROWS_WITH(parse_rules(one("id: s9, type: speed_limit, factor: " + std::string(f) + ", " + kSquare), "f"),
                          Contains("rule 's9'") && Contains("outside [0.05, 1)"));
    }
    CHECK(parse_rules(one("id: s9, type: speed_limit, factor: 0.05, " + std::string(kSquare)), "f").rules[0].speed_factor ==
          0.05);
    REQUIRE_THROWS_WITH(parse_rules(one("id: s9, type: avoid, factor: 0.5, " + std::string(kSquare)), "f"),
                        Contains("rule 's9'") && Contains("no speed factor"));
  }
  SECTION("duplicate ids") {
    REQUIRE_THROWS_WITH(parse_rules("rules:\n  - {id: d, type: avoid, " + std::string(kSquare) + "}\n  - {id: d, type: avoid, " +
                                        kSquare + "}\n",
                                    "f.yaml"),
                        Contains("f.yaml:3") && Contains("rule 'd'") && Contains("twice"));
  }
  SECTION("unknown field, missing id, invalid id") {
    REQUIRE_THROWS_WITH(parse_rules(one("id: u, type: avoid, polgon: [[0,0],[1,0],[1,1]]"), "f"),
                        Contains("rule 'u'") && Contains("unknown field 'polgon'"));
    REQUIRE_THROWS_WITH(parse_rules(one("type: avoid, " + std::string(kSquare)), "f"), Contains("rule 1") && Contains("'id'"));
    REQUIRE_THROWS_WITH(parse_rules(one("id: a.b, type: avoid, " + std::string(kSquare)), "f"), Contains("'a.b'"));
  }
  SECTION("missing file and syntax error") {
    REQUIRE_THROWS_AS(load_rules("/nonexistent/rules.yaml"), InputError);
    REQUIRE_THROWS_WITH(parse_rules("rules: [\n", "f.yaml"), Contains("f.yaml") && Contains("syntax"));
  }
}

TEST_CASE("rules: the facility's example sets have about 10, 21 and 38 rules") {
  const std::string worlds = std::string(APLNAV_SOURCE_DIR) + "/worlds/";
  REQUIRE(load_rules(worlds + "facility/rules/small.yaml").rules.size() == 10);
  REQUIRE(load_rules(worlds + "facility/rules/typical.yaml").rules.size() == 21);
  REQUIRE(load_rules(worlds + "facility/rules/large.yaml").rules.size() == 38);
  REQUIRE(load_rules(worlds + "tiny/rules.yaml").rules.size() == 4);
}

TEST_CASE("rules: the kinds are described once, in the order of RuleType, and spelled as rules.yaml spells them") {
  REQUIRE(rule_kinds().size() == 4);
  for (std::size_t i = 0; i < rule_kinds().size(); ++i) {
    const RuleKind& k = rule_kinds()[i];
    CHECK(static_cast<std::size_t>(k.type) == i);
    CHECK(rule_type_from_string(k.name) == k.type);
    CHECK(std::string(to_string(k.type)) == k.name);
    CHECK(&rule_kind(k.type) == &k);
  }
  CHECK(rule_kind(RuleType::kOneWayRoad).road);
  CHECK(rule_kind(RuleType::kTwoWayRoad).road);
  CHECK_FALSE(rule_kind(RuleType::kAvoid).road);
  CHECK(rule_kind(RuleType::kSpeedLimit).speed_factor);
  CHECK_FALSE(rule_kind(RuleType::kAvoid).speed_factor);
  CHECK_FALSE(rule_type_from_string("one-way road"));
  CHECK(rule_type_names() == "one_way_road, two_way_road, avoid, speed_limit");
}

TEST_CASE("rules: a drafted rule is checked as rules.yaml is, with the draft's places in the messages") {
  RuleDraft d;
  d.id = "lane";
  d.type = "one_way_road";
  d.polygon = {{1, 1}, {3, 1}, {3, 3}, {1, 3}};
  d.direction = std::vector<Vec2>{{1, 2}, {3, 2}};
  d.at = "rule 4";
  const Rule r = check_rule(d);
  CHECK(r.direction.isApprox(Vec2(1, 0)));
  CHECK(r.direction_points.size() == 2);
  CHECK(r.source == "rule 4");

  RuleDraft bad = d;
  bad.type = "wall";
  CHECK_THROWS_WITH(check_rule(bad), Contains("rule 4: rule 'lane' has unknown type 'wall'"));
  bad = d;
  bad.direction.reset();
  CHECK_THROWS_WITH(check_rule(bad), Contains("without direction"));
  bad = d;
  bad.direction = std::vector<Vec2>{{1, 2}};
  bad.at_direction = "f.yaml:7:5";
  CHECK_THROWS_WITH(check_rule(bad), Contains("f.yaml:7:5") && Contains("must be two points"));
  bad = d;
  bad.polygon[1] = Vec2(std::nan(""), 1);
  CHECK_THROWS_WITH(check_rule(bad), Contains("not a finite number"));
  bad = d;
  bad.heading_deg = 90.0;
  CHECK_THROWS_WITH(check_rule(bad), Contains("both heading_deg and direction"));
  bad = d;
  bad.type = "avoid";
  CHECK_THROWS_WITH(check_rule(bad), Contains("which has no direction"));
  bad = d;
  bad.type = "speed_limit";
  bad.direction.reset();
  bad.factor = 1.5;
  CHECK_THROWS_WITH(check_rule(bad), Contains("speed factor 1.5 is outside [0.05, 1)"));
  bad = d;
  bad.id = "a.b";
  CHECK_THROWS_WITH(check_rule(bad), Contains("'a.b' is invalid"));
  CHECK_THROWS_WITH(check_rules({d, d}, "x"), Contains("rule 'lane' is defined twice"));
}

TEST_CASE("rules: rules_yaml writes a rule set that parses back as the same rules") {
  const RuleSet set = parse_rules(
      "rules:\n"
      "  - {id: r1, type: one_way_road, heading_deg: 30, polygon: [[0, 0], [2.25, 0], [2, 4.1], [0, 4]]}\n"
      "  - {id: r2, type: two_way_road, direction: [[0.1, 0], [3, 4]], polygon: [[0, 0], [2, 0], [2, 4]]}\n"
      "  - {id: a-1, type: avoid, polygon: [[0, 0], [2, 0], [2, 0.3333333333333333]]}\n"
      "  - {id: s_1, type: speed_limit, factor: 0.3, polygon: [[0, 0], [2, 0], [2, 4]]}\n",
      "in.yaml");
  const std::string text = rules_yaml(set, "written back");
  CHECK_THAT(text, Catch::StartsWith("# written back\nrules:\n"));
  CHECK_THAT(text, Contains("direction: [[0.1, 0], [3, 4]]"));
  const RuleSet back = parse_rules(text, "back.yaml");
  REQUIRE(back.rules.size() == set.rules.size());
  for (std::size_t i = 0; i < set.rules.size(); ++i) {
    const Rule& a = set.rules[i];
    const Rule& b = back.rules[i];
    CHECK(a.id == b.id);
    CHECK(a.type == b.type);
    CHECK(a.polygon.points == b.polygon.points);
    CHECK(a.direction.isApprox(b.direction, 1e-15));
    CHECK(a.direction_points == b.direction_points);
    CHECK(a.speed_factor == b.speed_factor);
  }
  CHECK(rules_yaml(RuleSet{}) == "rules: []\n");
}

TEST_CASE("rules: a polygon point off the map is refused naming the rule, the point and the map's extent") {
  const RuleSet set = parse_rules("rules:\n  - {id: far, type: avoid, polygon: [[1, 1], [30, 1], [3, 3]]}\n", "m.yaml");
  CHECK_NOTHROW(check_rules_on_map(set, aplnav::MapRect{Vec2(0, 0), 0.0, Vec2(40, 10)}));
  CHECK_THROWS_WITH(check_rules_on_map(set, aplnav::MapRect{Vec2(0, 0), 0.0, Vec2(12, 8)}),
                    Contains("m.yaml:2") && Contains("rule 'far' polygon point 2 (30, 1) lies off the map") &&
                        Contains("x 0..12, y 0..8"));
}
