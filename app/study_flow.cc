// Phases, questionnaires, SUS scoring and rule checking of the study interface (study_flow.h).
#include "app/study_flow.h"

#include <cmath>
#include <cstdio>
#include <regex>
#include <set>
#include <sstream>

#include "planner/rules.h"
#include "worlds/input_error.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

const std::vector<std::pair<Phase, const char*>>& phase_names() {
  static const std::vector<std::pair<Phase, const char*>> names = {
      {Phase::kTrust, "trust"},
      {Phase::kSpecification, "specification"},
      {Phase::kSpecificationAssessment, "specification_assessment"},
      {Phase::kInteraction, "interaction"},
      {Phase::kInteractionAssessment, "interaction_assessment"},
      {Phase::kSus, "sus"},
      {Phase::kDone, "done"},
  };
  return names;
}

// The two self-assessment items asked after each main phase (paper section 4.2.2).
std::vector<QuestionItem> self_assessment_items(const std::string& phase_words) {
  return {
      {"how_well", "How well did you specify the robot's behaviour " + phase_words + "?", 1, 10, "very badly",
       "very well"},
      {"confidence", "How confident do you feel about using the system?", 1, 10, "not at all confident",
       "very confident"},
  };
}

// The ten items of the System Usability Scale (Brooke 1996), the standard instrument, answered on
// 1 (strongly disagree) .. 5 (strongly agree).
std::vector<QuestionItem> sus_items() {
  static const char* const texts[10] = {
      "I think that I would like to use this system frequently.",
      "I found the system unnecessarily complex.",
      "I thought the system was easy to use.",
      "I think that I would need the support of a technical person to be able to use this system.",
      "I found the various functions in this system were well integrated.",
      "I thought there was too much inconsistency in this system.",
      "I would imagine that most people would learn to use this system very quickly.",
      "I found the system very cumbersome to use.",
      "I felt very confident using the system.",
      "I needed to learn a lot of things before I could get going with this system.",
  };
  std::vector<QuestionItem> items;
  for (int i = 0; i < 10; ++i) {
    items.push_back({"sus_" + std::to_string(i + 1), texts[i], 1, 5, "strongly disagree", "strongly agree"});
  }
  return items;
}

std::string rule_label(std::size_t index, const json& rule) {
  std::string label = "rule " + std::to_string(index + 1);
  if (rule.is_object() && rule.contains("id") && rule["id"].is_string()) {
    label += " ('" + rule["id"].get<std::string>() + "')";
  }
  return label;
}

// Reads [x, y] as a point with finite coordinates.
Vec2 read_point(const json& p, const std::string& where) {
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
    throw InputError(where + ": a point must be [x, y] with two numbers [m]");
  }
  const Vec2 v(p[0].get<double>(), p[1].get<double>());
  if (!std::isfinite(v.x()) || !std::isfinite(v.y())) throw InputError(where + ": coordinates must be finite");
  return v;
}

// Shortest decimal that reads back as the same double.
std::string number(double v) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace

const char* to_string(Phase phase) {
  for (const auto& [p, name] : phase_names()) {
    if (p == phase) return name;
  }
  return "unknown";
}

Phase phase_from_string(const std::string& name) {
  for (const auto& [p, n] : phase_names()) {
    if (name == n) return p;
  }
  throw InputError("study database: unknown phase '" + name + "' (expected trust, specification, ..., done)");
}

Phase next_phase(Phase phase) {
  switch (phase) {
    case Phase::kTrust: return Phase::kSpecification;
    case Phase::kSpecification: return Phase::kSpecificationAssessment;
    case Phase::kSpecificationAssessment: return Phase::kInteraction;
    case Phase::kInteraction: return Phase::kInteractionAssessment;
    case Phase::kInteractionAssessment: return Phase::kSus;
    case Phase::kSus: return Phase::kDone;
    case Phase::kDone: return Phase::kDone;
  }
  return Phase::kDone;
}

std::optional<Questionnaire> questionnaire_for(Phase phase) {
  switch (phase) {
    case Phase::kTrust:
      return Questionnaire{"trust", "Before you start",
                           {{"trust",
                             "How much do you trust the robot to carry out the transport tasks in this facility "
                             "on its own?",
                             1, 10, "not at all", "completely"}}};
    case Phase::kSpecificationAssessment:
      return Questionnaire{"specification_assessment", "About your traffic rules",
                           self_assessment_items("with your traffic rules")};
    case Phase::kInteractionAssessment:
      return Questionnaire{"interaction_assessment", "About the path choices",
                           self_assessment_items("after choosing between paths")};
    case Phase::kSus:
      return Questionnaire{"sus", "The system overall", sus_items()};
    default:
      return std::nullopt;
  }
}

std::vector<Questionnaire> all_questionnaires() {
  std::vector<Questionnaire> out;
  for (const auto& [phase, name] : phase_names()) {
    if (auto q = questionnaire_for(phase)) out.push_back(*q);
  }
  return out;
}

json questionnaires_json() {
  json out = json::object();
  for (const Questionnaire& q : all_questionnaires()) {
    json items = json::array();
    for (const QuestionItem& it : q.items) {
      items.push_back({{"key", it.key}, {"text", it.text}, {"min", it.min}, {"max", it.max},
                       {"min_label", it.min_label}, {"max_label", it.max_label}});
    }
    out[q.name] = {{"name", q.name}, {"title", q.title}, {"items", items}};
  }
  return out;
}

std::vector<std::pair<std::string, int>> read_questionnaire_answers(const Questionnaire& q, const json& body) {
  if (!body.is_object() || !body.contains("answers") || !body["answers"].is_object()) {
    throw InputError("questionnaire '" + q.name + "': expected {\"answers\": {\"<item>\": <integer>, ...}}");
  }
  const json& answers = body["answers"];
  std::vector<std::pair<std::string, int>> out;
  for (const QuestionItem& it : q.items) {
    if (!answers.contains(it.key)) {
      throw InputError("questionnaire '" + q.name + "': item '" + it.key + "' is not answered");
    }
    const json& v = answers[it.key];
    if (!v.is_number_integer() || v.get<long long>() < it.min || v.get<long long>() > it.max) {
      throw InputError("questionnaire '" + q.name + "': item '" + it.key + "' must be an integer from " +
                       std::to_string(it.min) + " to " + std::to_string(it.max));
    }
    out.emplace_back(it.key, v.get<int>());
  }
  for (const auto& [key, value] : answers.items()) {
    bool known = false;
    for (const QuestionItem& it : q.items) known = known || it.key == key;
    if (!known) throw InputError("questionnaire '" + q.name + "': unknown item '" + key + "'");
  }
  return out;
}

double sus_score(const std::vector<int>& answers) {
  if (answers.size() != 10) {
    throw InputError("SUS: expected 10 answers, got " + std::to_string(answers.size()));
  }
  int sum = 0;
  for (std::size_t i = 0; i < answers.size(); ++i) {
    const int a = answers[i];
    if (a < 1 || a > 5) {
      throw InputError("SUS: item " + std::to_string(i + 1) + " is " + std::to_string(a) + "; answers are 1..5");
    }
    // items 1, 3, 5, 7, 9 are worded positively, 2, 4, 6, 8, 10 negatively
    sum += (i % 2 == 0) ? a - 1 : 5 - a;
  }
  return 2.5 * sum;
}

json check_rules(const json& body, const World& world) {
  if (!body.is_object() || !body.contains("rules") || !body["rules"].is_array()) {
    throw InputError("rules: expected {\"rules\": [ ... ]}");
  }
  const json& rules = body["rules"];
  if (rules.size() > kMaxRules) {
    throw InputError("rules: " + std::to_string(rules.size()) + " rules; at most " + std::to_string(kMaxRules));
  }
  static const std::regex id_pattern("[A-Za-z0-9_-]{1,40}");
  static const std::set<std::string> types = {"one_way_road", "two_way_road", "avoid", "speed_limit"};
  const Vec2 map_min = world.grid.origin();
  const Vec2 map_max = map_min + Vec2(world.grid.width_m(), world.grid.height_m());
  std::set<std::string> ids;
  json out = json::array();
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const json& r = rules[i];
    const std::string where = "rules: " + rule_label(i, r);
    if (!r.is_object()) throw InputError(where + ": a rule must be an object");
    for (const auto& [key, value] : r.items()) {
      if (key != "id" && key != "type" && key != "polygon" && key != "direction" && key != "factor") {
        throw InputError(where + ": unknown field '" + key + "' (fields: id, type, polygon, direction, factor)");
      }
    }

    // id and type
    if (!r.contains("id") || !r["id"].is_string() || !std::regex_match(r["id"].get<std::string>(), id_pattern)) {
      throw InputError(where + ": id must be 1 to 40 letters, digits, '_' or '-'");
    }
    const std::string id = r["id"];
    if (!ids.insert(id).second) throw InputError(where + ": the id '" + id + "' is used twice");
    if (!r.contains("type") || !r["type"].is_string() || !types.count(r["type"].get<std::string>())) {
      throw InputError(where + ": type must be one_way_road, two_way_road, avoid or speed_limit");
    }
    const std::string type = r["type"];
    const bool road = type == "one_way_road" || type == "two_way_road";

    // polygon: simple, on the map
    if (!r.contains("polygon") || !r["polygon"].is_array()) {
      throw InputError(where + ": polygon must be a list of [x, y] points [m]");
    }
    const json& pts = r["polygon"];
    if (pts.size() < 3 || pts.size() > kMaxPolygonPoints) {
      throw InputError(where + ": a polygon needs 3 to " + std::to_string(kMaxPolygonPoints) + " points, it has " +
                       std::to_string(pts.size()));
    }
    Polygon polygon;
    json canon_pts = json::array();
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Vec2 p = read_point(pts[k], where + ", point " + std::to_string(k + 1));
      if (p.x() < map_min.x() || p.y() < map_min.y() || p.x() > map_max.x() || p.y() > map_max.y()) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), ", point %zu (%.2f, %.2f) lies off the map (x %.1f..%.1f, y %.1f..%.1f m)",
                      k + 1, p.x(), p.y(), map_min.x(), map_max.x(), map_min.y(), map_max.y());
        throw InputError(where + buf);
      }
      polygon.points.push_back(p);
      canon_pts.push_back({p.x(), p.y()});
    }
    if (const auto defect = polygon_defect(polygon)) throw InputError(where + ": polygon " + *defect);
    json canon = {{"id", id}, {"type", type}, {"polygon", canon_pts}};

    // direction for roads, factor for speed limits, neither elsewhere
    if (road) {
      if (!r.contains("direction") || !r["direction"].is_array() || r["direction"].size() != 2) {
        throw InputError(where + ": a road needs a direction [[x, y], [x, y]] (from, to) [m]");
      }
      const Vec2 a = read_point(r["direction"][0], where + ", direction start");
      const Vec2 b = read_point(r["direction"][1], where + ", direction end");
      if ((b - a).norm() < 1e-6) throw InputError(where + ": the direction's two points coincide");
      canon["direction"] = {{a.x(), a.y()}, {b.x(), b.y()}};
    } else if (r.contains("direction")) {
      throw InputError(where + ": only roads have a direction");
    }
    if (type == "speed_limit") {
      double factor = 0.5;
      if (r.contains("factor")) {
        if (!r["factor"].is_number()) throw InputError(where + ": factor must be a number in (0, 1)");
        factor = r["factor"].get<double>();
      }
      if (!(factor > 0.0 && factor < 1.0)) throw InputError(where + ": factor must lie in (0, 1)");
      canon["factor"] = factor;
    } else if (r.contains("factor")) {
      throw InputError(where + ": only speed limits have a factor");
    }
    out.push_back(canon);
  }
  json checked = {{"rules", out}};
  // the planner's own parser has the last word on the rules.yaml stored and exported
  planner::parse_rules(rules_yaml(checked), "rules drawn");
  return checked;
}

std::string rules_yaml(const json& checked) {
  std::ostringstream y;
  y << "# rules drawn by a participant in the study interface (aplnav serve)\n";
  const json& rules = checked.at("rules");
  if (rules.empty()) {
    y << "rules: []\n";
    return y.str();
  }
  y << "rules:\n";
  for (const json& r : rules) {
    y << "  - id: " << r.at("id").get<std::string>() << "\n";
    y << "    type: " << r.at("type").get<std::string>() << "\n";
    y << "    polygon: [";
    bool first = true;
    for (const json& p : r.at("polygon")) {
      y << (first ? "" : ", ") << "[" << number(p[0].get<double>()) << ", " << number(p[1].get<double>()) << "]";
      first = false;
    }
    y << "]\n";
    if (r.contains("direction")) {
      const json& d = r["direction"];
      y << "    direction: [[" << number(d[0][0].get<double>()) << ", " << number(d[0][1].get<double>()) << "], ["
        << number(d[1][0].get<double>()) << ", " << number(d[1][1].get<double>()) << "]]\n";
    }
    if (r.contains("factor")) y << "    factor: " << number(r["factor"].get<double>()) << "\n";
  }
  return y.str();
}

}  // namespace aplnav::study
