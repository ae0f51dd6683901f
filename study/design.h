// A study's between-subject design (`aplnav serve --design design.yaml`): the conditions a participant
// can be in (query policy, learner model, |L'|, iteration budget and how the session seed is chosen)
// and how arriving participants are assigned to them. Without a design file the server runs one
// condition, "default", made from its flags. No HTTP here.
//
// design.yaml:
//   conditions:                 # one or more, names unique
//     - name: paper             # 1 to 32 letters, digits, '_' or '-'
//       policy: minvertex       # a query policy (aplnav learn --policy), default minvertex
//       learner: feasible       # feasible (the paper's) or bayes, default feasible
//       sample: 5               # |L'| of Algorithm 3, a positive number or all, default 5
//       iterations: 20          # the query budget, 1..20, default 20
//       seed: participant       # participant (default) | condition | a number, see SeedRule
//       # the condition's scenario (study/scenarios.h), each field unset: `aplnav serve`'s flag
//       world: ../site           # world folder, world.yaml or map.yaml (--world), relative to this file
//       lattice: 0.5            # lattice step [m] (--lattice)
//       radius: 0.25            # clearance kept from obstacles [m] (--radius)
//       v_max: 0.8              # full speed [m/s] (--v-max)
//       connectivity: 16        # 8 or 16 (--connectivity)
//       eps: 0.01               # in (0, 1) (--eps)
//       snap_tolerance: 1.5     # how far a task endpoint may lie from its vertex [m], 0 = two
//                               # lattice steps (--snap-tolerance)
//       robot: robot.urdf       # a URDF whose footprint and top speed give radius and v_max when
//                               # neither is set here nor by a flag (--robot), relative to this file
//     - name: random
//       policy: random
//   assignment: balanced        # balanced (default) | latin_square | table
//   table:                      # with assignment: table only: participant id -> condition
//     P001: paper
//     P002: random
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aplnav::study {

// How a participant's learning session seed is chosen.
enum class SeedRule {
  kParticipant,  // from the study seed and the participant id (each participant their own tasks)
  kCondition,    // from the study seed and the condition name (every participant of it the same)
  kFixed,        // the number given (every participant of the condition the same)
};

struct StudyCondition {
  std::string name = "default";
  std::string policy = "minvertex";
  std::string learner = "feasible";
  int sample = 5;       // |L'|; 0 for all tasks
  int iterations = 20;  // 1..20
  SeedRule seed_rule = SeedRule::kParticipant;
  std::uint64_t fixed_seed = 0;  // with kFixed
  // The condition's own scenario fields as the design file gives them: an object of some of the
  // design keys of study/scenarios.h for_each_scenario_field (world absolute); the others come from
  // `aplnav serve`'s flags.
  nlohmann::json scenario = nlohmann::json::object();
  std::string robot;  // the condition's URDF (absolute), "" for serve's --robot
  std::string where;  // "design.yaml:LINE" of the condition, "" for a condition of flags
  std::map<std::string, std::string> field_where;  // file:line of each field set (scenario keys, "robot")

  // What a condition is, as the database keeps it: a condition's settings may not change while
  // participants are in it (their sessions are rebuilt with them). Its scenario is kept apart
  // (study/scenarios.h), resolved against the server's flags.
  std::string settings_json() const;
};

enum class AssignmentRule {
  // arrivals in blocks of one participant per condition, each block in an order drawn from the study
  // seed: the counts never differ by more than one, and the next condition cannot be guessed
  kBalanced,
  // arrivals in blocks of one participant per condition, block b in the order of row b mod k of the
  // cyclic Latin square (condition (b + i) mod k at place i): every condition is at every place of a
  // block equally often
  kLatinSquare,
  // each participant id's condition from the design's table; ids it does not list cannot register
  kTable,
};

struct StudyDesign {
  std::vector<StudyCondition> conditions;  // at least one
  AssignmentRule assignment = AssignmentRule::kBalanced;
  std::map<std::string, std::string> table;  // normalised participant id -> condition name (kTable)
  bool show_sus_score = false;  // the done page shows the participant their own SUS score
  std::string source;                        // the design file ("" for flags), for messages

  // The condition of that name, or nullptr.
  const StudyCondition* find(const std::string& name) const;
  // The condition of the participant who arrives `arrival`-th (0-based, in order of registration,
  // withdrawn participants counted) with the normalised id `code`; nullptr when the table does not
  // list the id.
  const StudyCondition* assign(std::int64_t arrival, const std::string& code, std::uint64_t study_seed) const;
};

// A design of one condition.
StudyDesign single_condition_design(StudyCondition condition);

// Reads and checks a design file (conditions' policies and learners as `aplnav learn` checks them).
// @throws InputError naming file:line and the field for a malformed file, an unknown field, a
//   repeated or malformed name, a policy or learner that does not exist or fit, a value out of range,
//   or a table naming an unknown condition.
StudyDesign load_design(const std::string& path);

// The learning session seed of a participant in `condition`: fits SQLite's signed integers.
std::uint64_t session_seed(const StudyCondition& condition, std::uint64_t study_seed, const std::string& code);

std::string to_string(AssignmentRule rule);

}  // namespace aplnav::study
