// Traffic rules as a user draws them on the map (paper section 4.1): one-way and two-way roads, avoid
// zones and speed limits, each a polygon, read from a rules.yaml. Immutable after loading.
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
//       factor: 0.5             # speed limits: allowed share of v_max, in (0, 1); default 0.5
// A top-level list of rules (without the `rules:` key) is accepted too.
#pragma once

#include <string>
#include <vector>

#include "worlds/geometry.h"

namespace aplnav::planner {

enum class RuleType { kOneWayRoad, kTwoWayRoad, kAvoid, kSpeedLimit };

// The YAML spelling, e.g. "one_way_road".
const char* to_string(RuleType type);

struct Rule {
  std::string id;
  RuleType type = RuleType::kAvoid;
  Polygon polygon;               // [m], map frame
  Vec2 direction = Vec2::Zero(); // roads: unit vector of the direction of travel; zero otherwise
  double speed_factor = 0.5;     // speed limits: allowed speed as a share of v_max, in (0, 1)
  std::string source;            // "file:line" of the rule, for later messages
};

struct RuleSet {
  std::string path;  // the file the rules came from ("" for inline text)
  std::vector<Rule> rules;

  // Index of the rule with this id, or -1.
  int find(const std::string& id) const;
};

// Reads a rules.yaml.
// @throws InputError naming the file, line and rule id for: a missing or unparsable file, an unknown
//   key or type, a missing id, a duplicate id, a polygon with fewer than 3 points, zero area, repeated
//   points or self-intersection, a road without direction (or with both heading_deg and direction, or a
//   zero-length direction), a direction on a zone, a speed factor outside (0, 1), a factor on a
//   non-speed rule.
RuleSet load_rules(const std::string& path);

// Parses rules.yaml text; `name` stands for the file in messages.
// @throws InputError as load_rules.
RuleSet parse_rules(const std::string& text, const std::string& name);

// The rules a world ships by default: <world_dir>/rules.yaml, else <world_dir>/rules/typical.yaml, or
// "" when it has neither. The commands use it when no --rules is given.
std::string default_rules_file(const std::string& world_dir);

// An empty rule set (no rules: the base specification).
inline RuleSet no_rules() { return RuleSet{}; }

}  // namespace aplnav::planner
