// `aplnav learn` (one learning session with a simulated or terminal user, logged, resumable) and
// `aplnav study` (the synthetic replication of the paper's study).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/flags.h"
#include "learning/learn.h"
#include "learning/name_list.h"
#include "learning/session_log.h"
#include "learning/shards.h"
#include "learning/study.h"
#include "learning/users.h"
#include "render/session_images.h"
#include "worlds/errors.h"

namespace aplnav::app {
namespace {

using namespace aplnav::learning;

// Flags of `aplnav learn`.
struct LearnFlags {
  ScenarioFlags scenario;
  SessionFlags session;
  std::string user;
  std::string log;
  std::string resume;
  int jobs = 2;
  double beta = 1.0;
  std::string hidden;
  bool no_global = false;
  std::string images;  // folder for each query's image (render/), "" for none
};

// Flags of `aplnav study`.
struct StudyFlags {
  ScenarioFlags scenario;
  SessionFlags session;
  int participants = 31;
  std::string user = "sim";
  double beta = 1.0;
  int jobs = 2;
  std::string out;
  bool no_global = false;
  bool no_plots = false;
  std::string shard;   // "I/N"
  bool resume = false;
};

struct StudyMergeFlags {
  std::string out;
  std::vector<std::string> shards;
  int jobs = 2;
  bool no_plots = false;
};

// A simulated user that prints each answer as it gives it.
class ReportingUser : public User {
 public:
  explicit ReportingUser(User& inner) : inner_(&inner) {}
  Choice choose(const Query& q, const Problem& p) override {
    const Choice c = inner_->choose(q, p);
    std::printf("iteration %2d  %-28s current %7.1f s, alternative %7.1f s (violates %zu rules): %s\n",
                q.iteration + 1, p.task_name(q.task).c_str(), q.best.time_s, q.alternative.time_s,
                p.violated_rules(q.alternative).size(), c == Choice::kAlternative ? "alternative" : "current");
    std::fflush(stdout);
    return c;
  }
  bool simulated() const override { return inner_->simulated(); }
  nlohmann::json describe() const override { return inner_->describe(); }
  const Eigen::VectorXd* hidden_weights() const override { return inner_->hidden_weights(); }
  std::optional<double> cost(const PathInfo& path, const Problem& problem) const override {
    return inner_->cost(path, problem);
  }
  bool linear_cost() const override { return inner_->linear_cost(); }

 private:
  User* inner_;
};

void print_report(const SessionReport& r, const std::string& log) {
  std::printf("\n%d iterations%s, %d alternatives accepted (alpha_all %.2f, alpha_tasks %.2f), %d inconsistent "
              "answers set aside\n",
              r.iterations, r.converged ? " (converged)" : "", r.accepted, r.alpha_all, r.alpha_tasks, r.inconsistent);
  std::printf("                     initial    final\n");
  std::printf("time ratio, task     %7.3f  %7.3f\n", r.initial.time_ratio_task, r.final_spec.time_ratio_task);
  std::printf("time ratio, global   %7.3f  %7.3f\n", r.initial.time_ratio_global, r.final_spec.time_ratio_global);
  std::printf("entropy ratio        %7.3f  %7.3f\n", r.initial.entropy_ratio, r.final_spec.entropy_ratio);
  // w* in F is said for the users whose w* is in the learner's units (sim, noisy)
  if (r.has_hidden && r.final_record["hidden"].contains("w_star_in_final_space"))
    std::printf("hidden-cost excess   %6.1f%%  %6.1f%%   (w* %s the final feasible space)\n", 100 * r.hidden_excess_initial,
                100 * r.hidden_excess_final, r.hidden_in_final_space ? "in" : "outside");
  else if (r.has_hidden)
    std::printf("hidden-cost excess   %6.1f%%  %6.1f%%   (the user's own cost, against %s)\n", 100 * r.hidden_excess_initial,
                100 * r.hidden_excess_final, r.hidden_reference_exact ? "its optimal paths" : "the best of candidates");
  // the final rule with zero answers: what the specification would have become without learning
  std::printf("no-learning baseline: time ratio, task %.3f", r.no_learning.time_ratio_task);
  if (r.has_hidden) std::printf("; hidden-cost excess %.1f%%", 100 * r.hidden_excess_no_learning);
  std::printf("\n");
  if (r.final_record.contains("posterior")) {
    const nlohmann::json& p = r.final_record["posterior"];
    std::printf("posterior: spread %.3f after %d answers; w_final by the %s rule", p.value("spread", 0.0),
                p.value("answers", 0), p.value("final_rule", std::string()).c_str());
    if (p.contains("answers_kept")) std::printf(" (over the %d answers the best-explaining sample agrees with)", p.value("answers_kept", 0));
    std::printf("\n");
  }
  std::printf("log: %s (w_final in its last record)\n", log.c_str());
}

int run_learn(const LearnFlags& f, const CLI::App& cmd) {
  const bool resume = !f.resume.empty();
  PreparedSession setup = [&] {
    if (resume) {
      // every setting comes from the log's header
      std::vector<std::string> fixed = {"--world", "--rules", "--user", "--log", "--beta", "--hidden", "--lattice",
                                        "--radius", "--v-max", "--connectivity", "--eps", "--snap-tolerance", "--no-global"};
      for (const std::string& flag : session_flag_names()) fixed.push_back(flag);
      for (const std::string& flag : fixed) {
        if (cmd.count(flag) > 0) throw InputError("--resume takes every setting from the log's header; drop " + flag);
      }
      return prepare_resumed_session(f.resume, f.jobs, std::cin, std::cout);
    }
    if (f.user.empty()) {
      throw InputError("aplnav learn: --user " + name_list(simulated_user_names()) +
                       " or terminal is required (or --resume LOG)");
    }
    LearnRequest r;
    r.scenario = scenario_options(f.scenario);
    r.user = f.user;
    r.beta = f.beta;
    r.hidden = f.hidden;
    r.options = session_options(f.session);
    r.options.jobs = f.jobs;
    r.global_metrics = !f.no_global;
    r.log_path = f.log;
    return prepare_session(r, std::cin, std::cout);
  }();
  print_warnings(setup.scenario);
  const SessionOptions& options = setup.options;

  // the session
  const PlannerProblem& problem = *setup.problem;
  // the bayes learner is named; the paper's is not, so the default headline stays as it was
  std::string learner;
  if (options.learner.bayes()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ", learner bayes (beta %g 1/s, %s prior, %d samples, final %s)",
                  options.learner.posterior.beta, to_string(options.learner.posterior.prior),
                  options.learner.posterior.samples, to_string(options.learner.final_rule));
    learner = buf;
  }
  std::printf("%s session on %s: %d rules, %d constraints, %d tasks, policy %s%s, up to %d iterations, L' = %s%s\n",
              resume ? "resuming the" : "a new", setup.scenario.world().name.c_str(),
              static_cast<int>(setup.scenario.rules().rules.size()),
              problem.dim(), problem.num_tasks(), options.policy.name.c_str(), learner.c_str(), options.iterations,
              options.sample > 0 ? std::to_string(options.sample).c_str() : "all tasks",
              setup.user->simulated() ? "" : "\n(type 1 to keep the current path, 2 for the alternative)");
  RunOptions run;
  // each query's image as it is asked, and its path for whoever answers
  std::unique_ptr<render::QueryImageWriter> images;
  if (!f.images.empty()) {
    images = std::make_unique<render::QueryImageWriter>(setup.scenario, problem, f.images);
    run.on_query = [&images](const Query& q) {
      std::printf("query image: %s\n", images->write(q).c_str());
      std::fflush(stdout);
    };
  }
  // a simulated user's answers are printed as they are given
  std::unique_ptr<User> reporting;
  if (setup.user->simulated()) reporting = std::make_unique<ReportingUser>(*setup.user);
  const SessionReport report = run_prepared_session(setup, reporting ? *reporting : *setup.user, run);
  print_report(report, setup.log_path);
  return 0;
}

// What a whole study wrote (a run or a merge).
void print_study_files(const StudyResult& r, const std::string& out, bool plots) {
  std::printf("wrote %s/participants.csv, %s/results.txt, %s/logs/, %s/rules/\n", out.c_str(), out.c_str(),
              out.c_str(), out.c_str());
  if (!plots) return;
  if (r.plotted) std::printf("plots: %s/plots/fig7_time_ratio.png, %s/plots/fig8_time_entropy.png\n", out.c_str(), out.c_str());
  else std::printf("plots: not drawn: %s\n", r.plot_note.c_str());
}

int run_study_command(const StudyFlags& f) {
  if (f.out.empty()) throw InputError("aplnav study: --out DIR is required (the folder for the study's files)");
  StudyOptions o;
  o.world_path = f.scenario.world;
  o.lattice = scenario_options(f.scenario).lattice;
  o.eps = f.scenario.eps;
  o.participants = f.participants;
  o.session = session_options(f.session);
  o.user = f.user;
  o.beta = f.beta;
  o.jobs = f.jobs;
  o.out_dir = f.out;
  o.plots = !f.no_plots;
  o.global_metrics = !f.no_global;
  if (!f.shard.empty()) o.shard = parse_shard(f.shard, "--shard");
  o.resume = f.resume;
  const StudyResult r = run_study(o, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  if (!o.shard.whole()) {
    std::printf("\nshard %s: %zu of %d participants; wrote %s/participants.csv, %s/shard.json, %s/logs/, %s/rules/\n"
                "merge the shards with: aplnav study merge OUT SHARD_DIR...\n",
                o.shard.name().c_str(), r.rows.size(), o.participants, f.out.c_str(), f.out.c_str(), f.out.c_str(),
                f.out.c_str());
    return 0;
  }
  std::printf("\n%s\n", r.table.c_str());
  print_study_files(r, f.out, o.plots);
  return 0;
}

int run_study_merge(const StudyMergeFlags& f) {
  const StudyResult r = merge_study(f.out, f.shards, f.jobs, !f.no_plots);
  std::printf("merged %zu shard(s), %zu participants\n\n%s\n", f.shards.size(), r.rows.size(), r.table.c_str());
  print_study_files(r, f.out, !f.no_plots);
  return 0;
}

}  // namespace

void add_learn_commands(CLI::App& app, Action& action) {
  // learn
  auto lf = std::make_shared<LearnFlags>();
  CLI::App* l = app.add_subcommand("learn", "Revise a specification by active preference learning (one session, "
                                            "JSON Lines log, resumable)");
  ScenarioFlagSet learn_set;
  learn_set.session = false;  // --log and --resume name its own log
  add_scenario_flags(l, lf->scenario, learn_set);
  l->add_option("--user", lf->user, "Who answers: a simulated user (" + name_list(simulated_user_names()) +
                                        "; sim: linear in hidden w*, noisy: Boltzmann) or terminal (you)");
  add_session_flags(l, lf->session, "Query budget", "Seed of L', the random policy, the noisy user and drawn hidden weights");
  l->add_option("--log", lf->log, "Session log to write (JSON Lines; must not exist)");
  l->add_option("--resume", lf->resume, "Continue an interrupted session log where it stopped");
  l->add_option("--jobs", lf->jobs, "Threads for Algorithm 3 and the metrics")->capture_default_str();
  l->add_option("--beta", lf->beta, "Rationality of the noisy user [1/s]")->capture_default_str();
  l->add_option("--hidden", lf->hidden,
                "Hidden weights w* of a simulated user as a weights file {\"weights\": {id: value}} (default: drawn "
                "from the study's distribution with --seed)");
  l->add_flag("--no-global", lf->no_global, "Skip the global time ratio (one search per vertex)");
  l->add_option("--images", lf->images, "Write each query's image (render/) into this folder as it is asked");
  l->callback([lf, l, &action] { action = [lf, l] { return run_learn(*lf, *l); }; });

  // study
  auto sf = std::make_shared<StudyFlags>();
  CLI::App* s = app.add_subcommand("study", "Run the synthetic study: simulated participants, sessions, the results "
                                            "table, CSV, logs and plots");
  ScenarioFlagSet study_set;
  study_set.rules = false;    // every participant draws their own
  study_set.session = false;
  add_scenario_flags(s, sf->scenario, study_set);
  s->add_option("--participants", sf->participants, "Number of simulated participants")->capture_default_str();
  s->add_option("--user", sf->user, "The simulated participants: " + name_list(simulated_user_names()) +
                                        " (sim: linear in hidden w*, noisy: Boltzmann)")
      ->capture_default_str();
  s->add_option("--beta", sf->beta, "Rationality of noisy users [1/s]")->capture_default_str();
  add_session_flags(s, sf->session, "Query budget per participant", "Seed of the whole study");
  s->add_option("--jobs", sf->jobs, "Participants run in parallel")->capture_default_str();
  s->add_option("--out", sf->out, "Folder for participants.csv, results.txt, logs/, rules/ and plots/ (required)");
  s->add_flag("--no-global", sf->no_global, "Skip the global time ratio (the slowest metric)");
  s->add_flag("--no-plots", sf->no_plots, "Do not write or draw the plots");
  s->add_option("--shard", sf->shard, "Run only shard I of N (I/N, 0 <= I < N): participants i with i mod N = I, "
                                      "into --out with shard.json; merge with aplnav study merge");
  s->add_flag("--resume", sf->resume, "Continue the sessions in --out: ended ones are read, cut ones resumed");
  auto mf = std::make_shared<StudyMergeFlags>();
  CLI::App* m = s->add_subcommand("merge", "Merge the folders of aplnav study --shard I/N into the whole study's "
                                           "files (the same as one machine's run)");
  m->add_option("out", mf->out, "Folder for the merged study")->required();
  m->add_option("shards", mf->shards, "The shards' folders")->required();
  m->add_option("--jobs", mf->jobs, "Threads reading the logs back")->capture_default_str();
  m->add_flag("--no-plots", mf->no_plots, "Do not write or draw the plots");
  m->callback([mf, &action] { action = [mf] { return run_study_merge(*mf); }; });
  s->require_subcommand(0, 1);  // `aplnav study export` (app/serve_commands.cc) exports a real study
  s->callback([sf, s, &action] {
    if (s->get_subcommands().empty()) action = [sf] { return run_study_command(*sf); };
  });
}

}  // namespace aplnav::app
