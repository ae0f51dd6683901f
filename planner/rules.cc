// Reading and validating rules.yaml.
#include "planner/rules.h"

#include <filesystem>

#include <array>
#include <cmath>
#include <set>

#include "worlds/input_error.h"
#include "worlds/yaml_io.h"

namespace aplnav::planner {
namespace {

constexpr std::array<std::pair<RuleType, const char*>, 4> kTypeNames{{
    {RuleType::kOneWayRoad, "one_way_road"},
    {RuleType::kTwoWayRoad, "two_way_road"},
    {RuleType::kAvoid, "avoid"},
    {RuleType::kSpeedLimit, "speed_limit"},
}};

bool valid_id(const std::string& id) {
  if (id.empty()) return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool is_road(RuleType t) { return t == RuleType::kOneWayRoad || t == RuleType::kTwoWayRoad; }

Rule parse_rule(const YamlDoc& doc, const YAML::Node& node, std::size_t index) {
  const std::string ordinal = "rule " + std::to_string(index + 1);
  require_map(doc, node, ordinal);
  Rule rule;
  rule.source = where(doc, node);
  rule.id = read_string(doc, require_field(doc, node, "id", ordinal), ordinal + " id");
  if (!valid_id(rule.id)) {
    throw InputError(where(doc, node["id"]) + ": " + ordinal + " id '" + rule.id +
                     "' is invalid; use letters, digits, '_' and '-' only (constraint ids append '.reward' etc.)");
  }
  const std::string ctx = "rule '" + rule.id + "'";
  reject_unknown_keys(doc, node, {"id", "type", "polygon", "heading_deg", "direction", "factor"}, ctx);

  // type
  const YAML::Node type_node = require_field(doc, node, "type", ctx);
  const std::string type = read_string(doc, type_node, ctx + " type");
  bool known = false;
  for (const auto& [t, name] : kTypeNames) {
    if (type == name) {
      rule.type = t;
      known = true;
    }
  }
  if (!known) {
    throw InputError(where(doc, type_node) + ": " + ctx + " has unknown type '" + type +
                     "'; known types: one_way_road, two_way_road, avoid, speed_limit");
  }

  // polygon: a simple polygon
  const YAML::Node poly_node = require_field(doc, node, "polygon", ctx);
  rule.polygon.points = read_points(doc, poly_node, ctx + " polygon");
  if (auto defect = polygon_defect(rule.polygon)) {
    throw InputError(where(doc, poly_node) + ": " + ctx + " polygon " + *defect +
                     "; give at least 3 distinct points of a simple (not self-intersecting) polygon");
  }

  // direction of roads: a heading or two points, exactly one of them
  const YAML::Node heading = node["heading_deg"];
  const YAML::Node direction = node["direction"];
  const bool has_heading = heading.IsDefined() && !heading.IsNull();
  const bool has_direction = direction.IsDefined() && !direction.IsNull();
  if (is_road(rule.type)) {
    if (!has_heading && !has_direction) {
      throw InputError(where(doc, node) + ": " + ctx + " is a " + type +
                       " without direction; add heading_deg (degrees counter-clockwise from +x) or "
                       "direction: [[x1, y1], [x2, y2]]");
    }
    if (has_heading && has_direction) {
      throw InputError(where(doc, node) + ": " + ctx + " gives both heading_deg and direction; keep one of them");
    }
    if (has_heading) {
      const double deg = read_double(doc, heading, ctx + " heading_deg");
      const double rad = deg * M_PI / 180.0;
      rule.direction = Vec2(std::cos(rad), std::sin(rad));
    } else {
      const auto pts = read_points(doc, direction, ctx + " direction");
      if (pts.size() != 2) {
        throw InputError(where(doc, direction) + ": " + ctx + " direction must be two points [[x1, y1], [x2, y2]], found " +
                         std::to_string(pts.size()));
      }
      const Vec2 d = pts[1] - pts[0];
      if (d.norm() < 1e-9) {
        throw InputError(where(doc, direction) + ": " + ctx + " direction has two equal points; give two distinct points");
      }
      rule.direction = d.normalized();
    }
  } else if (has_heading || has_direction) {
    throw InputError(where(doc, has_heading ? heading : direction) + ": " + ctx + " is a " + type +
                     " zone, which has no direction; remove heading_deg/direction or make it a road");
  }

  // speed factor
  const YAML::Node factor = node["factor"];
  if (factor.IsDefined() && !factor.IsNull()) {
    if (rule.type != RuleType::kSpeedLimit) {
      throw InputError(where(doc, factor) + ": " + ctx + " is a " + type +
                       ", which has no speed factor; remove 'factor' or make it a speed_limit");
    }
    rule.speed_factor = read_double(doc, factor, ctx + " factor");
    if (!(rule.speed_factor > 0.0 && rule.speed_factor < 1.0)) {
      throw InputError(where(doc, factor) + ": " + ctx + " speed factor " + factor.Scalar() +
                       " is outside (0, 1); give the allowed share of the maximum speed, e.g. 0.5");
    }
  }
  return rule;
}

RuleSet parse_doc(const YamlDoc& doc) {
  RuleSet set;
  set.path = doc.path;
  YAML::Node list = doc.root;
  if (list.IsNull() || !list.IsDefined()) return set;  // an empty file: no rules
  if (list.IsMap()) {
    reject_unknown_keys(doc, list, {"rules"}, "the rules file");
    list = require_field(doc, doc.root, "rules", "the rules file");
  }
  if (!list.IsSequence()) {
    throw InputError(where(doc, list) + ": the rules must be a list of rules ('rules: [...]')");
  }
  std::set<std::string> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Rule rule = parse_rule(doc, list[i], i);
    if (!ids.insert(rule.id).second) {
      throw InputError(rule.source + ": rule '" + rule.id + "' is defined twice; give every rule its own id");
    }
    set.rules.push_back(std::move(rule));
  }
  return set;
}

}  // namespace

const char* to_string(RuleType type) {
  for (const auto& [t, name] : kTypeNames) {
    if (t == type) return name;
  }
  return "?";
}

int RuleSet::find(const std::string& id) const {
  for (std::size_t i = 0; i < rules.size(); ++i) {
    if (rules[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

RuleSet load_rules(const std::string& path) { return parse_doc(load_yaml_file(path)); }

RuleSet parse_rules(const std::string& text, const std::string& name) { return parse_doc(parse_yaml_text(text, name)); }

std::string default_rules_file(const std::string& world_dir) {
  for (const char* candidate : {"rules.yaml", "rules/typical.yaml"}) {
    const std::filesystem::path p = std::filesystem::path(world_dir) / candidate;
    if (std::filesystem::exists(p)) return p.string();
  }
  return "";
}

}  // namespace aplnav::planner
