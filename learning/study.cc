// The synthetic study (see study.h).
#include "learning/study.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "learning/name_list.h"
#include "learning/participants.h"
#include "learning/planner_problem.h"
#include "learning/random.h"
#include "learning/session_context.h"
#include "learning/session_log.h"
#include "learning/shards.h"
#include "learning/report.h"
#include "learning/stats.h"
#include "learning/users.h"
#include "planner/constraints.h"
#include "planner/metrics.h"
#include "planner/scenario.h"
#include "worlds/rules.h"
#include "worlds/errors.h"
#include "worlds/world.h"

namespace aplnav::learning {
namespace fs = std::filesystem;
namespace {


}  // namespace

planner::Scenario load_base_scenario(const std::string& world_path, const planner::LatticeOptions& lattice,
                                     double eps) {
  planner::ScenarioOptions so;
  so.world = fs::absolute(world_path.empty() ? default_world_dir() : world_path).lexically_normal().string();
  so.rules_path = "none";
  so.lattice = lattice;
  so.eps = eps;
  return planner::Scenario::load(so);
}

void create_output_folders(const std::string& out_dir, const std::vector<std::string>& subs, const std::string& what) {
  for (const std::string& sub : subs) {
    std::error_code ec;
    fs::create_directories(fs::path(out_dir) / sub, ec);
    if (ec) throw InputError(what + ": cannot create " + (fs::path(out_dir) / sub).string() + ": " + ec.message());
  }
}

Shard parse_shard(const std::string& text, const std::string& flag) {
  const std::size_t slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw InputError(flag + " " + text + ": give I/N with whole numbers, e.g. 0/4 for the first of four shards");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw InputError(flag + " " + text + ": give I/N with 0 <= I < N, e.g. 0/4 for the first of four shards");
  return s;
}

std::string participant_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "p%02d", index + 1);
  return buf;
}

SimulatedSessionResult run_simulated_session(const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                                             const SimulatedSessionOptions& o) {
  const std::uint64_t seed = derive_seed(o.study_seed, static_cast<std::uint64_t>(o.index));

  // the rule set and its constraints
  const Participant part = generate_participant(base.world(), derive_seed(seed, 1), o.index);
  write_file_atomic(o.rules_file, part.rules_yaml);
  const planner::Scenario scenario = base.with_rules(part.rules_yaml, o.rules_file);
  planner::MetricsOptions mopt;
  mopt.threads = 1;
  mopt.global = o.global_metrics;
  const PlannerProblem problem(scenario, baseline, mopt);

  // the simulated user with hidden weights drawn for its model
  const planner::Weights w_star =
      draw_simulated_user_weights(o.user, problem.constraints(), part.strictness, derive_seed(seed, 2));
  SimulatedUserParams params = o.user_params;
  params.beta = o.beta;
  const std::unique_ptr<User> user = make_simulated_user(o.user, w_star, params, derive_seed(seed, 4));

  // the session, logged: anew, resumed, or read back when it has ended
  SessionOptions so = o.session;
  so.seed = derive_seed(seed, 3);
  so.jobs = 1;
  SessionContext context = SessionContext::of(scenario, o.global_metrics);
  context.rules = o.rules_label;
  context.study_participant = o.index + 1;
  context.study_seed = o.study_seed;
  RunOptions run;
  run.log_path = o.log_path;
  SimulatedSessionResult out;
  std::error_code ec;
  const bool exists = fs::exists(run.log_path, ec) && fs::file_size(run.log_path, ec) > 0;
  std::optional<SessionLog> ended;
  if ((o.resume || o.ended_only) && exists) {
    SessionLog log = read_session_log(run.log_path);
    if (log.final_record()) ended = std::move(log);
  }
  if (ended) {
    out.report = report_from_log(*ended);
  } else if (o.ended_only) {
    throw InputError("session log " + run.log_path + (exists ? ": the session has not ended" : ": missing") +
                     "; run or resume its shard (--shard I/N --resume) before merging");
  } else {
    run.resume = o.resume && exists;
    if (!run.resume) fs::remove(run.log_path, ec);
    out.report = run_session(problem, so, *user, context.to_json(), run);
  }
  const SessionReport& r = out.report;

  ParticipantRow& row = out.row;
  row.participant = o.index + 1;
  row.seed = seed;
  row.n_rules = part.rules();
  row.n_roads = part.roads();
  row.n_one_way = part.one_way_roads;
  row.n_two_way = part.two_way_roads;
  row.n_avoid = part.avoid_zones;
  row.n_speed = part.speed_zones;
  row.n_constraints = problem.dim();
  row.strictness = part.strictness;
  row.iterations = r.iterations;
  row.converged = r.converged;
  row.accepted = r.accepted;
  row.alpha_all = r.alpha_all;
  row.alpha_tasks = r.alpha_tasks;
  row.tasks_asked = r.tasks_asked;
  row.time_ratio_task_initial = r.initial.time_ratio_task;
  row.time_ratio_task_final = r.final_spec.time_ratio_task;
  row.time_ratio_global_initial = r.initial.time_ratio_global;
  row.time_ratio_global_final = r.final_spec.time_ratio_global;
  row.entropy_ratio_initial = r.initial.entropy_ratio;
  row.entropy_ratio_final = r.final_spec.entropy_ratio;
  row.inconsistent_answers = r.inconsistent;
  row.hidden_cost_excess_initial = r.hidden_excess_initial;
  row.hidden_cost_excess_final = r.hidden_excess_final;
  row.w_star_in_final_space = r.hidden_in_final_space;
  row.time_ratio_task_no_learning = r.no_learning.time_ratio_task;
  row.time_ratio_global_no_learning = r.no_learning.time_ratio_global;
  row.entropy_ratio_no_learning = r.no_learning.entropy_ratio;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  row.time_ratio_task_w_star = r.has_w_star_metrics ? r.w_star.time_ratio_task : nan;
  row.time_ratio_global_w_star = r.has_w_star_metrics ? r.w_star.time_ratio_global : nan;
  row.entropy_ratio_w_star = r.has_w_star_metrics ? r.w_star.entropy_ratio : nan;
  row.hidden_cost_excess_no_learning = r.has_hidden ? r.hidden_excess_no_learning : nan;
  row.w_star_outside_bounds = r.hidden_outside_bounds;
  row.reference_exact = r.hidden_reference_exact;
  return out;
}

namespace {

// One participant of the study, start to end.
SimulatedSessionResult run_participant(const StudyOptions& opt, const planner::Scenario& base,
                               const planner::MetricsBaseline& baseline, int index) {
  const std::string name = participant_name(index);
  SimulatedSessionOptions o;
  o.study_seed = opt.session.seed;
  o.index = index;
  o.session = opt.session;
  o.user = opt.user;
  o.beta = opt.beta;
  o.user_params = opt.user_params;
  o.global_metrics = opt.global_metrics;
  o.rules_file = (fs::path(opt.out_dir) / "rules" / (name + ".yaml")).string();
  o.rules_label = "rules/" + name + ".yaml";  // relative to the study folder, so logs do not depend on it
  o.log_path = (fs::path(opt.out_dir) / "logs" / (name + ".jsonl")).string();
  o.resume = opt.resume;
  o.ended_only = opt.ended_only;
  return run_simulated_session(base, baseline, o);
}

// A column of the rows.
template <typename F>
std::vector<double> column(const std::vector<ParticipantRow>& rows, F get) {
  std::vector<double> v;
  for (const ParticipantRow& r : rows) v.push_back(get(r));
  return v;
}

// One metric's line of the table: initial and final mean (SD), change, paired t, F-test, correlation.
std::string metric_line(const std::string& name, const std::vector<double>& initial, const std::vector<double>& final_v,
                        Tail tail) {
  const Summary a = summarize(initial), b = summarize(final_v);
  if (!std::isfinite(a.mean)) return "  " + pad(name, 20) + "not computed (--no-global)\n";
  const TTest t = paired_t_test(initial, final_v, tail);
  const FTest f = f_test(initial, final_v);
  std::vector<double> change;
  for (std::size_t i = 0; i < initial.size(); ++i) change.push_back(final_v[i] - initial[i]);
  const Correlation c = pearson(initial, change);
  std::string line = "  " + pad(name, 20);
  line += pad(fmt("%.3f", a.mean) + " (" + fmt("%.3f", a.sd) + ")", 18);
  line += pad(fmt("%.3f", b.mean) + " (" + fmt("%.3f", b.sd) + ")", 18);
  line += pad(fmt("%+.1f%%", 100.0 * (b.mean - a.mean) / a.mean), 9);
  line += pad("t=" + fmt("%.2f", t.t) + " p " + p_value(t.p), 21);
  line += pad("F=" + fmt("%.2f", f.f) + " p " + p_value(f.p), 19);
  line += "r=" + fmt("%.2f", c.r) + " p " + p_value(c.p) + "\n";
  return line;
}

// The same metric's paired variance test and the permutation null of its change correlation.
std::string variance_line(const std::string& name, const std::vector<double>& initial,
                          const std::vector<double>& final_v) {
  if (!std::isfinite(summarize(initial).mean)) return "";
  const PitmanMorganTest pm = pitman_morgan(initial, final_v);
  const ChangeCorrelation cc = change_correlation(initial, final_v);
  return "  " + pad(name, 20) + pad("r=" + fmt("%.2f", pm.r) + " t=" + fmt("%.2f", pm.t) + " p " + p_value(pm.p), 32) +
         "r=" + fmt("%.2f", cc.r) + ", null mean " + fmt("%.2f", cc.null_mean) + " [" + fmt("%.2f", cc.null_lower) +
         ", " + fmt("%.2f", cc.null_upper) + "], p(r <= null) " + p_value(cc.p_less) + "\n";
}

// One metric's baselines: initial, no-learning, final and w*-optimal mean (SD), and the learning gain
// final - no-learning with the paired Wilcoxon signed-rank test and d_z.
std::string baseline_line(const std::string& name, const std::vector<double>& initial,
                          const std::vector<double>& none, const std::vector<double>& final_v,
                          const std::vector<double>& w_star, bool percent) {
  const Summary a = summarize(initial), nl = summarize(none), f = summarize(final_v), w = summarize(w_star);
  if (!std::isfinite(f.mean)) return "  " + pad(name, 20) + "not computed\n";
  const double scale = percent ? 100.0 : 1.0;
  const char* format = percent ? "%.1f%%" : "%.3f";
  auto ms = [&](const Summary& s) {
    return std::isfinite(s.mean) ? fmt(format, scale * s.mean) + " (" + fmt(format, scale * s.sd) + ")" : "n/a";
  };
  std::string gain = "n/a";
  if (std::isfinite(nl.mean)) {
    const WilcoxonTest wt = wilcoxon_signed_rank(none, final_v);
    gain = fmt(percent ? "%+.1f%%" : "%+.3f", scale * (f.mean - nl.mean)) + ", p " + p_value(wt.p_two_sided) +
           ", d_z " + fmt("%+.2f", cohens_dz(none, final_v));
  }
  return "  " + pad(name, 20) + pad(ms(a), 18) + pad(ms(nl), 20) + pad(ms(f), 18) + pad(ms(w), 20) + gain + "\n";
}

}  // namespace

std::string diagnostics_csv(const std::vector<ParticipantRow>& rows,
                            const std::vector<std::vector<Diagnostics>>& diagnostics) {
  std::string s = "participant,iteration,regret,time_ratio_task,alpha_all,width,distinct_paths\n";
  for (std::size_t i = 0; i < rows.size() && i < diagnostics.size(); ++i) {
    const ParticipantRow& r = rows[i];
    const std::string p = std::to_string(r.participant) + ",";
    // the no-learning start, then after each answer
    s += p + "0," + csv_num(r.hidden_cost_excess_no_learning) + "," + csv_num(r.time_ratio_task_no_learning) +
         ",0.000000,1.000000,\n";
    for (const Diagnostics& d : diagnostics[i]) {
      s += p + std::to_string(d.iteration) + "," + csv_num(d.regret) + "," + csv_num(d.time_ratio_task) + "," +
           csv_num(d.alpha_all) + "," + csv_num(d.width) + "," + csv_num(d.distinct_paths) + "\n";
    }
  }
  return s;
}

std::string participants_csv(const std::vector<ParticipantRow>& rows) {
  std::string s =
      "participant,seed,n_rules,n_roads,n_one_way,n_two_way,n_avoid,n_speed,n_constraints,strictness,iterations,"
      "converged,accepted,alpha_all,alpha_tasks,tasks_asked,time_ratio_task_initial,time_ratio_task_final,"
      "time_ratio_global_initial,time_ratio_global_final,entropy_ratio_initial,entropy_ratio_final,"
      "inconsistent_answers,hidden_cost_excess_initial,hidden_cost_excess_final,w_star_in_final_space,"
      "time_ratio_task_no_learning,time_ratio_task_w_star,time_ratio_global_no_learning,time_ratio_global_w_star,"
      "entropy_ratio_no_learning,entropy_ratio_w_star,hidden_cost_excess_no_learning,"
      "w_star_outside_bounds,reference_exact\n";
  for (const ParticipantRow& r : rows) {
    s += std::to_string(r.participant) + "," + std::to_string(r.seed) + "," + std::to_string(r.n_rules) + "," +
         std::to_string(r.n_roads) + "," + std::to_string(r.n_one_way) + "," + std::to_string(r.n_two_way) + "," +
         std::to_string(r.n_avoid) + "," + std::to_string(r.n_speed) + "," + std::to_string(r.n_constraints) + "," +
         fmt("%.4f", r.strictness) + "," + std::to_string(r.iterations) + "," + (r.converged ? "1" : "0") + "," +
         std::to_string(r.accepted) + "," + csv_num(r.alpha_all) + "," + csv_num(r.alpha_tasks) + "," +
         std::to_string(r.tasks_asked) + "," + csv_num(r.time_ratio_task_initial) + "," +
         csv_num(r.time_ratio_task_final) + "," + csv_num(r.time_ratio_global_initial) + "," +
         csv_num(r.time_ratio_global_final) + "," + csv_num(r.entropy_ratio_initial) + "," +
         csv_num(r.entropy_ratio_final) + "," + std::to_string(r.inconsistent_answers) + "," +
         csv_num(r.hidden_cost_excess_initial) + "," + csv_num(r.hidden_cost_excess_final) + "," +
         (r.w_star_in_final_space ? "1" : "0") + "," + csv_num(r.time_ratio_task_no_learning) + "," +
         csv_num(r.time_ratio_task_w_star) + "," + csv_num(r.time_ratio_global_no_learning) + "," +
         csv_num(r.time_ratio_global_w_star) + "," + csv_num(r.entropy_ratio_no_learning) + "," +
         csv_num(r.entropy_ratio_w_star) + "," + csv_num(r.hidden_cost_excess_no_learning) + "," +
         std::to_string(r.w_star_outside_bounds) + "," + (r.reference_exact ? "1" : "0") + "\n";
  }
  return s;
}

std::string results_table(const std::vector<ParticipantRow>& rows, const std::string& title) {
  std::string s = title + "\n";
  const int n = static_cast<int>(rows.size());
  const Summary rules = summarize(column(rows, [](const ParticipantRow& r) { return r.n_rules; }));
  const Summary cons = summarize(column(rows, [](const ParticipantRow& r) { return r.n_constraints; }));
  s += "specifications: " + std::to_string(n) + " participants, rules mean " + fmt("%.1f", rules.mean) + " median " +
       fmt("%.0f", rules.median) + " [" + fmt("%.0f", rules.min) + ", " + fmt("%.0f", rules.max) + "], constraints mean " +
       fmt("%.1f", cons.mean) + " [" + fmt("%.0f", cons.min) + ", " + fmt("%.0f", cons.max) + "]\n";
  const Summary iters = summarize(column(rows, [](const ParticipantRow& r) { return r.iterations; }));
  int converged = 0, accepting = 0, inconsistent_people = 0, inconsistent_answers = 0;
  for (const ParticipantRow& r : rows) {
    converged += r.converged;
    accepting += r.accepted > 0;
    inconsistent_people += r.inconsistent_answers > 0;
    inconsistent_answers += r.inconsistent_answers;
  }
  s += "iterations: mean " + fmt("%.1f", iters.mean) + ", " + std::to_string(converged) +
       " sessions converged before the budget\n\n";

  // H1a: acceptance
  const std::vector<double> a_all = column(rows, [](const ParticipantRow& r) { return r.alpha_all; });
  const std::vector<double> a_tasks = column(rows, [](const ParticipantRow& r) { return r.alpha_tasks; });
  const Summary sa = summarize(a_all), st = summarize(a_tasks);
  s += "acceptance of alternatives (H1a)       mean    SD\n";
  s += "  alpha_all                             " + fmt("%.3f", sa.mean) + "   " + fmt("%.3f", sa.sd) + "\n";
  s += "  alpha_tasks                           " + fmt("%.3f", st.mean) + "   " + fmt("%.3f", st.sd) + "\n";
  s += "  participants who accepted an alternative: " + std::to_string(accepting) + " of " + std::to_string(n) + "\n";
  const Correlation sr = spearman(column(rows, [](const ParticipantRow& r) { return r.n_rules; }), a_tasks);
  const Correlation sc = spearman(column(rows, [](const ParticipantRow& r) { return r.n_constraints; }), a_tasks);
  s += "  Spearman(rules, alpha_tasks) = " + fmt("%.2f", sr.r) + " (p " + p_value(sr.p) +
       "), Spearman(constraints, alpha_tasks) = " + fmt("%.2f", sc.r) + " (p " + p_value(sc.p) + ")\n\n";

  // H1b: the metrics
  s += "metrics (H1b)         initial M (SD)    final M (SD)      change   paired one-sided t   "
       "F-test variances   Pearson(initial, change)\n";
  s += metric_line("time ratio, task", column(rows, [](const ParticipantRow& r) { return r.time_ratio_task_initial; }),
                   column(rows, [](const ParticipantRow& r) { return r.time_ratio_task_final; }), Tail::kLess);
  s += metric_line("time ratio, global",
                   column(rows, [](const ParticipantRow& r) { return r.time_ratio_global_initial; }),
                   column(rows, [](const ParticipantRow& r) { return r.time_ratio_global_final; }), Tail::kLess);
  s += metric_line("entropy ratio", column(rows, [](const ParticipantRow& r) { return r.entropy_ratio_initial; }),
                   column(rows, [](const ParticipantRow& r) { return r.entropy_ratio_final; }), Tail::kGreater);
  s += "  (t-tests one-sided: time ratios final < initial, entropy ratio final > initial; F-tests two-sided)\n\n";

  // the paired variance test beside the paper's F-test, and the change correlation against its null
  s += "paired measures       Pitman-Morgan variances (two-sided) Pearson(initial, change) and its permutation null\n";
  s += variance_line("time ratio, task", column(rows, [](const ParticipantRow& r) { return r.time_ratio_task_initial; }),
                     column(rows, [](const ParticipantRow& r) { return r.time_ratio_task_final; }));
  s += variance_line("time ratio, global",
                     column(rows, [](const ParticipantRow& r) { return r.time_ratio_global_initial; }),
                     column(rows, [](const ParticipantRow& r) { return r.time_ratio_global_final; }));
  s += variance_line("entropy ratio", column(rows, [](const ParticipantRow& r) { return r.entropy_ratio_initial; }),
                     column(rows, [](const ParticipantRow& r) { return r.entropy_ratio_final; }));
  s += "  (the paper's F-test treats the two as independent samples; Pearson(initial, change) is negative by\n"
       "   construction, so it says something only against the null of random re-pairings)\n\n";

  // the baselines: how much of the change the final rule makes on its own, without any answer
  auto col = [&](double ParticipantRow::*m) { return column(rows, [m](const ParticipantRow& r) { return r.*m; }); };
  s += "baselines             initial M (SD)    no-learning M (SD)  final M (SD)      w*-optimal M (SD)   "
       "learning gain (final - no-learning), Wilcoxon p, d_z\n";
  s += baseline_line("time ratio, task", col(&ParticipantRow::time_ratio_task_initial),
                     col(&ParticipantRow::time_ratio_task_no_learning), col(&ParticipantRow::time_ratio_task_final),
                     col(&ParticipantRow::time_ratio_task_w_star), false);
  s += baseline_line("time ratio, global", col(&ParticipantRow::time_ratio_global_initial),
                     col(&ParticipantRow::time_ratio_global_no_learning), col(&ParticipantRow::time_ratio_global_final),
                     col(&ParticipantRow::time_ratio_global_w_star), false);
  s += baseline_line("entropy ratio", col(&ParticipantRow::entropy_ratio_initial),
                     col(&ParticipantRow::entropy_ratio_no_learning), col(&ParticipantRow::entropy_ratio_final),
                     col(&ParticipantRow::entropy_ratio_w_star), false);
  // against the hidden weights: simulated participants only (a person's rows have none)
  bool any_hidden = false;
  for (const ParticipantRow& r : rows) any_hidden = any_hidden || std::isfinite(r.hidden_cost_excess_initial);
  if (any_hidden) {
    std::vector<double> zeros;
    for (const ParticipantRow& r : rows) zeros.push_back(std::isfinite(r.hidden_cost_excess_final) ? 0.0 : std::nan(""));
    s += baseline_line("hidden-cost excess", col(&ParticipantRow::hidden_cost_excess_initial),
                       col(&ParticipantRow::hidden_cost_excess_no_learning), col(&ParticipantRow::hidden_cost_excess_final),
                       zeros, true);
  }
  s += "  (no-learning: the final rule, argmax 1.w, applied with zero answers; w*-optimal: the participant's own\n"
       "   weights; learning gain tested two-sided, paired, zeros dropped)\n\n";

  if (any_hidden) {
    const Summary hi = summarize(column(rows, [](const ParticipantRow& r) { return r.hidden_cost_excess_initial; }));
    const Summary hf = summarize(column(rows, [](const ParticipantRow& r) { return r.hidden_cost_excess_final; }));
    s += "hidden-cost excess over the participants' own best paths (their own cost): initial " +
         fmt("%.1f%%", 100 * hi.mean) + ", final " + fmt("%.1f%%", 100 * hf.mean) + "\n";
    // hidden weights the learner's bounds cannot express (possible for the rule-level models)
    int outside_people = 0, outside_weights = 0, weights = 0;
    for (const ParticipantRow& r : rows) {
      outside_people += r.w_star_outside_bounds > 0;
      outside_weights += r.w_star_outside_bounds;
      weights += r.n_constraints;
    }
    s += "hidden weights outside the learner's bounds: " + std::to_string(outside_people) + " of " + std::to_string(n) +
         " participants, " + std::to_string(outside_weights) + " of " + std::to_string(weights) + " weights\n";
  }
  s += "inconsistent feedback: " + std::to_string(inconsistent_people) + " of " + std::to_string(n) +
       " participants, " + std::to_string(inconsistent_answers) + " answers set aside\n";
  return s;
}

bool write_plots(const std::vector<ParticipantRow>& rows, const std::string& dir, std::string& note) {
  fs::create_directories(dir);
  const fs::path d(dir);
  auto col = [&](double ParticipantRow::*m) { return column(rows, [m](const ParticipantRow& r) { return r.*m; }); };
  const auto ti = col(&ParticipantRow::time_ratio_task_initial), tf = col(&ParticipantRow::time_ratio_task_final);
  const auto gi = col(&ParticipantRow::time_ratio_global_initial), gf = col(&ParticipantRow::time_ratio_global_final);
  const auto ei = col(&ParticipantRow::entropy_ratio_initial), ef = col(&ParticipantRow::entropy_ratio_final);

  // Fig. 7: violins of the time ratios, initial and final, with the means
  write_file(d / "fig7_task_initial.dat", violin(ti, 1.0));
  write_file(d / "fig7_task_final.dat", violin(tf, 2.0));
  write_file(d / "fig7_global_initial.dat", violin(gi, 1.0));
  write_file(d / "fig7_global_final.dat", violin(gf, 2.0));
  write_file(d / "fig7_means.dat", "# x task global\n1 " + fmt("%.6f", summarize(ti).mean) + " " +
                                       fmt("%.6f", summarize(gi).mean) + "\n2 " + fmt("%.6f", summarize(tf).mean) + " " +
                                       fmt("%.6f", summarize(gf).mean) + "\n");
  const bool has_global = std::any_of(gi.begin(), gi.end(), [](double v) { return std::isfinite(v); });
  const std::string global_panel =
      has_global ? "set title 'global time ratio'\n"
                   "plot 'fig7_global_initial.dat' with filledcurves closed lc rgb '#d62728' title 'initial', \\\n"
                   "     'fig7_global_final.dat' with filledcurves closed lc rgb '#1f77b4' title 'final', \\\n"
                   "     'fig7_means.dat' using 1:3 with linespoints pt 7 ps 1.5 lc rgb 'black' title 'mean'\n"
                 : "";
  write_file(d / "fig7.gp",
             std::string("# Fig. 7 of the paper: time ratios of the initial and final specifications (violins, mean marked)\n"
             "reset\n"
             "set terminal pngcairo size ") + (has_global ? "1000" : "500") + ",500 font ',11'\n"
             "set output 'fig7_time_ratio.png'\n"
             "set multiplot layout 1," + (has_global ? "2" : "1") + "\n"
             "set xrange [0.4:2.6]\n"
             "set xtics ('initial' 1, 'final' 2)\n"
             "set ylabel 'time ratio'\n"
             "set grid ytics\n"
             "set style fill transparent solid 0.5 border\n"
             "set title 'task time ratio'\n"
             "plot 'fig7_task_initial.dat' with filledcurves closed lc rgb '#d62728' title 'initial', \\\n"
             "     'fig7_task_final.dat' with filledcurves closed lc rgb '#1f77b4' title 'final', \\\n"
             "     'fig7_means.dat' using 1:2 with linespoints pt 7 ps 1.5 lc rgb 'black' title 'mean'\n" +
             global_panel + "unset multiplot\n");

  // Fig. 8: task time ratio against entropy ratio, initial to final per participant, 95% ellipses
  std::string pairs = "# time_ratio_initial entropy_initial time_ratio_final entropy_final\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
    pairs += fmt("%.6f", ti[i]) + " " + fmt("%.6f", ei[i]) + " " + fmt("%.6f", tf[i]) + " " + fmt("%.6f", ef[i]) + "\n";
  write_file(d / "fig8_pairs.dat", pairs);
  write_file(d / "fig8_ellipse_initial.dat", dat_rows(confidence_ellipse(ti, ei)));
  write_file(d / "fig8_ellipse_final.dat", dat_rows(confidence_ellipse(tf, ef)));
  write_file(d / "fig8.gp",
             "# Fig. 8 of the paper: task time ratio and entropy ratio, initial (red) and final (blue)\n"
             "reset\n"
             "set terminal pngcairo size 800,600 font ',11'\n"
             "set output 'fig8_time_entropy.png'\n"
             "set xlabel 'task time ratio'\n"
             "set ylabel 'entropy ratio'\n"
             "set grid\n"
             "set key top right\n"
             "plot 'fig8_pairs.dat' using 1:2:($3-$1):($4-$2) with vectors nohead lc rgb '#999999' notitle, \\\n"
             "     'fig8_pairs.dat' using 1:2 with points pt 7 lc rgb '#d62728' title 'initial', \\\n"
             "     'fig8_pairs.dat' using 3:4 with points pt 7 lc rgb '#1f77b4' title 'final', \\\n"
             "     'fig8_ellipse_initial.dat' with lines lc rgb '#d62728' title '95% ellipse', \\\n"
             "     'fig8_ellipse_final.dat' with lines lc rgb '#1f77b4' notitle\n");

  // draw them, if gnuplot is there
  return run_gnuplot(dir, {"fig7.gp", "fig8.gp"}, note);
}

StudyResult run_study(const StudyOptions& opt, const std::function<void(const std::string&)>& progress) {
  // the options
  if (opt.participants < 1) throw InputError("study: --participants must be at least 1, not " + std::to_string(opt.participants));
  if (opt.jobs < 1) throw InputError("study: --jobs must be at least 1, not " + std::to_string(opt.jobs));
  if (!is_simulated_user(opt.user)) throw InputError("study: --user must be " + name_list(simulated_user_names()) + ", not '" + opt.user + "'");
  if (!(opt.beta > 0.0)) throw InputError("study: --beta must be positive [1/s]");
  checked_policy_name(opt.session.policy.name);
  if (opt.out_dir.empty()) throw InputError("study: --out DIR is required");
  const fs::path out(opt.out_dir);
  std::vector<std::string> subs{"rules", "logs"};
  if (opt.plots && opt.shard.whole()) subs.push_back("plots");
  create_output_folders(opt.out_dir, subs, "study");

  // the world, its graph and the unconstrained baseline, shared by every participant
  const planner::Scenario base = load_base_scenario(opt.world_path, opt.lattice, opt.eps);
  const World& world = base.world();
  planner::MetricsOptions mopt;
  mopt.threads = opt.jobs;
  mopt.global = opt.global_metrics;
  const planner::MetricsBaseline baseline = planner::compute_baseline(base.graph(), mopt);

  // the participants (of this shard), in parallel, each into its own row
  std::vector<int> mine;
  for (int i = 0; i < opt.participants; ++i) {
    if (opt.shard.has(static_cast<std::size_t>(i))) mine.push_back(i);
  }
  const int count = static_cast<int>(mine.size());
  std::vector<ParticipantRow> rows(mine.size());
  std::vector<std::vector<Diagnostics>> diagnostics(mine.size());
  std::atomic<int> next{0};
  std::mutex report;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const int slot = next++;
      if (slot >= count) break;
      const int i = mine[static_cast<std::size_t>(slot)];
      try {
        SimulatedSessionResult r = run_participant(opt, base, baseline, i);
        rows[static_cast<std::size_t>(slot)] = r.row;
        diagnostics[static_cast<std::size_t>(slot)] = std::move(r.report.diagnostics);
      } catch (...) {
        std::lock_guard<std::mutex> lock(report);
        if (!error) error = std::current_exception();
        next = count;
        break;
      }
      if (progress) {
        const ParticipantRow& r = rows[static_cast<std::size_t>(slot)];
        std::lock_guard<std::mutex> lock(report);
        progress(participant_name(i) + ": " + std::to_string(r.n_rules) + " rules, " + std::to_string(r.iterations) +
                 " iterations, alpha_all " + fmt("%.2f", r.alpha_all) + ", task time ratio " +
                 fmt("%.3f", r.time_ratio_task_initial) + " -> " + fmt("%.3f", r.time_ratio_task_final));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::min(opt.jobs, count); ++t) {
    threads.emplace_back([&] {
      work();
      release_thread_lp_memory();
    });
  }
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  // the outputs; a shard writes its rows and its manifest, the merge the rest (learning/shards.h)
  StudyResult result;
  result.rows = rows;
  result.diagnostics = diagnostics;
  write_file(out / "participants.csv", participants_csv(rows));
  if (!opt.shard.whole()) {
    write_study_shard_manifest(opt, mine);
    return result;
  }
  const std::string title = "aplnav study: " + std::to_string(opt.participants) + " simulated participants (" +
                            opt.user + " users) on " + world.name + ", policy " + opt.session.policy.name +
                            ", " + std::to_string(opt.session.iterations) + " iterations, L' = " +
                            (opt.session.sample > 0 ? std::to_string(opt.session.sample) : std::string("all tasks")) +
                            ", seed " + std::to_string(opt.session.seed);
  result.table = results_table(rows, title);
  if (opt.session.diagnostics > 0) write_file(out / "long.csv", diagnostics_csv(rows, diagnostics));
  write_file(out / "results.txt", result.table);
  if (opt.plots) result.plotted = write_plots(rows, (out / "plots").string(), result.plot_note);
  return result;
}

}  // namespace aplnav::learning
