// One learning session as `aplnav learn` runs it (paper sections 3.4-3.5, 4.2.3), set up from a request
// or from its own log: the scenario and its metrics baseline, the learner's problem, the user who
// answers (a simulated user with hidden weights w*, or a person at a terminal), the session's options
// and its context. The command prints; this builds and runs.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "learning/planner_problem.h"
#include "learning/session.h"
#include "learning/session_log.h"
#include "learning/users.h"
#include "planner/metrics.h"
#include "planner/scenario.h"

namespace aplnav::learning {

// A new session.
struct LearnRequest {
  planner::ScenarioOptions scenario;  // the world is made absolute, so that the log resumes from any folder
  std::string user;                   // a registered simulated user model (sim, noisy, rule, ...) or terminal
  double beta = 1.0;                  // the noisy models' rationality [1/s]
  SimulatedUserParams user_params;    // the models' other parameters (its beta is replaced by `beta`)
  // w* as a weights file (in the meaning the model reads, learning/users.h); "" = drawn as for study
  // participants from seed (draw_simulated_user_weights with strictness 1)
  std::string hidden;
  SessionOptions options;             // policy, k, i_max, iterations, sample, seed; jobs
  bool global_metrics = true;         // the global time ratio of the initial and final specifications
  std::string log_path;
};

// Everything a session runs on, kept alive together.
struct PreparedSession {
  planner::Scenario scenario;
  planner::MetricsBaseline baseline;
  std::unique_ptr<PlannerProblem> problem;
  SessionOptions options;
  std::unique_ptr<User> user;
  nlohmann::json context;  // the header's context
  std::string log_path;
  bool resume = false;
};

// Sets up a new session; a terminal user reads `in` and writes `out`.
// @throws InputError for bad options, world, rules or hidden weights.
PreparedSession prepare_session(const LearnRequest& request, std::istream& in, std::ostream& out);

// Sets up the session of an interrupted (or finished) log to be resumed: every setting from its header;
// `jobs` threads for Algorithm 3.
// @throws InputError for an unreadable log or a header that does not rebuild.
PreparedSession prepare_resumed_session(const std::string& log_path, int jobs, std::istream& in, std::ostream& out);

// Runs the prepared session to its end with `user` (the prepared one, or one wrapping it), logging.
// @throws InputError as run_session.
SessionReport run_prepared_session(const PreparedSession& session, User& user, RunOptions run = {});

}  // namespace aplnav::learning
