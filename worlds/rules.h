// Traffic rules as a user draws them on the map (paper section 4.1): one-way and two-way roads, avoid
// zones and speed limits, each a polygon. Immutable after loading. This is the one description of the
// rule kinds and of what makes a rule valid: the rules.yaml reader, the study page (through
// study/flow.h), the planner's constraints, the simulation's analysis and the pictures all use it.
//
// rules.yaml:
//   rules:
//     - id: aisle_east          # unique, [A-Za-z0-9_-]+
//       type: one_way_road      # one_way_road | two_way_road | avoid | speed_limit
//       polygon: [[x, y], ...]  # [m], map frame, simple, at least 3 points
//       heading_deg: 0          # roads: direction of travel, counter-clockwise from +x ...
//       direction: [[x, y], [x, y]]  # ... or as two points, from -> to (exactly one of the two)
//     - id: docks_slow
//       type: speed_limit
//       polygon: [...]
//       factor: 0.5             # speed limits: allowed share of v_max, in [0.05, 1); default 0.5
// A top-level list of rules (without the `rules:` key) is accepted too.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "worlds/geometry.h"

namespace aplnav {

enum class RuleType { kOneWayRoad, kTwoWayRoad, kAvoid, kSpeedLimit };

// One kind of rule: how it is spelled and named, and which fields it has. Adding a kind means a row
// in rule_kinds() (worlds/rules.cc), its constraints (planner/constraints.cc), its analysis
// (sim/teleop_analysis.cc) and its colour (render/map_drawing.cc).
struct RuleKind {
  RuleType type;
  const char* name;    // the spelling in rules.yaml and the study page, e.g. "one_way_road"
  const char* label;   // for people, e.g. "one-way road"
  bool road;           // has a direction of travel (heading_deg or direction)
  bool both_ways;      // a road travelled both ways along its direction (drawn with two arrow heads)
  bool speed_factor;   // has a speed factor (factor)
};

// Every kind, in the order of RuleType.
const std::vector<RuleKind>& rule_kinds();
const RuleKind& rule_kind(RuleType type);
// The kind spelled `name`, or nullopt.
std::optional<RuleType> rule_type_from_string(std::string_view name);
// The YAML spelling, e.g. "one_way_road".
const char* to_string(RuleType type);
// "one_way_road, two_way_road, avoid, speed_limit", for messages.
std::string rule_type_names();

// The default speed factor of a speed limit (the study's reduced-speed zones: half speed).
inline constexpr double kDefaultSpeedFactor = 0.5;
// A speed factor is a share of v_max in [kSpeedFactorMin, kSpeedFactorMaxExclusive): the planner runs
// the slow edge of a move in the zone at that share (planner/constraints.h), so the slowest factor
// bounds how long an edge can take. At 0.05 a slow edge takes at most 20 times its full-speed twin, the
// penalty bound u (the sum of all edge times) at most 7 times the half-speed graph's, well within what
// the search's exact costs hold at the largest graph (planner/search.h); a factor of 1e-300 would make
// the times overflow. The study page offers the same range. kSpeedFactorMinExclusive is the open bound
// the range lies within (what the page's number field steps from).
inline constexpr double kSpeedFactorMin = 0.05;
inline constexpr double kSpeedFactorMinExclusive = 0.0;
inline constexpr double kSpeedFactorMaxExclusive = 1.0;

struct Rule {
  std::string id;
  RuleType type = RuleType::kAvoid;
  Polygon polygon;               // [m], map frame
  Vec2 direction = Vec2::Zero(); // roads: unit vector of the direction of travel; zero otherwise
  // roads given as two points (from, to) keep them, so that the rule is written back as drawn;
  // empty when the direction came as heading_deg
  std::vector<Vec2> direction_points;
  double speed_factor = kDefaultSpeedFactor;  // speed limits: allowed speed as a share of v_max, in [0.05, 1)
  std::string source;            // "file:line" of the rule, for later messages
};

struct RuleSet {
  std::string path;  // the file the rules came from ("" for inline text)
  std::vector<Rule> rules;

  // Index of the rule with this id, or -1.
  int find(const std::string& id) const;
};

// A rule as its author wrote it, before it is checked: the rules.yaml reader and the study page's
// reader fill one and check_rule() turns it into a Rule, so that both accept exactly the same rules
// with the same messages. The `at_*` strings say where each field was written ("rules.yaml:12:5", or
// "rule 3" for the page); an empty one falls back to `at`.
struct RuleDraft {
  std::string id;
  std::string type;
  std::vector<Vec2> polygon;
  std::optional<double> heading_deg;
  std::optional<std::vector<Vec2>> direction;  // the points as given: two distinct ones are valid
  std::optional<double> factor;
  std::string at, at_id, at_type, at_polygon, at_direction, at_factor;
};

// True for ids of letters, digits, '_' and '-' (constraint ids append ".reward" and the like).
bool valid_rule_id(const std::string& id);

// Checks a drafted rule and makes it.
// @throws InputError naming where and the rule for: an invalid id, an unknown type, a polygon with
//   fewer than 3 points, zero area, repeated points or self-intersection, a road without direction (or
//   with both heading_deg and direction, or a direction that is not two distinct points), a direction
//   on a zone, a factor on a non-speed rule, a factor outside [kSpeedFactorMin, 1), a non-finite
//   coordinate.
Rule check_rule(const RuleDraft& draft);

// Checks drafted rules one by one and that no id is used twice.
// @throws InputError as check_rule, and for a duplicate id.
RuleSet check_rules(const std::vector<RuleDraft>& drafts, const std::string& path);

// Checks that every polygon point of every rule lies on the map's rectangle (map frame, turned by the
// map's yaw).
// @throws InputError naming the rule, the point and the map's extent.
void check_rules_on_map(const RuleSet& rules, const MapRect& map);

// Reads a rules.yaml.
// @throws InputError naming the file, line and rule id for a missing or unparsable file, an unknown
//   key, and everything check_rules() refuses.
RuleSet load_rules(const std::string& path);

// Parses rules.yaml text; `name` stands for the file in messages.
// @throws InputError as load_rules.
RuleSet parse_rules(const std::string& text, const std::string& name);

// The rules.yaml text of a rule set, which parse_rules() reads back as the same rules: roads drawn
// with two points keep them, numbers are written with the fewest digits that read back exactly.
// `comment` (without '#') heads the file when it is not empty.
std::string rules_yaml(const RuleSet& rules, const std::string& comment = "");

// The rules a world ships by default: <world_dir>/rules.yaml, else <world_dir>/rules/typical.yaml, or
// "" when it has neither. The commands use it when no --rules is given.
std::string default_rules_file(const std::string& world_dir);

// An empty rule set (no rules: the base specification).
inline RuleSet no_rules() { return RuleSet{}; }

}  // namespace aplnav
