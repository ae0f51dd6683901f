// The session log: JSON Lines, one record per event, each written and flushed before the session goes
// on, so a crash loses nothing; and running a session with it, including resuming an interrupted log.
//
// Records ("type"):
//   session  the header: format, policy, k, i_max, iterations, sample, seed, constraints (id, rule,
//            kind, lower, upper), tasks, user (kind, hidden weights, beta, seed) and the caller's
//            context (world, rules file and text, lattice options); task_choice only when Algorithm 3
//            chooses between tasks by another rule than the paper's (MaxTimeSaving; a scoring policy's
//            own maxscore is named); learner only for the bayes learner (learning/learner.h:
//            learner_json); candidates only when not the default
//   query    iteration, task, L' evaluated, time saving, and both paths (time_s, cost under w^0,
//            phi per constraint, violated rules and constraints, edges, vertices, hash), the
//            alternative's weight, the policy's stats (the scoring policies' scored, near_ties and
//            exact_ties too); with the bayes learner the prediction (p_alternative, volume,
//            info_gain_bits, near_tie, exact_tie)
//   answer   iteration, task, choice (best | alternative), accepted, inconsistent, the half-space; with
//            the bayes learner the posterior update (ess, ess_min, stages, unique, steps, evaluations,
//            stuck, spread)
//   final    iterations, converged, accepted, inconsistent answers (and their iterations), alpha_all,
//            alpha_tasks, w_final, metrics of the initial and final specifications, and for simulated
//            users an evaluation against the hidden weights ("hidden": hidden-cost excess of the
//            initial, no-learning and final specifications under the user's own cost against its own
//            best paths; w* in the final F for the linear users; for the others also how the
//            reference was found and how many hidden weights lie outside the learner's bounds); with
//            the bayes learner the posterior (final_rule, mean, sd, spread, answers, and for argmax
//            best_sample and answers_kept)
// Keys are sorted and numbers printed to round-trip, so the same session gives the same bytes. Nothing
// time-of-day or machine dependent is logged.
//
// Resuming: the log's records are replayed: each logged query is recomputed and must match (task and
// both paths), each logged answer is applied (a simulated user is asked again and must agree, which
// keeps a noisy user's generator in step), then the session continues live, appending. A last line cut
// off by a crash is dropped. Truncating a complete log after any record and resuming it reproduces the
// complete log byte for byte.
#pragma once

#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "learning/diagnostics.h"
#include "learning/problem.h"
#include "learning/session.h"
#include "learning/session_context.h"
#include "learning/users.h"
#include "planner/scenario.h"
#include "planner/weights.h"

namespace aplnav::learning {

inline constexpr const char* kLogFormat = "aplnav-session/1";

// Appends records to a JSON Lines file, flushing each (and fsync-ing it if `sync`).
class LogWriter {
 public:
  // @throws InputError if the file cannot be opened for appending.
  LogWriter(const std::string& path, bool sync);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  // @throws InputError if the write fails.
  void write(const nlohmann::json& record);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  bool sync_ = false;
};

// The complete records of a log. A last line without its newline (cut off by a crash) is dropped and,
// if `repair`, cut from the file.
// @throws InputError naming file:line for an unreadable file or a complete line that is not a JSON
//   object with a "type".
std::vector<nlohmann::json> read_log(const std::string& path, bool repair);

// The first record of a log, checked to be a session header of this format.
// @throws InputError as read_log, or if the first record is not a header.
nlohmann::json read_log_header(const std::string& path);

// The metrics of a specification as a JSON object, and back.
nlohmann::json metrics_json(const SpecMetrics& m);

// The metrics of a session's three specifications, measured already by the caller on the same
// problem (a study export reads them from the server's measured record).
struct KnownMetrics {
  SpecMetrics initial;
  SpecMetrics no_learning;
  SpecMetrics final_spec;
  // the no-learning weights (the final rule with zero answers) when known; else computed (a session
  // of its own)
  std::optional<planner::Weights> w_no_learning;
};

// A real participant of the study interface, who answered in the browser (user kind "participant").
// Their log is written by `aplnav study export` with every answer from the study database; a person
// is never asked again when the log is replayed (as for the terminal user, each logged answer is
// applied), and a session that the log does not finish cannot be continued outside the study
// interface, so choose() here refuses.
class StudyParticipantUser : public User {
 public:
  static constexpr const char* kName = "participant";
  // `log_path` names the log in the message of choose().
  explicit StudyParticipantUser(std::string log_path = "") : log_path_(std::move(log_path)) {}
  // @throws InputError naming the log: it holds no more answers of the participant.
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return false; }
  nlohmann::json describe() const override { return {{"kind", kName}}; }

 private:
  std::string log_path_;
};

// How a session is run.
struct RunOptions {
  std::string log_path;     // "" for no log
  bool resume = false;      // continue the log at log_path instead of starting it
  bool sync = false;        // fsync every record (for people; simulated sessions only flush)
  bool metrics = true;      // compute the metrics of the initial and final specifications
  // with `metrics`: these instead of computing them (the same values a resume recomputes and checks)
  std::optional<KnownMetrics> known_metrics;
  std::function<void(const Query&)> on_query;  // called before the user is asked (e.g. to render)
};

// What a session came to.
struct SessionReport {
  int iterations = 0;
  bool converged = false;
  int accepted = 0;
  int inconsistent = 0;
  std::vector<int> inconsistent_iterations;
  double alpha_all = 0.0;
  double alpha_tasks = 0.0;
  int tasks_asked = 0;
  planner::Weights w_final;
  // the baselines: the final rule applied with zero answers (what the paper's rule gives on its own,
  // without learning), and for simulated users with hidden weights the w*-optimal specification
  planner::Weights w_no_learning;
  SpecMetrics initial;
  SpecMetrics no_learning;
  SpecMetrics final_spec;
  bool has_w_star_metrics = false;
  SpecMetrics w_star;
  // against the hidden weights (simulated users only): mean over tasks of the relative excess hidden
  // cost C*(P) / C*(P*) - 1 of the initial and final specifications' paths over the user's own best
  // paths P* (user_cost_excess and user_best_paths of learning/users.h), C* the user's own cost
  bool has_hidden = false;
  double hidden_excess_initial = 0.0;
  double hidden_excess_no_learning = 0.0;
  double hidden_excess_final = 0.0;
  bool hidden_in_final_space = false;  // w* in F at the end (linear users only; false for the others)
  bool hidden_reference_exact = true;  // P* optimal (sim, noisy), else the best of candidates
  int hidden_outside_bounds = 0;       // hidden weights outside the learner's bounds
  nlohmann::json final_record;         // the final record as logged
  std::vector<Diagnostics> diagnostics;  // after each answer, when SessionOptions::diagnostics is on
};

// Runs a session to its end (budget or convergence) with `user`, logging as described above.
// `context` goes into the header as is. With options.resume, the log at options.log_path must start
// with the header this call would write (same options, constraints, tasks, user and context).
// @throws InputError if a resumed log does not fit (names the line and what differs).
SessionReport run_session(const Problem& problem, const SessionOptions& options, User& user,
                          const nlohmann::json& context, const RunOptions& run);

// The header record run_session writes for these inputs.
nlohmann::json session_header(const Problem& problem, const SessionOptions& options, const User& user,
                              const nlohmann::json& context);

// Session options as recorded in a header.
// @throws InputError naming the field if the header lacks one or has a wrong type.
SessionOptions options_from_header(const nlohmann::json& header);

// A session log read back: the one reader of what a log says about its session (the header's
// options, user, constraints and context) and of how it ended. Every command that takes a finished
// session (`--session LOG`) and `aplnav learn --resume` read logs through it.
struct SessionLog {
  std::string path;
  std::vector<nlohmann::json> records;  // complete records, the header first
  SessionOptions options;               // policy, k, i_max, iterations, sample, seed, task choice, learner
  nlohmann::json user;                  // the user's describe() record: kind, hidden weights, beta, seed
  std::vector<std::string> constraint_ids;
  std::vector<std::string> tasks;
  SessionContext context;               // world, rules, lattice, eps, study

  const nlohmann::json& header() const { return records.front(); }
  // The final record, or nullptr while the session has not finished.
  const nlohmann::json* final_record() const;
  // The number of query records.
  int queries() const;
  // The query record of `iteration` (1-based, as sessions print it) and its line number (1-based).
  // @throws InputError naming the range of queries the log has.
  std::pair<const nlohmann::json*, std::size_t> query(int iteration) const;
};

// Reads a log written by `aplnav learn` or `aplnav study`. A last line cut off by a crash is dropped.
// @throws InputError naming the file (and line) for an unreadable log, a first record that is not a
//   session header of this format, or a header whose options, constraints or context are malformed.
SessionLog read_session_log(const std::string& path);
// The same from a log's text; `path` names it in messages.
SessionLog parse_session_log(const std::string& text, const std::string& path);

// What rebuilds the session's scenario: its context's world, rules text, lattice and eps, the rules
// named "<log> (rules of the session)" in messages.
planner::ScenarioOptions session_scenario_options(const SessionLog& log);

// The scenario the session ran on, rebuilt; `options` as session_scenario_options() gives them,
// possibly changed (e.g. a robot's clearance).
// @throws InputError as planner::Scenario::load, or if its constraints are not the ones the header
//   lists (the world or rules changed since the session).
planner::Scenario session_scenario(const SessionLog& log, const planner::ScenarioOptions& options);
planner::Scenario session_scenario(const SessionLog& log);

// What a finished session came to, read from its final record and its diagnostics records instead of
// being recomputed (a comparison resumed after its sessions ended).
// @throws InputError naming the log if it has no final record or the record lacks a field.
SessionReport report_from_log(const SessionLog& log);

// w_final = argmax 1.w over the final F (section 4.2.3) of a finished session, as weights of
// `scenario`'s constraints: matched by constraint id, each within its bounds on that scenario's graph.
// @throws InputError naming the log if the session has not finished (resume it first), if an id of
//   the scenario is not the log's, or if a weight lies outside its bounds there.
planner::Weights final_weights(const SessionLog& log, const planner::Scenario& scenario);

}  // namespace aplnav::learning
