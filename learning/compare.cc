// Comparing methods against simulated participants (see compare.h).
#include "learning/compare.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "learning/feasible_space.h"
#include "learning/learner.h"
#include "learning/name_list.h"
#include "learning/policy.h"
#include "learning/random.h"
#include "learning/report.h"
#include "learning/shards.h"
#include "learning/stats.h"
#include "learning/users.h"
#include "planner/metrics.h"
#include "planner/scenario.h"
#include "worlds/errors.h"
#include "worlds/world.h"

namespace aplnav::learning {
namespace fs = std::filesystem;

namespace {

// File-name form of an arm: "minvertex-feasible-sim".
std::string arm_file(const Arm& a) { return a.policy + "-" + a.learner + "-" + a.user; }

// The values of one field of every run of an arm, averaged over seeds per participant (participant
// order), and the runs' own values.
std::vector<double> per_participant(const CompareResult& r, std::size_t arm, double (*get)(const ArmRun&)) {
  std::map<int, std::pair<double, int>> sums;
  for (const ArmRun& run : r.runs) {
    if (run.arm != arm) continue;
    const double v = get(run);
    if (!std::isfinite(v)) continue;
    auto& [sum, n] = sums[run.participant];
    sum += v;
    ++n;
  }
  std::vector<double> out;
  for (const auto& [p, sn] : sums) out.push_back(sn.first / sn.second);
  return out;
}

// Mean and 95% t-interval as "0.123 [0.100, 0.146]".
std::string mean_ci(const std::vector<double>& v, const char* format = "%.3f") {
  const MeanInterval ci = mean_t_interval(v, 0.95);
  if (!std::isfinite(ci.mean)) return "n/a";
  return fmt(format, ci.mean) + " [" + fmt(format, ci.lower) + ", " + fmt(format, ci.upper) + "]";
}

// The gnuplot data of a diagnostic against the iteration for one arm: "iteration mean lower upper"
// over participants (seeds averaged first), from iteration 0.
std::string curve(const CompareResult& r, std::size_t arm, int iterations, double (*get)(const Diagnostics&)) {
  std::string s;
  for (int it = 0; it <= iterations; ++it) {
    std::map<int, std::pair<double, int>> sums;
    for (const ArmRun& run : r.runs) {
      if (run.arm != arm || static_cast<int>(run.diagnostics.size()) <= it) continue;
      const double v = get(run.diagnostics[static_cast<std::size_t>(it)]);
      if (!std::isfinite(v)) continue;
      auto& [sum, n] = sums[run.participant];
      sum += v;
      ++n;
    }
    std::vector<double> v;
    for (const auto& [p, sn] : sums) v.push_back(sn.first / sn.second);
    if (v.empty()) continue;
    const MeanInterval ci = mean_t_interval(v, 0.95);
    s += std::to_string(it) + " " + fmt("%.6f", ci.mean) + " " +
         fmt("%.6f", std::isfinite(ci.lower) ? ci.lower : ci.mean) + " " +
         fmt("%.6f", std::isfinite(ci.upper) ? ci.upper : ci.mean) + "\n";
  }
  return s;
}

// The diagnostics of a run from iteration 0 (the no-learning start) on.
std::vector<Diagnostics> with_start(const SessionReport& r) {
  Diagnostics start;
  start.iteration = 0;
  start.regret = r.has_hidden ? r.hidden_excess_no_learning : std::numeric_limits<double>::quiet_NaN();
  start.time_ratio_task = r.no_learning.time_ratio_task;
  start.alpha_all = 0.0;
  start.width = 1.0;  // nothing answered: the whole box
  start.distinct_paths = std::numeric_limits<double>::quiet_NaN();
  std::vector<Diagnostics> out{start};
  out.insert(out.end(), r.diagnostics.begin(), r.diagnostics.end());
  return out;
}

// One set of plots per user model, so that each figure holds at most one arm per policy and learner
// (10 in the default grid, each with its own colour): files `<diagnostic>_<user>.png` and
// `fig9_time_ratio_<user>.png`.
bool write_plots(const CompareResult& r, int iterations, const fs::path& dir, std::string& note) {
  fs::create_directories(dir);
  // the plots of an earlier run in this folder (e.g. with other arms) would be mistaken for this one's
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".png" || ext == ".gp" || ext == ".dat")) fs::remove(e.path(), ec);
  }
  struct Panel {
    const char* file;
    const char* label;
    double (*get)(const Diagnostics&);
  };
  const std::vector<Panel> panels = {
      {"regret", "regret (hidden-cost excess of the current specification)", [](const Diagnostics& d) { return d.regret; }},
      {"time_ratio", "task time ratio of the current specification", [](const Diagnostics& d) { return d.time_ratio_task; }},
      {"alpha", "alternatives accepted so far (alpha_all)", [](const Diagnostics& d) { return d.alpha_all; }},
      {"width", "width of what is still possible", [](const Diagnostics& d) { return d.width; }},
      {"distinct_paths", "distinct optimal paths left per task", [](const Diagnostics& d) { return d.distinct_paths; }}};
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f",
                           "#bcbd22", "#17becf"};
  // the users in the grid's order, each with its arms
  std::vector<std::pair<std::string, std::vector<std::size_t>>> users;
  for (std::size_t a = 0; a < r.arms.size(); ++a) {
    auto it = std::find_if(users.begin(), users.end(), [&](const auto& u) { return u.first == r.arms[a].user; });
    if (it == users.end()) it = users.insert(users.end(), {r.arms[a].user, {}});
    it->second.push_back(a);
  }
  std::vector<std::string> scripts;
  for (const auto& [user, arms] : users) {
    for (const Panel& p : panels) {
      std::string plot;
      for (std::size_t i = 0; i < arms.size(); ++i) {
        const std::size_t a = arms[i];
        const std::string data = std::string(p.file) + "_" + std::to_string(a) + ".dat";
        write_file(dir / data, "# iteration mean lower upper (95% t-interval over participants), " + r.arms[a].name() +
                                   "\n" + curve(r, a, iterations, p.get));
        const std::string colour = colours[i % 10];
        const std::string dash = i < 10 ? "" : " dt 2";
        plot += std::string(plot.empty() ? "plot " : ", \\\n     ") + "'" + data +
                "' using 1:3:4 with filledcurves lc rgb '" + colour + "' fs transparent solid 0.12 notitle, '" + data +
                "' using 1:2 with linespoints pt 7 ps 0.5" + dash + " lc rgb '" + colour + "' title '" +
                r.arms[a].policy + "/" + r.arms[a].learner + "'";
      }
      const std::string name = std::string(p.file) + "_" + user;
      write_file(dir / (name + ".gp"), std::string("# ") + p.label + " against the iteration, user " + user +
                                           ": mean and 95% CI per arm\nreset\nset terminal pngcairo size 900,560 "
                                           "font ',10'\nset output '" + name +
                                           ".png'\nset title 'user " + user +
                                           "'\nset xlabel 'iteration (answers given)'\nset ylabel '" + p.label +
                                           "'\nset grid\nset key outside right top\n" + plot + "\n");
      scripts.push_back(name + ".gp");
    }

    // the paper's Fig. 9 kind: the initial and the final task time ratio of each arm's participants
    std::string plot;
    std::string tics;
    for (std::size_t i = 0; i < arms.size(); ++i) {
      const std::size_t a = arms[i];
      const double x = 1.0 + 2.0 * static_cast<double>(i);
      const auto initial = per_participant(r, a, [](const ArmRun& run) { return run.row.time_ratio_task_initial; });
      const auto final_v = per_participant(r, a, [](const ArmRun& run) { return run.row.time_ratio_task_final; });
      write_file(dir / ("fig9_initial_" + std::to_string(a) + ".dat"), violin(initial, x - 0.45));
      write_file(dir / ("fig9_final_" + std::to_string(a) + ".dat"), violin(final_v, x + 0.45));
      plot += std::string(plot.empty() ? "plot " : ", \\\n     ") + "'fig9_initial_" + std::to_string(a) +
              ".dat' with filledcurves closed lc rgb '#d62728' " + (i == 0 ? "title 'initial'" : "notitle") +
              ", 'fig9_final_" + std::to_string(a) + ".dat' with filledcurves closed lc rgb '#1f77b4' " +
              (i == 0 ? "title 'final'" : "notitle");
      tics += std::string(tics.empty() ? "" : ", ") + "'" + r.arms[a].policy + "/" + r.arms[a].learner + "' " +
              fmt("%.1f", x);
    }
    const std::string name = "fig9_time_ratio_" + user;
    write_file(dir / (name + ".gp"),
               "# the paper's Fig. 9 kind: task time ratios of the initial (red) and final (blue) specifications per "
               "arm, user " + user + "\nreset\nset terminal pngcairo size " +
                   std::to_string(std::max<std::size_t>(600, 130 * arms.size())) + ",560 font ',10'\nset output '" +
                   name + ".png'\nset title 'user " + user +
                   "'\nset ylabel 'task time ratio'\nset grid ytics\nset style fill transparent solid 0.5 border\n"
                   "set bmargin 6\nset xtics rotate by -30 (" + tics + ")\nset xrange [0:" +
                   fmt("%.1f", 2.0 * static_cast<double>(arms.size())) + "]\n" + plot + "\n");
    scripts.push_back(name + ".gp");
  }
  return run_gnuplot(dir.string(), scripts, note);
}

}  // namespace

std::string compare_log_file(std::uint64_t study_seed, int participant_index, const Arm& arm) {
  return "logs/s" + std::to_string(study_seed) + "/" + participant_name(participant_index) + "/" + arm_file(arm) +
         ".jsonl";
}

CompareOptions default_compare_options() {
  CompareOptions o;
  o.policies = policy_names();
  o.learners = {"feasible", "bayes"};
  o.users = {"sim", "noisy", "rule"};
  o.session.diagnostics = 8;
  return o;
}

std::vector<Arm> compare_arms(const CompareOptions& o) {
  if (o.policies.empty() || o.learners.empty() || o.users.empty()) {
    throw InputError("compare: give at least one policy, one learner and one user (--policies, --learners, --users)");
  }
  for (const std::string& p : o.policies) checked_policy_name(p);
  for (const std::string& l : o.learners) parse_learner_model(l, "--learners");
  for (const std::string& u : o.users) {
    if (!is_simulated_user(u)) {
      throw InputError("compare: unknown user '" + u + "'; use " + name_list(simulated_user_names()));
    }
  }
  // a policy that needs a posterior only with a learner that keeps one
  std::vector<Arm> arms;
  for (const std::string& p : o.policies) {
    for (const std::string& l : o.learners) {
      if (policy_needs_posterior(p) && parse_learner_model(l, "--learners") != LearnerModel::kBayes) continue;
      for (const std::string& u : o.users) arms.push_back({p, l, u});
    }
  }
  if (arms.empty()) {
    throw InputError("compare: no arm of the grid can run: the policies given need a posterior, which only "
                     "--learners bayes keeps");
  }
  return arms;
}

CompareResult run_compare(const CompareOptions& opt, const std::function<void(const std::string&)>& progress) {
  // the options and the folder
  CompareResult result;
  result.arms = compare_arms(opt);
  if (opt.participants < 1) throw InputError("compare: --participants must be at least 1");
  if (opt.seeds < 1) throw InputError("compare: --seeds must be at least 1");
  if (opt.jobs < 1) throw InputError("compare: --jobs must be at least 1");
  if (!(opt.beta > 0.0)) throw InputError("compare: --beta must be positive [1/s]");
  if (opt.out_dir.empty()) throw InputError("compare: --out DIR is required");
  if (!opt.reference.empty()) {
    const auto it = std::find_if(result.arms.begin(), result.arms.end(), [&](const Arm& a) {
      return a.policy + "/" + a.learner == opt.reference;
    });
    if (it == result.arms.end()) {
      throw InputError("compare: --reference " + opt.reference + " is not a method of the grid; give policy/learner (e.g. " +
                       result.arms.front().policy + "/" + result.arms.front().learner +
                       "): each arm is tested against that method on the same user");
    }
    result.reference = static_cast<std::size_t>(it - result.arms.begin());
  }
  const fs::path out(opt.out_dir);
  std::vector<std::string> subs{"logs", "rules"};
  if (opt.plots && opt.shard.whole()) subs.push_back("plots");
  create_output_folders(opt.out_dir, subs, "compare");

  // the world, its graph and the unconstrained baseline, shared by every session
  const planner::Scenario base = load_base_scenario(opt.world_path, opt.lattice, opt.eps);
  planner::MetricsOptions mopt;
  mopt.threads = opt.jobs;
  mopt.global = opt.global_metrics;
  const planner::MetricsBaseline baseline = planner::compute_baseline(base.graph(), mopt);

  // every (seed, participant, arm) of this shard, each into its own slot
  const std::size_t n_arms = result.arms.size();
  const std::size_t all = static_cast<std::size_t>(opt.seeds) * static_cast<std::size_t>(opt.participants) * n_arms;
  std::vector<std::size_t> mine;
  for (std::size_t u = 0; u < all; ++u) {
    if (opt.shard.has(u)) mine.push_back(u);
  }
  const std::size_t total = mine.size();
  result.runs.resize(total);
  std::atomic<std::size_t> next{0};
  std::mutex report;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const std::size_t i = next++;
      if (i >= total) break;
      const std::size_t u = mine[i];
      const std::size_t arm = u % n_arms;
      const int participant = static_cast<int>((u / n_arms) % static_cast<std::size_t>(opt.participants));
      const int seed_index = static_cast<int>(u / n_arms / static_cast<std::size_t>(opt.participants));
      const Arm& a = result.arms[arm];
      try {
        SimulatedSessionOptions s;
        s.study_seed = opt.seed + static_cast<std::uint64_t>(seed_index);
        s.index = participant;
        s.session = opt.session;
        s.session.policy.name = a.policy;
        s.session.learner.model = parse_learner_model(a.learner, "--learners");
        if (s.session.diagnostics < 1) s.session.diagnostics = 8;
        s.user = a.user;
        s.beta = opt.beta;
        s.global_metrics = opt.global_metrics;
        const std::string seed_dir = "s" + std::to_string(s.study_seed);
        const std::string name = participant_name(participant);
        fs::create_directories(out / "logs" / seed_dir / name);
        fs::create_directories(out / "rules" / seed_dir);
        s.rules_file = (out / "rules" / seed_dir / (name + ".yaml")).string();
        s.rules_label = "rules/" + seed_dir + "/" + name + ".yaml";
        s.log_path = (out / compare_log_file(s.study_seed, participant, a)).string();
        s.resume = opt.resume;
        s.ended_only = opt.ended_only;
        const SimulatedSessionResult r = run_simulated_session(base, baseline, s);
        ArmRun& run = result.runs[i];
        run.seed_index = seed_index;
        run.study_seed = s.study_seed;
        run.participant = participant + 1;
        run.arm = arm;
        run.row = r.row;
        run.diagnostics = with_start(r.report);
      } catch (...) {
        std::lock_guard lock(report);
        if (!error) error = std::current_exception();
        next = total;
        break;
      }
      if (progress) {
        const ArmRun& run = result.runs[i];
        std::lock_guard lock(report);
        progress("seed " + std::to_string(run.study_seed) + " " + participant_name(participant) + " " + a.name() +
                 ": " + std::to_string(run.row.iterations) + " iterations, regret " +
                 fmt("%.3f", run.row.hidden_cost_excess_initial) + " initial, " +
                 fmt("%.3f", run.row.hidden_cost_excess_no_learning) + " no learning, " +
                 fmt("%.3f", run.row.hidden_cost_excess_final) + " final, alpha_all " + fmt("%.2f", run.row.alpha_all));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < opt.jobs && static_cast<std::size_t>(t) < total; ++t) {
    threads.emplace_back([&] {
      work();
      release_thread_lp_memory();
    });
  }
  work();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  // the outputs; a shard writes its rows and its manifest, the merge the rest (learning/shards.h)
  if (!opt.shard.whole()) {
    write_file(out / "arms.csv", compare_arms_csv(result));
    std::vector<std::string> units;
    for (const ArmRun& run : result.runs) {
      units.push_back(compare_log_file(run.study_seed, run.participant - 1, result.arms[run.arm]));
    }
    write_compare_shard_manifest(opt, units);
    return result;
  }
  const std::string title = "aplnav compare: " + std::to_string(n_arms) + " arms x " +
                            std::to_string(opt.participants) + " participants x " + std::to_string(opt.seeds) +
                            " seed(s) from " + std::to_string(opt.seed) + " on " + base.world().name + ", " +
                            std::to_string(opt.session.iterations) + " iterations, L' = " +
                            (opt.session.sample > 0 ? std::to_string(opt.session.sample) : std::string("all tasks"));
  result.table = compare_table(result, title);
  write_file(out / "long.csv", compare_long_csv(result));
  write_file(out / "arms.csv", compare_arms_csv(result));
  write_file(out / "table.txt", result.table);
  if (opt.plots) result.plotted = write_plots(result, opt.session.iterations, out / "plots", result.plot_note);
  return result;
}

std::string compare_long_csv(const CompareResult& r) {
  std::string s = "seed,participant,policy,learner,user,iteration,regret,time_ratio_task,alpha_all,width,distinct_paths\n";
  for (const ArmRun& run : r.runs) {
    const Arm& a = r.arms[run.arm];
    for (const Diagnostics& d : run.diagnostics) {
      s += std::to_string(run.study_seed) + "," + std::to_string(run.participant) + "," + a.policy + "," + a.learner +
           "," + a.user + "," + std::to_string(d.iteration) + "," + csv_num(d.regret) + "," +
           csv_num(d.time_ratio_task) + "," + csv_num(d.alpha_all) + "," + csv_num(d.width) + "," +
           csv_num(d.distinct_paths) + "\n";
    }
  }
  return s;
}

std::string compare_arms_csv(const CompareResult& r) {
  std::vector<ParticipantRow> rows;
  for (const ArmRun& run : r.runs) rows.push_back(run.row);
  const std::string study = participants_csv(rows);
  // the study's columns, each line led by the seed and the arm
  std::string s;
  std::size_t pos = 0;
  std::size_t line = 0;
  while (pos < study.size()) {
    const std::size_t end = study.find('\n', pos);
    const std::string text = study.substr(pos, end - pos);
    if (line == 0) {
      s += "study_seed,policy,learner,user," + text + "\n";
    } else {
      const ArmRun& run = r.runs[line - 1];
      const Arm& a = r.arms[run.arm];
      s += std::to_string(run.study_seed) + "," + a.policy + "," + a.learner + "," + a.user + "," + text + "\n";
    }
    pos = end + 1;
    ++line;
  }
  return s;
}

std::string compare_table(const CompareResult& r, const std::string& title) {
  std::string s = title + "\n";
  s += "mean [95% t-interval] over participants (seeds averaged first); regret = hidden-cost excess of a "
       "specification's paths over the participant's own best paths, under the participant's own cost\n\n";

  // per arm: the final specification's figures
  s += pad("arm", 34) + pad("final regret", 26) + pad("time ratio, task", 26) + pad("entropy ratio", 26) +
       pad("alpha_all", 24) + "alpha_tasks\n";
  for (std::size_t a = 0; a < r.arms.size(); ++a) {
    s += pad(r.arms[a].name(), 34) +
         pad(mean_ci(per_participant(r, a, [](const ArmRun& x) { return x.row.hidden_cost_excess_final; })), 26) +
         pad(mean_ci(per_participant(r, a, [](const ArmRun& x) { return x.row.time_ratio_task_final; })), 26) +
         pad(mean_ci(per_participant(r, a, [](const ArmRun& x) { return x.row.entropy_ratio_final; })), 26) +
         pad(mean_ci(per_participant(r, a, [](const ArmRun& x) { return x.row.alpha_all; }), "%.2f"), 24) +
         mean_ci(per_participant(r, a, [](const ArmRun& x) { return x.row.alpha_tasks; }), "%.2f") + "\n";
  }

  // the baselines of each arm's sessions, and what learning added to the final rule on its own
  s += "\nbaselines                          regret: initial   no-learning  final    | task time ratio: initial  "
       "no-learning  final   w*-optimal | learning gain (final - no-learning regret): mean, Wilcoxon p, d_z\n";
  for (std::size_t a = 0; a < r.arms.size(); ++a) {
    auto col = [&](double (*get)(const ArmRun&)) { return per_participant(r, a, get); };
    const auto ri = col([](const ArmRun& x) { return x.row.hidden_cost_excess_initial; });
    const auto rn = col([](const ArmRun& x) { return x.row.hidden_cost_excess_no_learning; });
    const auto rf = col([](const ArmRun& x) { return x.row.hidden_cost_excess_final; });
    const auto ti = col([](const ArmRun& x) { return x.row.time_ratio_task_initial; });
    const auto tn = col([](const ArmRun& x) { return x.row.time_ratio_task_no_learning; });
    const auto tf = col([](const ArmRun& x) { return x.row.time_ratio_task_final; });
    const auto tw = col([](const ArmRun& x) { return x.row.time_ratio_task_w_star; });
    std::string gain = "n/a";
    if (rn.size() == rf.size() && !rf.empty()) {
      const WilcoxonTest w = wilcoxon_signed_rank(rn, rf);
      gain = fmt("%+.3f", summarize(rf).mean - summarize(rn).mean) + ", p " + p_value(w.p_two_sided) + ", d_z " +
             fmt("%+.2f", cohens_dz(rn, rf));
    }
    s += pad("  " + r.arms[a].name(), 43) + pad(fmt("%.3f", summarize(ri).mean), 10) +
         pad(fmt("%.3f", summarize(rn).mean), 13) + pad(fmt("%.3f", summarize(rf).mean), 9) + "| " +
         pad(fmt("%.3f", summarize(ti).mean), 26) + pad(fmt("%.3f", summarize(tn).mean), 13) +
         pad(fmt("%.3f", summarize(tf).mean), 8) + pad(fmt("%.3f", summarize(tw).mean), 11) + "| " + gain + "\n";
  }

  // against the reference method on the same user, paired by participant, Holm-corrected over all
  // the comparisons (regrets under different users' costs are different measures, never compared)
  const Arm& ref_arm = r.arms[r.reference];
  s += "\nagainst the reference method " + ref_arm.policy + "/" + ref_arm.learner +
       " on the same user (final regret, paired by participant): difference, Wilcoxon signed-rank p (two-sided), "
       "Holm-adjusted p over all comparisons, Cohen's d_z\n";
  auto regret_of = [&](std::size_t a) {
    return per_participant(r, a, [](const ArmRun& x) { return x.row.hidden_cost_excess_final; });
  };
  std::vector<std::pair<std::size_t, std::size_t>> others;  // (arm, its reference)
  std::vector<double> ps;
  for (std::size_t a = 0; a < r.arms.size(); ++a) {
    std::size_t ref = r.arms.size();
    for (std::size_t b = 0; b < r.arms.size(); ++b) {
      if (r.arms[b].policy == ref_arm.policy && r.arms[b].learner == ref_arm.learner && r.arms[b].user == r.arms[a].user)
        ref = b;
    }
    if (ref == r.arms.size() || ref == a) continue;
    const auto base = regret_of(ref), v = regret_of(a);
    others.push_back({a, ref});
    ps.push_back(v.size() == base.size() ? wilcoxon_signed_rank(base, v).p_two_sided
                                         : std::numeric_limits<double>::quiet_NaN());
  }
  const std::vector<double> adjusted = holm_adjust(ps);
  for (std::size_t i = 0; i < others.size(); ++i) {
    const auto [a, ref] = others[i];
    const auto base = regret_of(ref), v = regret_of(a);
    const double diff = v.size() == base.size() && !v.empty() ? summarize(v).mean - summarize(base).mean
                                                             : std::numeric_limits<double>::quiet_NaN();
    s += "  " + pad(r.arms[a].name(), 34) + pad(fmt("%+.3f", diff), 10) + pad("p " + p_value(ps[i]), 12) +
         pad("Holm p " + p_value(adjusted[i]), 16) + "d_z " +
         fmt("%+.2f", v.size() == base.size() ? cohens_dz(base, v) : std::nan("")) + "\n";
  }
  if (others.empty()) s += "  (no other method on the same user: nothing to compare with)\n";
  return s;
}

}  // namespace aplnav::learning
