// Setting up and running one session (see learn.h).
#include "learning/learn.h"

#include <algorithm>
#include <filesystem>

#include "learning/name_list.h"
#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace fs = std::filesystem;

namespace {

// The scenario, its baseline and the learner's problem on it.
void build_problem(PreparedSession& s, bool global_metrics) {
  planner::MetricsOptions mo;
  mo.threads = s.options.jobs;
  mo.global = global_metrics;
  s.baseline = planner::compute_baseline(s.scenario.graph(), mo);
  s.problem = std::make_unique<PlannerProblem>(s.scenario, s.baseline, mo);
}

}  // namespace

PreparedSession prepare_session(const LearnRequest& r, std::istream& in, std::ostream& out) {
  std::vector<std::string> users = simulated_user_names();
  users.emplace_back(TerminalUser::kName);
  if (std::find(users.begin(), users.end(), r.user) == users.end()) {
    throw InputError("--user " + r.user + ": expected " + name_list(users));
  }
  checked_policy_name(r.options.policy.name);
  if (r.log_path.empty()) throw InputError("aplnav learn: --log FILE is required (or --resume LOG)");
  if (r.options.jobs < 1) throw InputError("--jobs " + std::to_string(r.options.jobs) + ": give at least 1 thread");

  // the scenario, its world absolute so that --resume works from any folder
  planner::ScenarioOptions so = r.scenario;
  so.world = fs::absolute(so.world.empty() ? default_world_dir() : so.world).lexically_normal().string();
  PreparedSession s{planner::Scenario::load(so), {}, nullptr, r.options, nullptr, {}, r.log_path, false};
  if (s.scenario.rules_path().empty()) {
    throw InputError(r.scenario.rules_path == "none"
                         ? "aplnav learn: --rules none leaves nothing to learn: learning revises a rule set; give --rules FILE"
                         : "aplnav learn: --rules FILE is required: the world has no rules.yaml");
  }
  // a session asks about tasks; without any it would end at once and log the initial rules as learned
  if (s.scenario.world().tasks.empty()) {
    throw InputError("aplnav learn: world '" + s.scenario.world().name + "' (" + s.scenario.world().source_file() +
                     ") has no tasks, so there is nothing to ask about; mark two or more areas 'endpoint: true' or "
                     "list tasks: [[from, to], ...] in its world.yaml");
  }
  build_problem(s, r.global_metrics);
  s.context = SessionContext::of(s.scenario, r.global_metrics).to_json();

  // the user; a simulated one's hidden weights from a file or drawn as for study participants
  if (r.user == TerminalUser::kName) {
    s.user = std::make_unique<TerminalUser>(in, out);
  } else {
    const planner::Weights w_star =
        r.hidden.empty() ? draw_simulated_user_weights(r.user, s.problem->constraints(), 1.0, derive_seed(r.options.seed, 2))
                         : s.scenario.weights(r.hidden);
    SimulatedUserParams params = r.user_params;
    params.beta = r.beta;
    s.user = make_simulated_user(r.user, w_star, params, derive_seed(r.options.seed, 4));
  }
  return s;
}

PreparedSession prepare_resumed_session(const std::string& log_path, int jobs, std::istream& in, std::ostream& out) {
  if (jobs < 1) throw InputError("--jobs " + std::to_string(jobs) + ": give at least 1 thread");
  const SessionLog log = read_session_log(log_path);
  SessionOptions options = log.options;
  options.jobs = jobs;
  // the log's rules by the name it gives them, so that the rebuilt header is the logged one
  planner::ScenarioOptions so = log.context.scenario_options();
  PreparedSession s{session_scenario(log, so), {}, nullptr, options, nullptr,
                    log.header().value("context", nlohmann::json::object()), log_path, true};
  build_problem(s, log.context.global_metrics);
  const std::string kind = log.user.value("kind", "");
  if (kind == TerminalUser::kName) s.user = std::make_unique<TerminalUser>(in, out);
  else if (kind == StudyParticipantUser::kName) s.user = std::make_unique<StudyParticipantUser>(log_path);
  else s.user = user_from_json(log.user, s.problem->dim());
  return s;
}

SessionReport run_prepared_session(const PreparedSession& s, User& user, RunOptions run) {
  run.log_path = s.log_path;
  run.resume = s.resume;
  run.sync = run.sync || !user.simulated();
  return run_session(*s.problem, s.options, user, s.context, run);
}

}  // namespace aplnav::learning
