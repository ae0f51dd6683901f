// The context of a session log (see session_context.h).
#include "learning/session_context.h"

#include "worlds/errors.h"

namespace aplnav::learning {

using nlohmann::json;

SessionContext SessionContext::of(const planner::Scenario& scenario, bool global_metrics) {
  SessionContext c;
  c.world = scenario.world_path();
  c.world_name = scenario.world().name;
  c.rules = scenario.rules_path();
  c.rules_yaml = scenario.rules_yaml();
  c.lattice = scenario.lattice();
  c.eps = scenario.eps();
  c.global_metrics = global_metrics;
  return c;
}

json SessionContext::to_json() const {
  json j = {{"world", world},
            {"world_name", world_name},
            {"rules", rules},
            {"rules_yaml", rules_yaml},
            {"lattice", {{"spacing_m", lattice.spacing_m},
                         {"robot_radius_m", lattice.robot_radius_m},
                         {"v_max_mps", lattice.v_max_mps},
                         {"connectivity", lattice.connectivity}}},
            {"eps", eps},
            {"global_metrics", global_metrics}};
  // a snap tolerance other than the default (two lattice steps) is recorded, so that the log rebuilds
  if (lattice.snap_tolerance_m > 0.0) j["lattice"]["snap_tolerance_m"] = lattice.snap_tolerance_m;
  if (study_participant && study_seed) j["study"] = {{"participant", *study_participant}, {"seed", *study_seed}};
  if (participant_id && condition) j["participant"] = {{"id", *participant_id}, {"condition", *condition}};
  return j;
}

SessionContext SessionContext::from_json(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("world") || !j.contains("rules_yaml") || !j.contains("lattice")) {
    throw InputError(where + ": the header's context lacks world, rules_yaml or lattice; it was not written by "
                     "aplnav learn or aplnav study");
  }
  auto text = [&](const char* key, const std::string& fallback) {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_string()) throw InputError(where + ": context." + key + " is not text");
    return j[key].get<std::string>();
  };
  auto number = [&](const json& parent, const char* key, const std::string& name) {
    if (!parent.contains(key) || !parent[key].is_number()) {
      throw InputError(where + ": context." + name + " is missing or not a number");
    }
    return parent[key].get<double>();
  };
  SessionContext c;
  c.world = text("world", "");
  c.world_name = text("world_name", "");
  c.rules = text("rules", "rules");
  c.rules_yaml = text("rules_yaml", "");
  const json& l = j["lattice"];
  if (!l.is_object()) throw InputError(where + ": context.lattice is not an object");
  c.lattice.spacing_m = number(l, "spacing_m", "lattice.spacing_m");
  c.lattice.robot_radius_m = number(l, "robot_radius_m", "lattice.robot_radius_m");
  c.lattice.v_max_mps = number(l, "v_max_mps", "lattice.v_max_mps");
  if (!l.contains("connectivity") || !l["connectivity"].is_number_integer()) {
    throw InputError(where + ": context.lattice.connectivity is missing or not an integer");
  }
  c.lattice.connectivity = l["connectivity"].get<int>();
  if (l.contains("snap_tolerance_m")) c.lattice.snap_tolerance_m = number(l, "snap_tolerance_m", "lattice.snap_tolerance_m");
  if (j.contains("eps")) c.eps = number(j, "eps", "eps");
  if (j.contains("global_metrics")) {
    if (!j["global_metrics"].is_boolean()) throw InputError(where + ": context.global_metrics is not true or false");
    c.global_metrics = j["global_metrics"].get<bool>();
  }
  if (j.contains("study")) {
    const json& s = j["study"];
    if (!s.is_object() || !s.contains("participant") || !s["participant"].is_number_integer() ||
        !s.contains("seed") || !s["seed"].is_number_unsigned()) {
      throw InputError(where + ": context.study must be {\"participant\": N, \"seed\": S}");
    }
    c.study_participant = s["participant"].get<int>();
    c.study_seed = s["seed"].get<std::uint64_t>();
  }
  if (j.contains("participant")) {
    const json& p = j["participant"];
    if (!p.is_object() || !p.contains("id") || !p["id"].is_string() || !p.contains("condition") ||
        !p["condition"].is_string()) {
      throw InputError(where + ": context.participant must be {\"id\": \"P001\", \"condition\": \"NAME\"}");
    }
    c.participant_id = p["id"].get<std::string>();
    c.condition = p["condition"].get<std::string>();
  }
  return c;
}

planner::ScenarioOptions SessionContext::scenario_options() const {
  planner::ScenarioOptions o;
  o.world = world;
  o.rules_path = rules;
  o.rules_yaml = rules_yaml;
  o.lattice = lattice;
  o.eps = eps;
  return o;
}

}  // namespace aplnav::learning
