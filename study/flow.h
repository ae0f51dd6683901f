// The study's phases as a state machine, its questionnaires, System Usability Scale scoring and the
// rules a participant draws, checked and written in the planner's rules.yaml format. No HTTP here:
// the server (study/server.h) and the tests use it directly.
//
// Phases (paper sections 4.2.1-4.2.2; the teleoperation phase is the desktop `aplnav teleop`):
//   consent (implied by registering) -> trust -> specification -> specification_assessment
//   -> interaction (up to the iteration budget) -> interaction_assessment -> sus -> done
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "worlds/rules.h"
#include "worlds/world.h"

namespace aplnav::study {

enum class Phase {
  kTrust,                  // trust in the robot's capabilities, before specifying
  kSpecification,          // drawing rules
  kSpecificationAssessment,
  kInteraction,            // choosing between two paths
  kInteractionAssessment,
  kSus,                    // System Usability Scale
  kDone,
};

const char* to_string(Phase phase);
// @throws InputError for an unknown name (a corrupt database).
Phase phase_from_string(const std::string& name);
// The phase after `phase` (kDone stays kDone).
Phase next_phase(Phase phase);

// One questionnaire item: a key, its question and an integer scale [min, max] with labelled ends.
struct QuestionItem {
  std::string key;
  std::string text;
  int min = 1;
  int max = 10;
  std::string min_label;
  std::string max_label;
};

struct Questionnaire {
  std::string name;   // "trust", "specification_assessment", "interaction_assessment", "sus"
  std::string title;
  std::vector<QuestionItem> items;
};

// The questionnaire answered in a phase, or nullopt for phases without one.
std::optional<Questionnaire> questionnaire_for(Phase phase);
// All questionnaires, in study order.
std::vector<Questionnaire> all_questionnaires();
// All questionnaires as the page shows them (JSON).
nlohmann::json questionnaires_json();

// Reads the answers to questionnaire `q` from {"answers": {"<key>": value, ...}}: every item present,
// an integer within its scale, no other keys. Returns (key, value) in item order.
// @throws InputError naming the item and its scale.
std::vector<std::pair<std::string, int>> read_questionnaire_answers(const Questionnaire& q,
                                                                    const nlohmann::json& body);

// System Usability Scale (Brooke 1996): ten items answered 1..5; odd items contribute (answer - 1),
// even items (5 - answer); the sum times 2.5 gives 0..100.
// @throws InputError if there are not ten answers or one lies outside 1..5.
double sus_score(const std::vector<int>& answers);

// The acceptability scale of both paths in each iteration (1 = not acceptable .. 5 = fully acceptable).
inline constexpr int kRatingMin = 1;
inline constexpr int kRatingMax = 5;
// A free-text reason is asked in every third iteration (3, 6, 9, ...).
inline bool reason_asked(int iteration) { return iteration > 0 && iteration % 3 == 0; }
// Longest reason kept [characters].
inline constexpr std::size_t kReasonMaxChars = 2000;

// True if `v` is an integer (signed or unsigned JSON) within [min, max]; an unsigned value beyond
// long long's range is not.
bool integer_within(const nlohmann::json& v, long long min, long long max);

// The first control character of `text` (a byte below 0x20 other than tab, line feed and carriage
// return, or 0x7f), or nullopt.
std::optional<int> control_character(const std::string& text);

// The slowest speed limit a participant may draw, as a share of full speed: the one limit of
// worlds/rules.h, which a rules.yaml meets too.
using aplnav::kSpeedFactorMin;

// Limits on what a participant may draw.
inline constexpr std::size_t kMaxRules = 100;
inline constexpr std::size_t kMaxPolygonPoints = 64;

// Longest rule id the page may send [characters].
inline constexpr std::size_t kMaxRuleIdChars = 40;

// A rule set the page sent, checked: the rules as the planner reads them, their canonical JSON
// {"rules": [{"id", "type", "polygon", "direction" (roads), "factor" (speed limits)}]} (only the known
// fields, numbers as given) and their rules.yaml text (worlds/rules.h), which is what is stored.
struct CheckedRules {
  RuleSet rules;
  nlohmann::json json;
  std::string yaml;
};

// Checks {"rules": [{"id", "type", "polygon": [[x, y], ...], "direction": [[x, y], [x, y]] (roads),
// "factor": f (speed limits, optional)}]} against the world. The page's own limits are checked here
// (at most kMaxRules rules of kMaxPolygonPoints corners, ids of at most kMaxRuleIdChars characters,
// roads by two points, every point of a polygon or direction on the map, speed factors of at least
// kSpeedFactorMin, no fields but these); what makes a rule valid (ids, types, simple polygons,
// directions, factors) and its polygon lying on the map is checked by worlds/rules.h, as for a
// rules.yaml.
// @throws InputError naming the rule (by index and id) and what is wrong.
CheckedRules check_rules(const nlohmann::json& body, const World& world);

}  // namespace aplnav::study
