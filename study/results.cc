// Real participants measured as the synthetic study measures simulated ones (study/results.h).
#include "study/results.h"

#include <cmath>
#include <limits>
#include <set>

#include "study/flow.h"
#include "learning/feasible_space.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

}  // namespace

StudyResults study_results(StudyDb& db, const planner::Scenario& base, const StudyResultsOptions& options) {
  StudyResults out;
  const World& world = base.world();
  const planner::LatticeGraph& graph = base.graph();
  planner::MetricsOptions metrics;
  metrics.global = options.global_metrics;
  metrics.threads = options.threads;
  const planner::MetricsBaseline baseline = planner::compute_baseline(graph, metrics);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int index = 0;
  for (const ParticipantRecord& p : db.participants()) {
    ++index;
    const Phase phase = phase_from_string(p.phase);
    if (phase == Phase::kTrust || phase == Phase::kSpecification || phase == Phase::kSpecificationAssessment ||
        phase == Phase::kInteraction) {
      out.left_out.push_back(p.code + ": still in the " + p.phase + " phase");
      continue;
    }
    if (p.world != world.name) {
      throw InputError("participant " + p.code + " worked on world '" + p.world + "', not '" + world.name +
                       "'; give --world the world the study ran on");
    }
    const auto rules = db.submitted_rules(p.id);
    const auto records = db.session_records(p.id);
    if (!rules || records.empty()) {
      out.left_out.push_back(p.code + ": no learning session stored");
      continue;
    }

    // the session as the participant ran it, with the metrics of the study
    LearnerSettings settings = settings_from_header(records.front(), p.code);
    settings.jobs = options.threads;
    auto s = replay_session(base, baseline, settings, p, rules->rules_yaml, db.queries(p.id), db.answers(p.id));
    learning::PlannerProblem problem(*s->scenario, baseline, metrics);
    const learning::SpecMetrics initial = problem.metrics(s->session->initial_weights());
    const learning::SpecMetrics final_spec = problem.metrics(s->session->final_weights());
    // the no-learning baseline: the final rule with zero answers
    const learning::SpecMetrics no_learning =
        problem.metrics(learning::Session(problem, s->session->options()).final_weights());

    learning::ParticipantRow row;
    row.participant = index;
    row.seed = p.seed;
    for (const Rule& r : s->scenario->rules().rules) {
      ++row.n_rules;
      row.n_one_way += r.type == RuleType::kOneWayRoad;
      row.n_two_way += r.type == RuleType::kTwoWayRoad;
      row.n_avoid += r.type == RuleType::kAvoid;
      row.n_speed += r.type == RuleType::kSpeedLimit;
    }
    row.n_roads = row.n_one_way + row.n_two_way;
    row.n_constraints = problem.dim();
    row.strictness = nan;  // a simulated participant's parameter
    row.iterations = s->session->iteration();
    // converged: the learner had nothing left to ask before the budget was spent
    row.converged = s->answered < settings.iterations;
    row.accepted = s->session->accepted();
    row.alpha_all = s->session->alpha_all();
    row.alpha_tasks = s->session->alpha_tasks();
    std::set<std::string> tasks;
    for (const QueryRecord& q : db.queries(p.id)) tasks.insert(q.task);
    row.tasks_asked = static_cast<int>(tasks.size());
    row.time_ratio_task_initial = initial.time_ratio_task;
    row.time_ratio_task_final = final_spec.time_ratio_task;
    row.time_ratio_global_initial = options.global_metrics ? initial.time_ratio_global : nan;
    row.time_ratio_global_final = options.global_metrics ? final_spec.time_ratio_global : nan;
    row.entropy_ratio_initial = initial.entropy_ratio;
    row.entropy_ratio_final = final_spec.entropy_ratio;
    row.inconsistent_answers = s->session->inconsistent();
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
  }
  learning::release_thread_lp_memory();
  return out;
}

}  // namespace aplnav::study
