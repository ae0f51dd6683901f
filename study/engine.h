// What the study interface needs from the planner, the learner and the renderer, as two small
// interfaces, so that the server (study/server.h) holds no planning or learning code of its own.
// The implementations that use the real planner, learning session and query renderer are in
// study/planner_preview.h and study/learner.h. No HTTP here.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/db.h"
#include "worlds/rules.h"
#include "worlds/world.h"

namespace aplnav::study {

// One query of the interaction phase as the page shows it.
struct PreparedQuery {
  std::string task;  // "from->to"
  // {"task", "from", "to", "alternative": "A"|"B", "paths": {"A": path, "B": path}} where a path is
  // {"time_s", "violated": [rule ids], "points": [[x, y], ...] [m]}
  nlohmann::json info;
  std::vector<std::uint8_t> image_png;  // the rendered query image (PNG)
  // the learning session's records written while selecting this query (stored with the participant)
  std::vector<std::string> session_records;
};

// The learner and the renderer behind the interaction phase. Calls for one participant are serialised
// by the server; calls for different participants may run concurrently.
class InteractionEngine {
 public:
  virtual ~InteractionEngine() = default;
  // The query of iteration answers.size() + 1 for this participant, given their submitted rules
  // (rules.yaml text), the queries shown so far and their answers (one per query), or nullopt when the
  // session is over (converged: no task has a non-equivalent alternative left). Deterministic in
  // (rules, participant seed, answers), so that after a server restart the session is rebuilt from the
  // database and goes on exactly where it was.
  // @throws InputError if the stored rules or answers do not fit (a corrupt database).
  virtual std::optional<PreparedQuery> next_query(const ParticipantRecord& participant,
                                                  const std::string& rules_yaml,
                                                  const std::vector<QueryRecord>& queries,
                                                  const std::vector<AnswerRecord>& answers) = 0;
  // Called once when the participant's interaction phase ends (the budget spent, or next_query gave
  // nullopt), with every query and answer: session records to store with the end of the phase (the
  // learner's: its final state, so that an export need not replay the session). None by default.
  // @throws InputError as next_query.
  virtual std::vector<std::string> finish(const ParticipantRecord& participant, const std::string& rules_yaml,
                                          const std::vector<QueryRecord>& queries,
                                          const std::vector<AnswerRecord>& answers) {
    (void)participant, (void)rules_yaml, (void)queries, (void)answers;
    return {};
  }
};

// Draws a query's image. Implemented on the OSMesa renderer (study/query_renderer.h).
class QueryImageRenderer {
 public:
  virtual ~QueryImageRenderer() = default;
  // Called once on the thread that will render, before the first image (e.g. to make a GL context).
  virtual void prepare() {}
  // The PNG of the query image on `world` (the participant's condition's): both paths (A and B with
  // their points [m], durations and violated rule ids), the start and goal, every rule. Thread-safe.
  virtual std::vector<std::uint8_t> render_png(const World& world, const RuleSet& rules,
                                               const nlohmann::json& query_info, const std::string& subtitle) = 0;
};

// The planner behind the specification phase's preview: the initial-specification path of a few
// tasks for the rules being drawn.
class PreviewEngine {
 public:
  virtual ~PreviewEngine() = default;
  // Task names the page may ask for in the condition (design.h; "" = "default"), and the ones it shows
  // by default.
  // @throws InputError for a condition the engine does not know.
  virtual std::vector<std::string> preview_tasks(const std::string& condition) const = 0;
  // {"tasks": [{"task", "time_s", "base_time_s", "points": [[x, y], ...], "violated": [rule ids],
  //  "roads": [rule ids]}]} for each task asked for (names from preview_tasks(condition)), on the
  // condition's scenario.
  // @throws InputError for rules the planner rejects, an unknown task or condition.
  virtual nlohmann::json preview(const std::string& condition, const std::string& rules_yaml,
                                 const std::vector<std::string>& tasks) = 0;
};

}  // namespace aplnav::study
