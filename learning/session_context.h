// What a session log records about the problem its session ran on (the header's "context"): the
// world, the rules and their text, the lattice, eps, whether the global time ratio was computed, and
// for the synthetic study the participant. One writer (to_json) and one reader (from_json), so that
// `aplnav learn --resume`, `--session LOG` of every command and the pictures rebuild the same
// planner::Scenario the session had.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/lattice_graph.h"
#include "planner/scenario.h"

namespace aplnav::learning {

struct SessionContext {
  std::string world;          // absolute world path (resumable from any folder)
  std::string world_name;
  std::string rules;          // the rules file, or a label (relative to a study's folder)
  std::string rules_yaml;     // the rules' text
  planner::LatticeOptions lattice;
  double eps = 0.01;
  bool global_metrics = true;
  // the synthetic study's participant (1-based) and the study's seed, when the session is one of its
  std::optional<int> study_participant;
  std::optional<std::uint64_t> study_seed;
  // a real participant of the study interface (`aplnav study export`): their id and condition, written
  // as "participant": {"id", "condition"}; the answers came from that person, not from a simulated user
  std::optional<std::string> participant_id;
  std::optional<std::string> condition;

  // The context of a session on `scenario`.
  static SessionContext of(const planner::Scenario& scenario, bool global_metrics);

  // The header's "context" object.
  nlohmann::json to_json() const;
  // Reads it back.
  // @throws InputError naming `where` (e.g. "session log p01.jsonl:1") for a missing or mistyped field.
  static SessionContext from_json(const nlohmann::json& context, const std::string& where);

  // What rebuilds the session's scenario: its world, the rules text (named by `rules`), lattice, eps.
  planner::ScenarioOptions scenario_options() const;
};

}  // namespace aplnav::learning
