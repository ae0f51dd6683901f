// The rule kinds, checking drafted rules, and reading and writing rules.yaml.
#include "worlds/rules.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "worlds/errors.h"
#include "worlds/yaml_io.h"

namespace aplnav {
namespace {

// Where a field was written, or where the rule was.
const std::string& at(const std::string& field_at, const RuleDraft& d) { return field_at.empty() ? d.at : field_at; }

std::string number(double v) { return shortest_number(v); }

// (appended step by step: GCC 12 warns falsely (-Wrestrict) about `literal + std::string` here)
std::string point_text(const Vec2& p) {
  std::string out = "[";
  out.append(number(p.x())).append(", ").append(number(p.y())).append("]");
  return out;
}

bool finite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

// A rule of rules.yaml as a draft: the fields' types are checked here, their meaning by check_rule.
RuleDraft read_draft(const YamlDoc& doc, const YAML::Node& node, std::size_t index) {
  const std::string ordinal = "rule " + std::to_string(index + 1);
  require_map(doc, node, ordinal);
  RuleDraft d;
  d.at = where(doc, node);
  const YAML::Node id = require_field(doc, node, "id", ordinal);
  d.id = read_string(doc, id, ordinal + " id");
  d.at_id = where(doc, id);
  if (!valid_rule_id(d.id)) {
    throw InputError(d.at_id + ": " + ordinal + " id '" + d.id +
                     "' is invalid; use letters, digits, '_' and '-' only (constraint ids append '.reward' etc.)");
  }
  const std::string ctx = "rule '" + d.id + "'";
  reject_unknown_keys(doc, node, {"id", "type", "polygon", "heading_deg", "direction", "factor"}, ctx);
  const YAML::Node type = require_field(doc, node, "type", ctx);
  d.type = read_string(doc, type, ctx + " type");
  d.at_type = where(doc, type);
  const YAML::Node polygon = require_field(doc, node, "polygon", ctx);
  d.polygon = read_points(doc, polygon, ctx + " polygon");
  d.at_polygon = where(doc, polygon);
  const YAML::Node heading = node["heading_deg"];
  if (heading.IsDefined() && !heading.IsNull()) d.heading_deg = read_double(doc, heading, ctx + " heading_deg");
  const YAML::Node direction = node["direction"];
  if (direction.IsDefined() && !direction.IsNull()) {
    d.direction = read_points(doc, direction, ctx + " direction");
    d.at_direction = where(doc, direction);
  } else if (d.heading_deg) {
    d.at_direction = where(doc, heading);
  }
  const YAML::Node factor = node["factor"];
  if (factor.IsDefined() && !factor.IsNull()) {
    d.factor = read_double(doc, factor, ctx + " factor");
    d.at_factor = where(doc, factor);
  }
  return d;
}

RuleSet parse_doc(const YamlDoc& doc) {
  YAML::Node list = doc.root;
  // an empty file is more likely a mistake (a file not yet written, a wrong path) than a choice
  if (list.IsNull() || !list.IsDefined()) {
    throw InputError(doc.path + ": the rules file is empty; write 'rules: []' for a rule set without rules, "
                     "or give --rules none");
  }
  if (list.IsMap()) {
    reject_unknown_keys(doc, list, {"rules"}, "the rules file");
    list = require_field(doc, doc.root, "rules", "the rules file");
  }
  if (!list.IsSequence()) {
    throw InputError(where(doc, list) + ": the rules must be a list of rules ('rules: [...]')");
  }
  std::vector<RuleDraft> drafts;
  for (std::size_t i = 0; i < list.size(); ++i) drafts.push_back(read_draft(doc, list[i], i));
  return check_rules(drafts, doc.path);
}

}  // namespace

const std::vector<RuleKind>& rule_kinds() {
  static const std::vector<RuleKind> kinds = {
      {RuleType::kOneWayRoad, "one_way_road", "one-way road", true, false, false},
      {RuleType::kTwoWayRoad, "two_way_road", "two-way road", true, true, false},
      {RuleType::kAvoid, "avoid", "avoid zone", false, false, false},
      {RuleType::kSpeedLimit, "speed_limit", "speed limit", false, false, true},
  };
  return kinds;
}

const RuleKind& rule_kind(RuleType type) {
  for (const RuleKind& k : rule_kinds()) {
    if (k.type == type) return k;
  }
  APLNAV_FAIL("a RuleType without a row in rule_kinds()");
}

std::optional<RuleType> rule_type_from_string(std::string_view name) {
  for (const RuleKind& k : rule_kinds()) {
    if (name == k.name) return k.type;
  }
  return std::nullopt;
}

const char* to_string(RuleType type) { return rule_kind(type).name; }

std::string rule_type_names() {
  std::string out;
  for (const RuleKind& k : rule_kinds()) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

bool valid_rule_id(const std::string& id) {
  if (id.empty()) return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

Rule check_rule(const RuleDraft& d) {
  Rule rule;
  rule.source = d.at;
  rule.id = d.id;
  if (!valid_rule_id(d.id)) {
    throw InputError(at(d.at_id, d) + ": rule id '" + d.id +
                     "' is invalid; use letters, digits, '_' and '-' only (constraint ids append '.reward' etc.)");
  }
  const std::string ctx = "rule '" + d.id + "'";

  // type
  const auto type = rule_type_from_string(d.type);
  if (!type) {
    throw InputError(at(d.at_type, d) + ": " + ctx + " has unknown type '" + d.type + "'; known types: " +
                     rule_type_names());
  }
  rule.type = *type;
  const RuleKind& kind = rule_kind(rule.type);

  // polygon: a simple polygon of finite points
  for (const Vec2& p : d.polygon) {
    if (!finite(p)) throw InputError(at(d.at_polygon, d) + ": " + ctx + " polygon has a coordinate that is not a finite number");
  }
  rule.polygon.points = d.polygon;
  if (auto defect = polygon_defect(rule.polygon)) {
    throw InputError(at(d.at_polygon, d) + ": " + ctx + " polygon " + *defect +
                     "; give at least 3 distinct points of a simple (not self-intersecting) polygon");
  }

  // direction of roads: a heading or two points, exactly one of them
  if (kind.road) {
    if (!d.heading_deg && !d.direction) {
      throw InputError(d.at + ": " + ctx + " is a " + d.type +
                       " without direction; add heading_deg (degrees counter-clockwise from +x) or "
                       "direction: [[x1, y1], [x2, y2]]");
    }
    if (d.heading_deg && d.direction) {
      throw InputError(d.at + ": " + ctx + " gives both heading_deg and direction; keep one of them");
    }
    if (d.heading_deg) {
      if (!std::isfinite(*d.heading_deg)) throw InputError(at(d.at_direction, d) + ": " + ctx + " heading_deg is not a finite number");
      if (std::abs(*d.heading_deg) > 360.0) {
        throw InputError(at(d.at_direction, d) + ": " + ctx + " heading_deg " + number(*d.heading_deg) +
                         " lies outside [-360, 360]; the heading is in degrees counter-clockwise from +x");
      }
      const double rad = *d.heading_deg * M_PI / 180.0;
      rule.direction = Vec2(std::cos(rad), std::sin(rad));
    } else {
      const std::vector<Vec2>& pts = *d.direction;
      if (pts.size() != 2) {
        throw InputError(at(d.at_direction, d) + ": " + ctx + " direction must be two points [[x1, y1], [x2, y2]], found " +
                         std::to_string(pts.size()));
      }
      if (!finite(pts[0]) || !finite(pts[1])) {
        throw InputError(at(d.at_direction, d) + ": " + ctx + " direction has a coordinate that is not a finite number");
      }
      const Vec2 v = pts[1] - pts[0];
      if (v.norm() < 1e-9) {
        throw InputError(at(d.at_direction, d) + ": " + ctx + " direction has two equal points; give two distinct points");
      }
      rule.direction = v.normalized();
      rule.direction_points = pts;
    }
  } else if (d.heading_deg || d.direction) {
    throw InputError(at(d.at_direction, d) + ": " + ctx + " is a " + d.type +
                     " zone, which has no direction; remove heading_deg/direction or make it a road");
  }

  // speed factor
  if (d.factor) {
    if (!kind.speed_factor) {
      throw InputError(at(d.at_factor, d) + ": " + ctx + " is a " + d.type +
                       ", which has no speed factor; remove 'factor' or make it a speed_limit");
    }
    rule.speed_factor = *d.factor;
    if (!(rule.speed_factor >= kSpeedFactorMin && rule.speed_factor < kSpeedFactorMaxExclusive)) {
      throw InputError(at(d.at_factor, d) + ": " + ctx + " speed factor " + number(*d.factor) + " is outside [" +
                       number(kSpeedFactorMin) + ", " + number(kSpeedFactorMaxExclusive) +
                       "); give the allowed share of the maximum speed, e.g. " + number(kDefaultSpeedFactor));
    }
  }
  return rule;
}

RuleSet check_rules(const std::vector<RuleDraft>& drafts, const std::string& path) {
  RuleSet set;
  set.path = path;
  std::set<std::string> ids;
  for (const RuleDraft& d : drafts) {
    Rule rule = check_rule(d);
    if (!ids.insert(rule.id).second) {
      throw InputError(rule.source + ": rule '" + rule.id + "' is defined twice; give every rule its own id");
    }
    set.rules.push_back(std::move(rule));
  }
  return set;
}

void check_rules_on_map(const RuleSet& rules, const MapRect& map) {
  const double tol = 1e-9;
  for (const Rule& rule : rules.rules) {
    for (std::size_t i = 0; i < rule.polygon.points.size(); ++i) {
      const Vec2& p = rule.polygon.points[i];
      if (!map.contains(p, tol)) {
        auto g = [](double v) {
          char buf[32];
          std::snprintf(buf, sizeof(buf), "%.6g", v);
          return std::string(buf);
        };
        throw InputError(rule.source + ": rule '" + rule.id + "' polygon point " + std::to_string(i + 1) + " (" +
                         g(p.x()) + ", " + g(p.y()) + ") lies off the map, which spans " + map.describe() +
                         "; move it onto the map");
      }
    }
  }
}

int RuleSet::find(const std::string& id) const {
  for (std::size_t i = 0; i < rules.size(); ++i) {
    if (rules[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

RuleSet load_rules(const std::string& path) { return parse_doc(load_yaml_file(path)); }

RuleSet parse_rules(const std::string& text, const std::string& name) { return parse_doc(parse_yaml_text(text, name)); }

std::string rules_yaml(const RuleSet& rules, const std::string& comment) {
  std::ostringstream y;
  if (!comment.empty()) y << "# " << comment << "\n";
  if (rules.rules.empty()) {
    y << "rules: []\n";
    return y.str();
  }
  y << "rules:\n";
  for (const Rule& r : rules.rules) {
    y << "  - id: " << r.id << "\n";
    y << "    type: " << to_string(r.type) << "\n";
    y << "    polygon: [";
    for (std::size_t i = 0; i < r.polygon.points.size(); ++i) y << (i ? ", " : "") << point_text(r.polygon.points[i]);
    y << "]\n";
    if (rule_kind(r.type).road) {
      if (r.direction_points.size() == 2) {
        y << "    direction: [" << point_text(r.direction_points[0]) << ", " << point_text(r.direction_points[1]) << "]\n";
      } else {
        y << "    heading_deg: " << number(std::atan2(r.direction.y(), r.direction.x()) * 180.0 / M_PI) << "\n";
      }
    }
    if (rule_kind(r.type).speed_factor) y << "    factor: " << number(r.speed_factor) << "\n";
  }
  return y.str();
}

std::string default_rules_file(const std::string& world_dir) {
  for (const char* candidate : {"rules.yaml", "rules/typical.yaml"}) {
    const std::filesystem::path p = std::filesystem::path(world_dir) / candidate;
    std::error_code ec;
    if (std::filesystem::exists(p, ec)) return p.string();
  }
  return "";
}

}  // namespace aplnav
