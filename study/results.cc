// Real participants measured as the synthetic study measures simulated ones (study/results.h).
#include "study/results.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "study/flow.h"
#include "learning/feasible_space.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

// What the export needs of a finished session.
struct FinishedSession {
  int answered = 0;
  int accepted = 0;
  int inconsistent = 0;
  double alpha_all = 0.0;
  double alpha_tasks = 0.0;
  planner::Weights w_final;
};

FinishedSession finished(learning::Session& session, int answered) {
  FinishedSession f;
  f.answered = answered;
  f.accepted = session.accepted();
  f.inconsistent = session.inconsistent();
  f.alpha_all = session.alpha_all();
  f.alpha_tasks = session.alpha_tasks();
  f.w_final = session.final_weights();
  return f;
}

// The "final" record (study/learner.h final_record) among a participant's session records that
// belongs to their `answers` answers and `dim` weights, if any.
// @throws InputError naming the participant if such a record is malformed.
std::optional<FinishedSession> stored_final(const std::vector<std::string>& records, std::size_t answers,
                                            int dim, const std::string& participant) {
  for (auto it = records.rbegin(); it != records.rend(); ++it) {
    const json r = json::parse(*it, nullptr, false);
    if (!r.is_object() || r.value("type", "") != "final") continue;
    try {
      FinishedSession f;
      f.answered = r.at("answered");
      if (f.answered != static_cast<int>(answers)) return std::nullopt;  // answers after it: replay
      f.accepted = r.at("accepted");
      f.inconsistent = r.at("inconsistent");
      f.alpha_all = r.at("alpha_all");
      f.alpha_tasks = r.at("alpha_tasks");
      const std::vector<double> w = r.at("w_final");
      if (static_cast<int>(w.size()) != dim) return std::nullopt;  // other rules than the session's: replay
      f.w_final = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
      return f;
    } catch (const std::exception& e) {
      throw InputError("participant " + participant + ": the stored final session record is unreadable (" +
                       e.what() + ")");
    }
  }
  return std::nullopt;
}

// What measuring a finished session gives: its end and the three specifications' metrics.
struct MeasuredSession {
  FinishedSession end;
  planner::Weights w_no_learning;  // empty when read from a record written before it was stored
  int dim = 0;          // constraints of the participant's problem
  bool global = false;  // the global time ratios were computed
  learning::SpecMetrics initial, final_spec, no_learning;
};

json metrics_json(const learning::SpecMetrics& m, bool global) {
  return {{"time_ratio_task", m.time_ratio_task},
          {"time_ratio_global", global ? json(m.time_ratio_global) : json(nullptr)},
          {"entropy_ratio", m.entropy_ratio}};
}

learning::SpecMetrics metrics_from_json(const json& j) {
  learning::SpecMetrics m;
  m.time_ratio_task = j.at("time_ratio_task");
  m.time_ratio_global = j.at("time_ratio_global").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                            : j.at("time_ratio_global").get<double>();
  m.entropy_ratio = j.at("entropy_ratio");
  return m;
}

// The "measured" session record: a MeasuredSession, so that the next export reads it instead of
// measuring again.
std::string measured_record(const MeasuredSession& m) {
  const planner::Weights& w = m.end.w_final;
  return json{{"type", "measured"},
              {"answered", m.end.answered},
              {"accepted", m.end.accepted},
              {"inconsistent", m.end.inconsistent},
              {"alpha_all", m.end.alpha_all},
              {"alpha_tasks", m.end.alpha_tasks},
              {"w_final", std::vector<double>(w.data(), w.data() + w.size())},
              {"w_no_learning", std::vector<double>(m.w_no_learning.data(), m.w_no_learning.data() + m.w_no_learning.size())},
              {"dim", m.dim},
              {"global", m.global},
              {"initial", metrics_json(m.initial, m.global)},
              {"final", metrics_json(m.final_spec, m.global)},
              {"no_learning", metrics_json(m.no_learning, m.global)}}
      .dump();
}

// The last "measured" record of a participant that belongs to their `answers` answers and has the
// global ratios if `global`, if any.
// @throws InputError naming the participant if such a record is malformed.
std::optional<MeasuredSession> stored_measured(const std::vector<std::string>& records, std::size_t answers,
                                               bool global, const std::string& participant) {
  for (auto it = records.rbegin(); it != records.rend(); ++it) {
    const json r = json::parse(*it, nullptr, false);
    if (!r.is_object() || r.value("type", "") != "measured") continue;
    try {
      MeasuredSession m;
      m.end.answered = r.at("answered");
      m.global = r.at("global");
      if (m.end.answered != static_cast<int>(answers) || (global && !m.global)) return std::nullopt;
      m.end.accepted = r.at("accepted");
      m.end.inconsistent = r.at("inconsistent");
      m.end.alpha_all = r.at("alpha_all");
      m.end.alpha_tasks = r.at("alpha_tasks");
      const std::vector<double> w = r.at("w_final");
      m.end.w_final = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
      if (r.contains("w_no_learning")) {
        const std::vector<double> none = r.at("w_no_learning");
        m.w_no_learning = Eigen::Map<const Eigen::VectorXd>(none.data(), static_cast<Eigen::Index>(none.size()));
      }
      m.dim = r.at("dim");
      m.initial = metrics_from_json(r.at("initial"));
      m.final_spec = metrics_from_json(r.at("final"));
      m.no_learning = metrics_from_json(r.at("no_learning"));
      return m;
    } catch (const std::exception& e) {
      throw InputError("participant " + participant + ": the stored measured session record is unreadable (" +
                       e.what() + ")");
    }
  }
  return std::nullopt;
}

// Why a participant's interaction phase is not over, or "" if it is.
std::string unfinished_phase(const ParticipantRecord& p) {
  const Phase phase = phase_from_string(p.phase);
  if (phase == Phase::kTrust || phase == Phase::kSpecification || phase == Phase::kSpecificationAssessment ||
      phase == Phase::kInteraction) {
    return p.code + ": still in the " + p.phase + " phase";
  }
  return "";
}

// Why a participant has no row, or "" if they have one. The session's settings come from its header
// record, which the server stores with the first query: a participant whose learner had nothing to
// ask (rules that give no constraint on the graph) has none, only the final record.
std::string left_out_because(StudyDb& db, const ParticipantRecord& p) {
  if (std::string why = unfinished_phase(p); !why.empty()) return why;
  const auto records = db.session_records(p.id);
  if (!db.submitted_rules(p.id) || records.empty()) return p.code + ": no learning session stored";
  const json first = json::parse(records.front(), nullptr, false);
  if (!first.is_object() || first.value("type", "") != "session") {
    return p.code + ": the learner had no query to ask (no session header stored)";
  }
  return "";
}

// Measures a finished participant's session (the slow part of an export): a session without
// answers gives w^0 and the no-learning baseline (the final rule with zero answers); the end is the
// server's "final" record or, for a database of an older server, the session replayed from the
// answers (checked query by query).
MeasuredSession measure(StudyDb& db, const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                        const planner::MetricsOptions& metrics, const ParticipantRecord& p, int threads) {
  const auto rules = db.submitted_rules(p.id);
  const auto records = db.session_records(p.id);
  APLNAV_DEMAND(rules && !records.empty());
  LearnerSettings settings = settings_from_header(records.front(), p.code);
  settings.jobs = threads;
  const auto answers = db.answers(p.id);
  const planner::Scenario scenario = base.with_rules(rules->rules_yaml, "participant " + p.code + " rules");
  learning::PlannerProblem problem(scenario, baseline, metrics);
  learning::Session fresh(problem, session_options(settings, p.seed));
  MeasuredSession m;
  m.dim = problem.dim();
  m.global = metrics.global;
  m.initial = problem.metrics(fresh.initial_weights());
  m.w_no_learning = fresh.final_weights();
  m.no_learning = problem.metrics(m.w_no_learning);
  if (const auto stored = stored_final(records, answers.size(), problem.dim(), p.code)) {
    m.end = *stored;
  } else {
    auto s = replay_session(base, baseline, settings, p, rules->rules_yaml, db.queries(p.id), answers);
    m.end = finished(*s->session, s->answered);
  }
  m.final_spec = problem.metrics(m.end.w_final);
  return m;
}

}  // namespace

StudyResults study_results(StudyDb& db, const StudyScenarios& scenarios, const StudyResultsOptions& options) {
  StudyResults out;
  planner::MetricsOptions metrics;
  metrics.global = options.global_metrics;
  metrics.threads = options.threads;
  // the baselines of the metrics (per scenario), made when a participant's session has to be measured
  std::vector<std::optional<planner::MetricsBaseline>> baselines(static_cast<std::size_t>(scenarios.size()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int index = 0;
  for (const ParticipantRecord& p : db.participants()) {
    ++index;
    // the participant's condition's scenario
    const int k = scenarios.index_of(p.condition);
    const planner::Scenario& base = scenarios.at(k);
    const World& world = base.world();
    std::optional<planner::MetricsBaseline>& baseline = baselines[static_cast<std::size_t>(k)];
    // a finished participant of another world: the wrong --world (for a database that stores no scenario)
    if (unfinished_phase(p).empty() && p.world != world.name) {
      throw InputError("participant " + p.code + " worked on world '" + p.world + "', not '" + world.name +
                       "' (condition '" + (p.condition.empty() ? std::string("default") : p.condition) +
                       "'); give --world the world the study ran on");
    }
    if (const std::string why = left_out_because(db, p); !why.empty()) {
      out.left_out.push_back(why);
      continue;
    }

    // the session measured: as stored by an earlier export or the server's background, or now
    const auto records = db.session_records(p.id);
    const LearnerSettings settings = settings_from_header(records.front(), p.code);
    const auto queries = db.queries(p.id);
    APLNAV_DEMAND(!queries.empty() || db.answers(p.id).empty());
    const auto rules = db.submitted_rules(p.id);
    std::optional<MeasuredSession> stored =
        stored_measured(records, db.answers(p.id).size(), options.global_metrics, p.code);
    if (!stored) {
      if (!baseline) baseline = planner::compute_baseline(base.graph(), metrics);
      stored = measure(db, base, *baseline, metrics, p, options.threads);
    }
    const MeasuredSession& m = *stored;
    const FinishedSession& end = m.end;
    const learning::SpecMetrics& initial = m.initial;
    const learning::SpecMetrics& final_spec = m.final_spec;
    const learning::SpecMetrics& no_learning = m.no_learning;
    const RuleSet participant_rules = parse_rules(rules->rules_yaml, "participant " + p.code + " rules");

    learning::ParticipantRow row;
    row.participant = index;
    row.seed = p.seed;
    for (const Rule& r : participant_rules.rules) {
      ++row.n_rules;
      row.n_one_way += r.type == RuleType::kOneWayRoad;
      row.n_two_way += r.type == RuleType::kTwoWayRoad;
      row.n_avoid += r.type == RuleType::kAvoid;
      row.n_speed += r.type == RuleType::kSpeedLimit;
    }
    row.n_roads = row.n_one_way + row.n_two_way;
    row.n_constraints = m.dim;
    row.strictness = nan;  // a simulated participant's parameter
    row.iterations = end.answered;
    // converged: the learner had nothing left to ask before the budget was spent
    row.converged = end.answered < settings.iterations;
    row.accepted = end.accepted;
    row.alpha_all = end.alpha_all;
    row.alpha_tasks = end.alpha_tasks;
    std::set<std::string> tasks;
    for (const QueryRecord& q : queries) tasks.insert(q.task);
    row.tasks_asked = static_cast<int>(tasks.size());
    row.time_ratio_task_initial = initial.time_ratio_task;
    row.time_ratio_task_final = final_spec.time_ratio_task;
    row.time_ratio_global_initial = options.global_metrics ? initial.time_ratio_global : nan;
    row.time_ratio_global_final = options.global_metrics ? final_spec.time_ratio_global : nan;
    row.entropy_ratio_initial = initial.entropy_ratio;
    row.entropy_ratio_final = final_spec.entropy_ratio;
    row.inconsistent_answers = end.inconsistent;
    row.hidden_cost_excess_initial = nan;  // real participants have no known hidden weights
    row.hidden_cost_excess_final = nan;
    row.w_star_in_final_space = false;
    row.time_ratio_task_no_learning = no_learning.time_ratio_task;
    row.time_ratio_global_no_learning = options.global_metrics ? no_learning.time_ratio_global : nan;
    row.entropy_ratio_no_learning = no_learning.entropy_ratio;
    row.time_ratio_task_w_star = nan;
    row.time_ratio_global_w_star = nan;
    row.entropy_ratio_w_star = nan;
    row.hidden_cost_excess_no_learning = nan;
    out.rows.push_back(row);
    MeasuredParticipant session;
    session.participant_id = p.id;
    session.answered = end.answered;
    session.w_final = end.w_final;
    session.w_no_learning = m.w_no_learning;
    session.global = m.global;
    session.initial = initial;
    session.final_spec = final_spec;
    session.no_learning = no_learning;
    out.sessions.push_back(std::move(session));
  }
  learning::release_thread_lp_memory();
  return out;
}

void store_measured_session(StudyDb& db, const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                            std::int64_t participant_id, const StudyResultsOptions& options) {
  const auto p = db.participant(participant_id);
  if (!p || !left_out_because(db, *p).empty() || p->world != base.world().name) return;
  const auto records = db.session_records(p->id);
  if (stored_measured(records, db.answers(p->id).size(), options.global_metrics, p->code)) return;
  planner::MetricsOptions metrics;
  metrics.global = options.global_metrics;
  metrics.threads = options.threads;
  db.append_session_record(p->id, measured_record(measure(db, base, baseline, metrics, *p, options.threads)));
}

BackgroundMeasurer::BackgroundMeasurer(StudyDb& db, StudyScenarios scenarios, StudyResultsOptions options)
    : db_(db), scenarios_(std::move(scenarios)), options_(options), thread_([this] { work(); }) {}

BackgroundMeasurer::~BackgroundMeasurer() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BackgroundMeasurer::add(std::int64_t participant_id) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(participant_id);
  }
  cv_.notify_all();
}

void BackgroundMeasurer::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

std::vector<std::string> BackgroundMeasurer::errors() {
  std::lock_guard lock(mutex_);
  return errors_;
}

void BackgroundMeasurer::work() {
  // the lowest priority, so that live participants' queries come first. On Linux the nice value is per
  // thread and `who` 0 names the calling thread (not the whole process), inherited by threads it starts
  setpriority(PRIO_PROCESS, 0, 19);
  std::vector<std::optional<planner::MetricsBaseline>> baselines(static_cast<std::size_t>(scenarios_.size()));
  for (;;) {
    std::int64_t id = 0;
    {
      std::unique_lock lock(mutex_);
      busy_ = false;
      idle_cv_.notify_all();
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) break;
      id = queue_.front();
      queue_.pop_front();
      busy_ = true;
    }
    try {
      // the participant's condition's scenario and its baseline
      const auto p = db_.participant(id);
      if (!p) continue;  // withdrawn meanwhile
      const int k = scenarios_.index_of(p->condition);
      std::optional<planner::MetricsBaseline>& baseline = baselines[static_cast<std::size_t>(k)];
      if (!baseline) {
        planner::MetricsOptions metrics;
        metrics.global = options_.global_metrics;
        metrics.threads = options_.threads;
        baseline = planner::compute_baseline(scenarios_.at(k).graph(), metrics);
      }
      store_measured_session(db_, scenarios_.at(k), *baseline, id, options_);
    } catch (const std::exception& e) {
      // the export measures the participant again and reports the error there
      std::lock_guard lock(mutex_);
      errors_.push_back("participant row " + std::to_string(id) + ": " + e.what());
    }
  }
  learning::release_thread_lp_memory();
}

}  // namespace aplnav::study
