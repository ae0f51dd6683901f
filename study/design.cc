// Reading a study design and assigning participants to its conditions (study/design.h).
#include "study/design.h"

#include <algorithm>
#include <filesystem>
#include <type_traits>
#include <numeric>
#include <random>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "learning/learner.h"
#include "learning/policy.h"
#include "learning/session.h"
#include "study/api.h"
#include "study/scenarios.h"
#include "worlds/errors.h"
#include "worlds/yaml_io.h"

namespace aplnav::study {
namespace {

namespace fs = std::filesystem;

// splitmix64 of x: spreads a study seed and a name into a seed.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  return h;
}

const std::regex& name_pattern() {
  static const std::regex pattern("[A-Za-z0-9_-]{1,32}");
  return pattern;
}

// A path of the design file, resolved against its folder; it must exist.
// @throws InputError naming file:line and the field for a missing file.
std::string design_path(const YamlDoc& doc, const YAML::Node& node, const std::string& at, const char* key) {
  const std::string given = read_string(doc, node, at + " " + key);
  if (given.empty()) throw InputError(where(doc, node) + ": " + at + ": " + key + " is empty; give a path");
  fs::path p(given);
  if (p.is_relative()) p = fs::absolute(doc.path).parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    throw InputError(where(doc, node) + ": " + at + ": " + key + " '" + given + "' not found (" + p.string() +
                     "; a relative path is read from the design file's folder)");
  }
  return p.string();
}

// The condition's scenario fields (study/scenarios.h), each checked where the planner would only
// name the value: numbers in range, paths that exist.
void read_scenario_fields(const YamlDoc& doc, const YAML::Node& node, const std::string& at, StudyCondition& c) {
  planner::ScenarioOptions typed;
  for_each_scenario_field(typed, [&](const char* key, auto& field, bool design) {
    const YAML::Node v = node[key];
    if (!design || !v) return;
    using T = std::decay_t<decltype(field)>;
    const std::string what = at + " " + key;
    const std::string here = where(doc, v) + ": " + at + ": " + key + " ";
    if constexpr (std::is_same_v<T, std::string>) {
      c.scenario[key] = design_path(doc, v, at, key);
    } else if constexpr (std::is_same_v<T, bool>) {
      c.scenario[key] = read_bool(doc, v, what);
    } else if constexpr (std::is_same_v<T, int>) {
      c.scenario[key] = read_int(doc, v, what);
    } else {
      c.scenario[key] = read_double(doc, v, what);
    }
    if (const std::string problem = scenario_field_problem(key, c.scenario[key]); !problem.empty()) {
      throw InputError(here + problem);
    }
    c.field_where[key] = where(doc, v);
  });
  if (node["robot"]) {
    c.robot = design_path(doc, node["robot"], at, "robot");
    c.field_where["robot"] = where(doc, node["robot"]);
  }
}

StudyCondition read_condition(const YamlDoc& doc, const YAML::Node& node, std::size_t index) {
  const std::string context = "condition " + std::to_string(index + 1);
  require_map(doc, node, context);
  std::vector<std::string> keys = {"name", "policy", "learner", "sample", "iterations", "seed", "robot"};
  {
    planner::ScenarioOptions names;
    for_each_scenario_field(names, [&](const char* key, const auto&, bool design) {
      if (design) keys.push_back(key);
    });
  }
  reject_unknown_keys(doc, node, keys, context);
  StudyCondition c;
  const YAML::Node name = require_field(doc, node, "name", context);
  c.name = read_string(doc, name, context + " name");
  if (!std::regex_match(c.name, name_pattern())) {
    throw InputError(where(doc, name) + ": condition name '" + c.name +
                     "' must be 1 to 32 letters, digits, '_' or '-'");
  }
  const std::string at = "condition '" + c.name + "'";

  // the learner's settings, checked as `aplnav learn` checks them
  if (node["policy"]) {
    c.policy = read_string(doc, node["policy"], at + " policy");
    try {
      c.policy = learning::checked_policy_name(c.policy);
    } catch (const InputError& e) {
      throw InputError(where(doc, node["policy"]) + ": " + at + ": " + e.what());
    }
  }
  learning::SessionOptions check;
  check.policy.name = c.policy;
  if (node["learner"]) {
    c.learner = read_string(doc, node["learner"], at + " learner");
    try {
      check.learner.model = learning::parse_learner_model(c.learner, "learner");
    } catch (const InputError& e) {
      throw InputError(where(doc, node["learner"]) + ": " + at + ": " + e.what());
    }
  }
  try {
    learning::check_session_options(check);
  } catch (const InputError& e) {
    throw InputError(where(doc, node) + ": " + at + ": " + e.what());
  }
  if (node["sample"]) {
    const YAML::Node s = node["sample"];
    if (s.IsScalar() && s.Scalar() == "all") {
      c.sample = 0;
    } else {
      c.sample = read_int(doc, s, at + " sample");
      if (c.sample < 1) throw InputError(where(doc, s) + ": " + at + ": sample must be a positive number of tasks or all");
    }
  }
  if (node["iterations"]) {
    c.iterations = read_int(doc, node["iterations"], at + " iterations");
    if (c.iterations < 1 || c.iterations > 20) {
      throw InputError(where(doc, node["iterations"]) + ": " + at + ": iterations is " + std::to_string(c.iterations) +
                       "; the study allows 1 to 20");
    }
  }
  if (node["seed"]) {
    const YAML::Node s = node["seed"];
    const std::string text = s.IsScalar() ? s.Scalar() : s.IsSequence() ? "a list" : s.IsMap() ? "a mapping" : "nothing";
    if (text == "participant") {
      c.seed_rule = SeedRule::kParticipant;
    } else if (text == "condition") {
      c.seed_rule = SeedRule::kCondition;
    } else {
      static const std::regex number("[0-9]{1,18}");
      if (!std::regex_match(text, number)) {
        throw InputError(where(doc, s) + ": " + at + ": seed must be participant, condition or a number of at most "
                         "18 digits, not " + (s.IsScalar() ? "'" + text + "'" : text));
      }
      c.seed_rule = SeedRule::kFixed;
      c.fixed_seed = std::stoull(text);
    }
  }
  read_scenario_fields(doc, node, at, c);
  c.where = where(doc, node);
  if (const auto colon = c.where.rfind(':'); colon != std::string::npos && colon > doc.path.size()) {
    c.where = c.where.substr(0, colon);  // file:line, without the column
  }
  return c;
}

}  // namespace

std::string StudyCondition::settings_json() const {
  nlohmann::json j = {{"policy", policy}, {"learner", learner}, {"sample", sample}, {"iterations", iterations}};
  j["seed"] = seed_rule == SeedRule::kParticipant ? nlohmann::json("participant")
              : seed_rule == SeedRule::kCondition ? nlohmann::json("condition")
                                                  : nlohmann::json(std::to_string(fixed_seed));
  return j.dump();
}

const StudyCondition* StudyDesign::find(const std::string& name) const {
  for (const StudyCondition& c : conditions) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

const StudyCondition* StudyDesign::assign(std::int64_t arrival, const std::string& code,
                                          std::uint64_t study_seed) const {
  APLNAV_DEMAND(!conditions.empty() && arrival >= 0);
  if (assignment == AssignmentRule::kTable) {
    const auto it = table.find(code);
    return it == table.end() ? nullptr : find(it->second);
  }
  const auto k = static_cast<std::int64_t>(conditions.size());
  const std::int64_t block = arrival / k;
  const std::int64_t place = arrival % k;
  if (assignment == AssignmentRule::kLatinSquare) {
    return &conditions[static_cast<std::size_t>((block + place) % k)];
  }
  // the block's order: a shuffle seeded by the study seed and the block alone, so that a restarted
  // server continues the same sequence
  std::vector<std::size_t> order(conditions.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(mix(study_seed ^ mix(static_cast<std::uint64_t>(block) + 0x5eed)));
  for (std::size_t i = order.size(); i > 1; --i) {
    // Fisher-Yates with our own bounded draw (std::uniform_int_distribution differs between libraries)
    const std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  return &conditions[order[static_cast<std::size_t>(place)]];
}

StudyDesign single_condition_design(StudyCondition condition) {
  StudyDesign d;
  d.conditions.push_back(std::move(condition));
  return d;
}

StudyDesign load_design(const std::string& path) {
  const YamlDoc doc = load_yaml_file(path);
  require_map(doc, doc.root, "study design");
  reject_unknown_keys(doc, doc.root, {"conditions", "assignment", "table", "show_sus_score"}, "study design");
  StudyDesign d;
  d.source = path;

  // the conditions
  const YAML::Node list = require_field(doc, doc.root, "conditions", "study design");
  if (!list.IsSequence() || list.size() == 0) {
    throw InputError(where(doc, list) + ": conditions must be a list of one or more conditions, each with a name");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    StudyCondition c = read_condition(doc, list[i], i);
    if (!names.insert(c.name).second) {
      throw InputError(where(doc, list[i]) + ": condition '" + c.name + "' is named twice");
    }
    d.conditions.push_back(std::move(c));
  }

  // whether a participant sees their own SUS score at the end
  if (doc.root["show_sus_score"]) d.show_sus_score = read_bool(doc, doc.root["show_sus_score"], "show_sus_score");

  // the assignment
  if (doc.root["assignment"]) {
    const std::string a = read_string(doc, doc.root["assignment"], "assignment");
    if (a == "balanced") {
      d.assignment = AssignmentRule::kBalanced;
    } else if (a == "latin_square") {
      d.assignment = AssignmentRule::kLatinSquare;
    } else if (a == "table") {
      d.assignment = AssignmentRule::kTable;
    } else {
      throw InputError(where(doc, doc.root["assignment"]) + ": assignment '" + a +
                       "' is not one of balanced, latin_square, table");
    }
  }
  if (doc.root["table"] && d.assignment != AssignmentRule::kTable) {
    throw InputError(where(doc, doc.root["table"]) + ": a table is only read with 'assignment: table'");
  }
  if (d.assignment == AssignmentRule::kTable) {
    const YAML::Node t = require_field(doc, doc.root, "table", "study design with assignment: table");
    require_map(doc, t, "table");
    if (t.size() == 0) throw InputError(where(doc, t) + ": the table lists no participant");
    for (const auto& entry : t) {
      const std::string id = read_string(doc, entry.first, "table participant id");
      if (!std::regex_match(id, name_pattern())) {
        throw InputError(where(doc, entry.first) + ": participant id '" + id +
                         "' must be 1 to 32 letters, digits, '_' or '-'");
      }
      const std::string condition = read_string(doc, entry.second, "table condition of " + id);
      if (!d.find(condition)) {
        throw InputError(where(doc, entry.second) + ": participant " + id + ": no condition is named '" + condition +
                         "'");
      }
      if (!d.table.emplace(normalised_participant_id(id), condition).second) {
        throw InputError(where(doc, entry.first) + ": participant id " + normalised_participant_id(id) +
                         " is listed twice (ids are compared in upper case)");
      }
    }
  }
  return d;
}

std::uint64_t session_seed(const StudyCondition& condition, std::uint64_t study_seed, const std::string& code) {
  switch (condition.seed_rule) {
    case SeedRule::kParticipant:
      return mix(study_seed ^ fnv1a(code)) & 0x7fffffffffffffffULL;
    case SeedRule::kCondition:
      return mix(study_seed ^ mix(fnv1a(condition.name))) & 0x7fffffffffffffffULL;
    case SeedRule::kFixed:
      return condition.fixed_seed & 0x7fffffffffffffffULL;
  }
  APLNAV_FAIL("unknown seed rule");
}

std::string to_string(AssignmentRule rule) {
  switch (rule) {
    case AssignmentRule::kBalanced:
      return "balanced";
    case AssignmentRule::kLatinSquare:
      return "latin_square";
    case AssignmentRule::kTable:
      return "table";
  }
  APLNAV_FAIL("unknown assignment rule");
}

}  // namespace aplnav::study
