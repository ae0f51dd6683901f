// The scenario of each condition of a study (`aplnav serve`'s scenario flags, and a design file's
// condition's own world, lattice, radius, v_max, connectivity and eps): its record in the study
// database, the check that a condition's scenario does not change while participants are in it, and
// the lookup condition -> planner::Scenario that everything per participant uses (the preview, the
// rule checks, the learning sessions, the query images, the measurer and the export). Conditions with
// equal scenarios share one planner::Scenario (one graph built once). No HTTP here.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/scenario.h"
#include "study/api.h"
#include "study/db.h"

namespace aplnav::study {

// Calls visit(key, field, design) for every field of a study condition's scenario: everything of
// planner::ScenarioOptions but the rules (each participant draws theirs). `key` names the field in the
// database's record, in messages and (when `design` is true) in a design file's condition. The one
// place that lists them: the record, its reading, the change check and the design file's fields all
// go through it. `Options` is planner::ScenarioOptions, const or not.
template <class Options, class Visit>
void for_each_scenario_field(Options& o, Visit&& visit) {
  visit("world", o.world, true);  // "" = the embedded facility; else absolute
  visit("unknown_is_obstacle", o.world_options.unknown_is_obstacle, false);
  visit("lattice", o.lattice.spacing_m, true);
  visit("radius", o.lattice.robot_radius_m, true);
  visit("v_max", o.lattice.v_max_mps, true);
  visit("connectivity", o.lattice.connectivity, true);
  visit("eps", o.eps, true);
  visit("snap_tolerance", o.lattice.snap_tolerance_m, true);  // 0 = two lattice steps
}

// What is wrong with `value` for the field `key` of for_each_scenario_field, e.g. "is -1; give a
// positive lattice step [m], e.g. 0.5", or "" when nothing is (numbers out of range; paths are the
// loader's to check).
std::string scenario_field_problem(const std::string& key, const nlohmann::json& value);

// The record of a condition's scenario: a JSON object of for_each_scenario_field's fields, the world
// absolute and normalised ("" stays the embedded facility), the rules left out.
std::string scenario_record(const planner::ScenarioOptions& options);

// The options of a record (rules "none"); a field the record lacks (one added to
// for_each_scenario_field after the record was written) keeps its default.
// @throws InputError naming `where` and the field for a malformed record.
planner::ScenarioOptions scenario_from_record(const std::string& record, const std::string& where);

// The fields of `fields` (a JSON object of some of for_each_scenario_field's keys, as a design file's
// condition gives them) set in `options`.
// @throws InputError naming `where` and the key for an unknown key or a value of the wrong type.
void apply_scenario_fields(planner::ScenarioOptions& options, const nlohmann::json& fields, const std::string& where);

// "" when the two records are the same scenario (a field one lacks counting as its default); else the
// first field that differs with both values, e.g. "lattice 1 (stored) and 0.5 (given)", and that
// field's key in `key` (may be null).
std::string scenario_change(const std::string& stored, const std::string& given, std::string* key = nullptr);

// A condition's scenario to build: its options and where they come from (the design file's
// file:line of the condition, or "the server's flags"; and where a field comes from when that is
// elsewhere, e.g. "lattice" -> "--lattice"), for messages.
struct ConditionScenario {
  std::string condition;
  planner::ScenarioOptions options;
  std::string where;
  std::map<std::string, std::string> field_where = {};
};

// Condition name -> the scenario its participants run on (without rules). Cheap to copy (the
// scenarios' parts are shared).
class StudyScenarios {
 public:
  // A study whose every condition runs on `scenario`.
  StudyScenarios(planner::Scenario scenario);  // NOLINT: implicit, as every one-scenario caller has one

  // Builds each condition's scenario (rules none); conditions with equal records share one. The first
  // condition's is the default (what the page shows before registration).
  // @throws InputError naming the condition and its `where` for a scenario that does not load;
  //   without conditions.
  static StudyScenarios build(const std::vector<ConditionScenario>& conditions);

  // The scenario of `condition` ("" = "default", a participant's before conditions were kept).
  // @throws InputError for a condition this study does not have (a one-scenario study has them all).
  const planner::Scenario& of(const std::string& condition) const { return at(index_of(condition)); }
  const planner::Scenario& of(const ParticipantRecord& p) const { return of(p.condition); }
  // Its index among the distinct scenarios (for what a caller keeps per scenario, e.g. a baseline).
  // @throws InputError as of().
  int index_of(const std::string& condition) const;
  int size() const { return static_cast<int>(scenarios_.size()); }
  const planner::Scenario& at(int index) const { return scenarios_.at(static_cast<std::size_t>(index)); }
  // The default condition's scenario (index 0).
  const planner::Scenario& default_scenario() const { return scenarios_.front(); }
  // Whether `condition` has a scenario here.
  bool has(const std::string& condition) const;

  // The worlds of the conditions for the API (study/api.h), each world once (by its file).
  ConditionWorlds worlds() const;
  // The distinct worlds' names, in order, joined by ", " (for the export's headlines).
  std::string world_names() const;

 private:
  StudyScenarios() = default;
  std::vector<planner::Scenario> scenarios_;
  std::map<std::string, int> index_;  // empty: every condition on scenarios_[0]
};

// Keeps each condition's scenario record in the database: stored when the condition has none (a new
// condition, or a database from before scenarios were kept), replaced when it has no participant.
// All are checked before any is stored.
// @throws InputError naming the condition, the field and both values when a condition with
//   participants has another scenario stored.
void keep_condition_scenarios(StudyDb& db, const std::vector<ConditionScenario>& conditions);

// The scenarios a study database stores for its conditions, for the export: the stored record of
// each condition with participants (of every condition when none has any), and `fallback` (e.g.
// `aplnav study export --world`) for conditions without one (a database of a server from before
// scenarios were kept) and for participants in no condition. `used_fallback` (may be null) tells
// whether it was needed.
std::vector<ConditionScenario> stored_condition_scenarios(StudyDb& db, const planner::ScenarioOptions& fallback,
                                                          bool* used_fallback = nullptr);

}  // namespace aplnav::study
