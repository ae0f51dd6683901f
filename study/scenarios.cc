// The scenarios of a study's conditions (study/scenarios.h).
#include "study/scenarios.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <type_traits>

#include "worlds/errors.h"
#include "worlds/yaml_io.h"

namespace aplnav::study {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A field's value as a message writes it.
std::string shown(const json& v) {
  if (v.is_number_float()) return shortest_number(v.get<double>());
  if (v.is_string()) return v.get<std::string>().empty() ? std::string("(the embedded facility)") : v.get<std::string>();
  return v.dump();
}

// Reads `v` into `field`, its type checked.
// @throws InputError naming `where` and `key` for a value of another type.
template <class T>
void read_field(const json& v, T& field, const std::string& key, const std::string& where) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw InputError(where + ": " + key + " must be text, not " + v.dump());
    field = v.get<std::string>();
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw InputError(where + ": " + key + " must be true or false, not " + v.dump());
    field = v.get<bool>();
  } else if constexpr (std::is_same_v<T, int>) {
    if (!v.is_number_integer()) throw InputError(where + ": " + key + " must be an integer, not " + v.dump());
    field = v.get<int>();
  } else {
    static_assert(std::is_same_v<T, double>);
    if (!v.is_number()) throw InputError(where + ": " + key + " must be a number, not " + v.dump());
    field = v.get<double>();
  }
}

json record_json(const planner::ScenarioOptions& options) {
  json j = json::object();
  for_each_scenario_field(options, [&](const char* key, const auto& field, bool) { j[key] = field; });
  const std::string& world = options.world;
  j["world"] = world.empty() ? std::string() : fs::absolute(world).lexically_normal().string();
  return j;
}

}  // namespace

std::string scenario_field_problem(const std::string& key, const json& value) {
  if (key == "connectivity") {
    if (value.is_number_integer() && (value.get<int>() == 8 || value.get<int>() == 16)) return "";
    return "is " + shown(value) + "; give 8 or 16 neighbours per vertex";
  }
  const bool number =
      key == "lattice" || key == "radius" || key == "v_max" || key == "eps" || key == "snap_tolerance";
  if (!number) return "";
  const double x = value.is_number() ? value.get<double>() : std::nan("");
  const bool zero_allowed = key == "radius" || key == "snap_tolerance";
  const bool ok = std::isfinite(x) && (zero_allowed ? x >= 0 : x > 0) && (key != "eps" || x < 1);
  if (ok) return "";
  return "is " + shown(value) + "; give " +
         (key == "radius"           ? "a clearance of 0 or more [m], e.g. 0.3"
          : key == "snap_tolerance" ? "a distance of 0 or more [m] (0: two lattice steps), e.g. 1.5"
          : key == "eps"            ? "a number between 0 and 1, e.g. 0.01"
          : key == "lattice"        ? "a positive lattice step [m], e.g. 0.5"
                                    : "a positive speed [m/s], e.g. 1.0");
}

std::string scenario_record(const planner::ScenarioOptions& options) { return record_json(options).dump(); }

planner::ScenarioOptions scenario_from_record(const std::string& record, const std::string& where) {
  const json j = json::parse(record, nullptr, false);
  if (!j.is_object()) throw InputError(where + ": the stored scenario is not a JSON object: " + record);
  planner::ScenarioOptions o;
  o.rules_path = "none";
  // a field the record lacks was added after it was written: its default, as when it was written
  for_each_scenario_field(o, [&](const char* key, auto& field, bool) {
    if (j.contains(key)) read_field(j[key], field, key, where + ": stored scenario");
  });
  return o;
}

void apply_scenario_fields(planner::ScenarioOptions& options, const json& fields, const std::string& where) {
  APLNAV_DEMAND(fields.is_object());
  std::set<std::string> known;
  for_each_scenario_field(options, [&](const char* key, auto& field, bool design) {
    if (!design) return;
    known.insert(key);
    if (fields.contains(key)) read_field(fields[key], field, key, where);
  });
  for (const auto& [key, value] : fields.items()) {
    if (!known.count(key)) throw InputError(where + ": '" + key + "' is not a field of a condition's scenario");
  }
}

std::string scenario_change(const std::string& stored, const std::string& given, std::string* changed_key) {
  json a = json::parse(stored, nullptr, false);
  json b = json::parse(given, nullptr, false);
  // a field one record lacks (added after it was written) has its default there
  if (a.is_object() && b.is_object()) {
    const json defaults = record_json(planner::ScenarioOptions{});
    for (const auto& [key, value] : defaults.items()) {
      if (!a.contains(key)) a[key] = value;
      if (!b.contains(key)) b[key] = value;
    }
  }
  if (a == b) return "";
  // the first field of the list that differs (a record of another version: the whole records)
  std::string out;
  planner::ScenarioOptions keys;
  for_each_scenario_field(keys, [&](const char* key, const auto&, bool) {
    if (!out.empty() || !a.is_object() || !b.is_object()) return;
    const json va = a.contains(key) ? a[key] : json(nullptr);
    const json vb = b.contains(key) ? b[key] : json(nullptr);
    if (va == vb) return;
    out = std::string(key) + " " + shown(va) + " (stored) and " + shown(vb) + " (given)";
    if (changed_key) *changed_key = key;
  });
  return out.empty() ? "the scenario " + stored + " (stored) and " + given + " (given)" : out;
}

// --- the lookup

StudyScenarios::StudyScenarios(planner::Scenario scenario) { scenarios_.push_back(std::move(scenario)); }

StudyScenarios StudyScenarios::build(const std::vector<ConditionScenario>& conditions) {
  if (conditions.empty()) throw InputError("a study needs at least one condition to build a scenario for");
  StudyScenarios out;
  std::map<std::string, int> by_record;
  for (const ConditionScenario& c : conditions) {
    planner::ScenarioOptions o = c.options;
    o.rules_path = "none";
    o.rules_yaml.reset();
    const std::string record = scenario_record(o);
    auto it = by_record.find(record);
    if (it == by_record.end()) {
      try {
        out.scenarios_.push_back(planner::Scenario::load(o));
      } catch (const InputError& e) {
        throw InputError(c.where + ": condition '" + c.condition + "': " + e.what());
      }
      it = by_record.emplace(record, out.size() - 1).first;
    }
    out.index_[c.condition] = it->second;
  }
  return out;
}

int StudyScenarios::index_of(const std::string& condition) const {
  if (index_.empty()) return 0;
  const auto it = index_.find(condition.empty() ? "default" : condition);
  if (it == index_.end()) {
    throw InputError("condition '" + (condition.empty() ? std::string("default") : condition) +
                     "' has no scenario in this study");
  }
  return it->second;
}

bool StudyScenarios::has(const std::string& condition) const {
  return index_.empty() || index_.count(condition.empty() ? "default" : condition) > 0;
}

ConditionWorlds StudyScenarios::worlds() const {
  // each world once, by the file it was loaded from (two lattices on one map draw one map)
  std::vector<const World*> worlds;
  std::vector<int> world_of_scenario;
  for (const planner::Scenario& s : scenarios_) {
    int k = 0;
    while (k < static_cast<int>(worlds.size()) &&
           (worlds[static_cast<std::size_t>(k)]->source_file() != s.world().source_file() ||
            worlds[static_cast<std::size_t>(k)]->unknown_is_obstacle != s.world().unknown_is_obstacle)) {
      ++k;
    }
    if (k == static_cast<int>(worlds.size())) worlds.push_back(&s.world());
    world_of_scenario.push_back(k);
  }
  std::map<std::string, int> index;
  for (const auto& [condition, i] : index_) index[condition] = world_of_scenario[static_cast<std::size_t>(i)];
  return ConditionWorlds(std::move(worlds), std::move(index));
}

std::string StudyScenarios::world_names() const {
  const ConditionWorlds distinct = worlds();
  std::string out;
  for (const World* w : distinct.all()) out += (out.empty() ? "" : ", ") + w->name;
  return out;
}

// --- the database

void keep_condition_scenarios(StudyDb& db, const std::vector<ConditionScenario>& conditions) {
  std::map<std::string, int> participants;
  for (const ConditionRecord& c : db.conditions()) participants[c.name] = c.participants;
  StudyDb::Transaction tx(db);
  // every condition checked before any is stored
  for (const ConditionScenario& c : conditions) {
    const auto stored = db.condition_scenario(c.condition);
    if (!stored) continue;
    std::string key;
    const std::string change = scenario_change(*stored, scenario_record(c.options), &key);
    if (change.empty() || participants[c.condition] == 0) continue;
    const auto field = c.field_where.find(key);
    throw InputError(db.path() + ": condition '" + c.condition + "' has " + std::to_string(participants[c.condition]) +
                     " participant(s) who ran on " + change + " (" +
                     (field == c.field_where.end() ? c.where : field->second) +
                     "); a condition's scenario cannot change during a study (serve it with the stored values, or "
                     "give the new scenario a new condition name)");
  }
  for (const ConditionScenario& c : conditions) db.store_condition_scenario(c.condition, scenario_record(c.options));
  tx.commit();
}

std::vector<ConditionScenario> stored_condition_scenarios(StudyDb& db, const planner::ScenarioOptions& fallback,
                                                          bool* used_fallback) {
  std::vector<ConditionScenario> out;
  bool fell_back = false;
  std::set<std::string> names;
  // the conditions participants are in (one without, e.g. of an earlier design, need not load; all of
  // them when none has a participant)
  const std::vector<ConditionRecord> conditions = db.conditions();
  const bool any = std::any_of(conditions.begin(), conditions.end(), [](const auto& c) { return c.participants > 0; });
  for (const ConditionRecord& c : conditions) {
    if (any && c.participants == 0) continue;
    names.insert(c.name);
    if (const auto record = db.condition_scenario(c.name)) {
      out.push_back({c.name, scenario_from_record(*record, db.path() + ": condition '" + c.name + "'"),
                     db.path() + " (stored)"});
    } else {
      out.push_back({c.name, fallback, "--world"});
      fell_back = true;
    }
  }
  // participants of a database from before conditions were kept are in "default"
  for (const ParticipantRecord& p : db.participants()) {
    const std::string name = p.condition.empty() ? "default" : p.condition;
    if (names.insert(name).second) {
      out.push_back({name, fallback, "--world"});
      fell_back = true;
    }
  }
  if (out.empty()) {
    out.push_back({"default", fallback, "--world"});
    fell_back = true;
  }
  if (used_fallback) *used_fallback = fell_back;
  return out;
}

}  // namespace aplnav::study
