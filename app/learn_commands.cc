// `aplnav learn` (one learning session with a simulated or terminal user, logged, resumable) and
// `aplnav study` (the synthetic replication of the paper's study).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "learning/participants.h"
#include "learning/planner_problem.h"
#include "learning/random.h"
#include "learning/session_log.h"
#include "learning/study.h"
#include "learning/users.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/metrics.h"
#include "planner/rules.h"
#include "render/session_images.h"
#include "worlds/input_error.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;
using namespace aplnav::learning;

// Flags of `aplnav learn`.
struct LearnFlags {
  std::string world;
  std::string rules;
  std::string user;
  std::string policy = "minvertex";
  int iterations = 20;
  std::string sample = "5";
  std::uint64_t seed = 1;
  std::string log;
  std::string resume;
  int jobs = 2;
  int k = 1;
  int i_max = 50;
  double beta = 1.0;
  std::string hidden;
  double lattice_m = 1.0;
  double radius_m = 0.3;
  double v_max_mps = 1.0;
  int connectivity = 16;
  double eps = 0.01;
  bool no_global = false;
  std::string images;  // folder for each query's image (render/), "" for none
};

// Flags of `aplnav study`.
struct StudyFlags {
  std::string world;
  int participants = 31;
  std::string policy = "minvertex";
  std::string user = "sim";
  double beta = 1.0;
  int iterations = 20;
  std::string sample = "5";
  std::uint64_t seed = 1;
  int jobs = 2;
  int k = 1;
  int i_max = 50;
  std::string out;
  double lattice_m = 1.0;
  double radius_m = 0.3;
  double v_max_mps = 1.0;
  int connectivity = 16;
  double eps = 0.01;
  bool no_global = false;
  bool no_plots = false;
};

// --sample: "all" or a positive count.
int parse_sample(const std::string& s) {
  if (s == "all") return 0;
  try {
    std::size_t used = 0;
    const int n = std::stoi(s, &used);
    if (used == s.size() && n >= 1) return n;
  } catch (const std::exception&) {
  }
  throw InputError("--sample " + s + ": expected a positive number of tasks (the study used 5) or 'all'");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the rules file (missing?)");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json lattice_json(const planner::LatticeOptions& o) {
  return {{"spacing_m", o.spacing_m}, {"robot_radius_m", o.robot_radius_m}, {"v_max_mps", o.v_max_mps},
          {"connectivity", o.connectivity}};
}

planner::LatticeOptions lattice_from_json(const nlohmann::json& j) {
  planner::LatticeOptions o;
  try {
    o.spacing_m = j.at("spacing_m").get<double>();
    o.robot_radius_m = j.at("robot_radius_m").get<double>();
    o.v_max_mps = j.at("v_max_mps").get<double>();
    o.connectivity = j.at("connectivity").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("session header: context.lattice is incomplete: ") + e.what());
  }
  return o;
}

// Everything a session runs on, kept alive together.
struct LearnSetup {
  World world;
  std::string world_path;
  std::string rules_yaml;
  std::string rules_path;
  planner::RuleSet rules;
  planner::LatticeGraph graph;
  planner::ConstraintSet constraints;
  planner::MetricsBaseline baseline;
  std::unique_ptr<PlannerProblem> problem;
};

std::unique_ptr<LearnSetup> load_learn_setup(const std::string& world_path, const std::string& rules_path,
                                             const std::string& rules_yaml, const planner::LatticeOptions& lattice,
                                             double eps, bool global, int jobs) {
  auto s = std::make_unique<LearnSetup>();
  s->world_path = world_path;
  s->world = load_world(world_path);
  s->rules_path = rules_path;
  s->rules_yaml = rules_yaml;
  s->rules = planner::parse_rules(rules_yaml, rules_path);
  s->graph = planner::build_lattice_graph(s->world, lattice);
  planner::ConstraintOptions co;
  co.eps = eps;
  s->constraints = planner::build_constraints(s->graph, s->rules, co);
  for (const auto& w : s->graph.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  for (const auto& w : s->constraints.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  planner::MetricsOptions mo;
  mo.threads = jobs;
  mo.global = global;
  s->baseline = planner::compute_baseline(s->graph, mo);
  s->problem = std::make_unique<PlannerProblem>(s->graph, s->constraints, s->baseline, mo);
  return s;
}

// A simulated user that prints each answer as it gives it.
class ReportingUser : public User {
 public:
  explicit ReportingUser(std::unique_ptr<User> inner) : inner_(std::move(inner)) {}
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

 private:
  std::unique_ptr<User> inner_;
};

void print_report(const SessionReport& r, const std::string& log) {
  std::printf("\n%d iterations%s, %d alternatives accepted (alpha_all %.2f, alpha_tasks %.2f), %d inconsistent "
              "answers set aside\n",
              r.iterations, r.converged ? " (converged)" : "", r.accepted, r.alpha_all, r.alpha_tasks, r.inconsistent);
  std::printf("                     initial    final\n");
  std::printf("time ratio, task     %7.3f  %7.3f\n", r.initial.time_ratio_task, r.final_spec.time_ratio_task);
  std::printf("time ratio, global   %7.3f  %7.3f\n", r.initial.time_ratio_global, r.final_spec.time_ratio_global);
  std::printf("entropy ratio        %7.3f  %7.3f\n", r.initial.entropy_ratio, r.final_spec.entropy_ratio);
  if (r.has_hidden)
    std::printf("hidden-cost excess   %6.1f%%  %6.1f%%   (w* %s the final feasible space)\n", 100 * r.hidden_excess_initial,
                100 * r.hidden_excess_final, r.hidden_in_final_space ? "in" : "outside");
  std::printf("log: %s (w_final in its last record)\n", log.c_str());
}

int run_learn(const LearnFlags& f, const CLI::App& cmd) {
  std::unique_ptr<LearnSetup> setup;
  SessionOptions options;
  std::unique_ptr<User> user;
  nlohmann::json context;
  std::string log_path;
  const bool resume = !f.resume.empty();
  if (f.jobs < 1) throw InputError("--jobs " + std::to_string(f.jobs) + ": give at least 1 thread");

  if (resume) {
    // every setting comes from the log's header
    for (const char* flag : {"--world", "--rules", "--user", "--policy", "--iterations", "--sample", "--seed", "--log",
                             "--k", "--i-max", "--beta", "--hidden", "--lattice", "--radius", "--v-max",
                             "--connectivity", "--eps", "--no-global"}) {
      if (cmd.count(flag) > 0)
        throw InputError(std::string("--resume takes every setting from the log's header; drop ") + flag);
    }
    log_path = f.resume;
    const nlohmann::json header = read_log_header(log_path);
    options = options_from_header(header);
    context = header.value("context", nlohmann::json::object());
    if (!context.contains("world") || !context.contains("rules_yaml") || !context.contains("lattice"))
      throw InputError("session log " + log_path + ":1: the header's context lacks world, rules_yaml or lattice; "
                       "it was not written by aplnav learn or aplnav study");
    setup = load_learn_setup(context["world"].get<std::string>(), context.value("rules", std::string("rules")),
                             context["rules_yaml"].get<std::string>(), lattice_from_json(context["lattice"]),
                             context.value("eps", 0.01), context.value("global_metrics", true), f.jobs);
    const nlohmann::json& u = header["user"];
    if (u.value("kind", "") == "terminal") user = std::make_unique<TerminalUser>(std::cin, std::cout);
    else user = user_from_json(u, setup->problem->dim());
  } else {
    // the flags
    if (f.user.empty()) throw InputError("aplnav learn: --user sim|noisy|terminal is required (or --resume LOG)");
    if (f.log.empty()) throw InputError("aplnav learn: --log FILE is required (or --resume LOG)");
    if (f.user != "sim" && f.user != "noisy" && f.user != "terminal")
      throw InputError("--user " + f.user + ": expected sim, noisy or terminal");
    log_path = f.log;
    options.policy.kind = policy_from_string(f.policy);
    options.policy.k = f.k;
    options.policy.i_max = f.i_max;
    options.iterations = f.iterations;
    options.sample = parse_sample(f.sample);
    options.seed = f.seed;

    // world and rules
    // absolute, so that --resume works from any folder
    const std::string world_path = fs::absolute(f.world.empty() ? default_world_dir() : f.world).lexically_normal().string();
    std::string rules_path = f.rules;
    if (rules_path.empty()) {
      rules_path = planner::default_rules_file(load_world(world_path).dir);
      if (rules_path.empty()) throw InputError("aplnav learn: --rules FILE is required: the world has no rules.yaml");
    }
    planner::LatticeOptions lo;
    lo.spacing_m = f.lattice_m;
    lo.robot_radius_m = f.radius_m;
    lo.v_max_mps = f.v_max_mps;
    lo.connectivity = f.connectivity;
    setup = load_learn_setup(world_path, rules_path, read_text(rules_path), lo, f.eps, !f.no_global, f.jobs);
    context = {{"world", world_path}, {"world_name", setup->world.name}, {"rules", rules_path},
               {"rules_yaml", setup->rules_yaml}, {"lattice", lattice_json(lo)}, {"eps", f.eps},
               {"global_metrics", !f.no_global}};

    // the user; a simulated one's hidden weights from a file or drawn as for study participants
    if (f.user == "terminal") {
      user = std::make_unique<TerminalUser>(std::cin, std::cout);
    } else {
      Eigen::VectorXd w_star;
      if (!f.hidden.empty()) {
        const std::vector<double> w = planner::weights_from_spec(setup->constraints, f.hidden);
        w_star = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
      } else {
        w_star = draw_hidden_weights(setup->problem->constraints(), 1.0, derive_seed(f.seed, 2));
      }
      if (f.user == "sim") user = std::make_unique<LinearUser>(w_star);
      else user = std::make_unique<BoltzmannUser>(w_star, f.beta, derive_seed(f.seed, 4));
    }
  }
  options.jobs = f.jobs;

  // the session
  const PlannerProblem& problem = *setup->problem;
  std::printf("%s session on %s: %d rules, %d constraints, %d tasks, policy %s, up to %d iterations, L' = %s%s\n",
              resume ? "resuming the" : "a new", setup->world.name.c_str(), static_cast<int>(setup->rules.rules.size()),
              problem.dim(), problem.num_tasks(), to_string(options.policy.kind), options.iterations,
              options.sample > 0 ? std::to_string(options.sample).c_str() : "all tasks",
              user->simulated() ? "" : "\n(type 1 to keep the current path, 2 for the alternative)");
  RunOptions run;
  run.log_path = log_path;
  run.resume = resume;
  run.sync = !user->simulated();
  // each query's image as it is asked, and its path for whoever answers
  std::unique_ptr<render::QueryImageWriter> images;
  if (!f.images.empty()) {
    images = std::make_unique<render::QueryImageWriter>(setup->world, setup->rules, setup->graph, problem, f.images);
    run.on_query = [&images](const Query& q) {
      std::printf("query image: %s\n", images->write(q).c_str());
      std::fflush(stdout);
    };
  }
  std::unique_ptr<User> shown = user->simulated() ? std::make_unique<ReportingUser>(std::move(user)) : std::move(user);
  const SessionReport report = run_session(problem, options, *shown, context, run);
  print_report(report, log_path);
  return 0;
}

int run_study_command(const StudyFlags& f) {
  if (f.out.empty()) throw InputError("aplnav study: --out DIR is required (the folder for the study's files)");
  StudyOptions o;
  o.world_path = f.world;
  o.lattice.spacing_m = f.lattice_m;
  o.lattice.robot_radius_m = f.radius_m;
  o.lattice.v_max_mps = f.v_max_mps;
  o.lattice.connectivity = f.connectivity;
  o.eps = f.eps;
  o.participants = f.participants;
  o.session.policy.kind = policy_from_string(f.policy);
  o.session.policy.k = f.k;
  o.session.policy.i_max = f.i_max;
  o.session.iterations = f.iterations;
  o.session.sample = parse_sample(f.sample);
  o.session.seed = f.seed;
  o.user = f.user;
  o.beta = f.beta;
  o.jobs = f.jobs;
  o.out_dir = f.out;
  o.plots = !f.no_plots;
  o.global_metrics = !f.no_global;
  const StudyResult r = run_study(o, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  std::printf("\n%s\n", r.table.c_str());
  std::printf("wrote %s/participants.csv, %s/results.txt, %s/logs/, %s/rules/\n", f.out.c_str(), f.out.c_str(),
              f.out.c_str(), f.out.c_str());
  if (o.plots) {
    if (r.plotted) std::printf("plots: %s/plots/fig7_time_ratio.png, %s/plots/fig8_time_entropy.png\n", f.out.c_str(), f.out.c_str());
    else std::printf("plots: not drawn: %s\n", r.plot_note.c_str());
  }
  return 0;
}

void add_lattice_flags(CLI::App* c, double& lattice, double& radius, double& vmax, int& conn, double& eps) {
  c->add_option("--lattice", lattice, "Lattice spacing [m]")->capture_default_str();
  c->add_option("--radius", radius, "Robot radius kept clear of obstacles [m]")->capture_default_str();
  c->add_option("--v-max", vmax, "Full speed [m/s]")->capture_default_str();
  c->add_option("--connectivity", conn, "Lattice neighbours per vertex, 8 or 16")->capture_default_str();
  c->add_option("--eps", eps, "eps of the reward lower bound -(1 - eps) t_min")->capture_default_str();
}

}  // namespace

void add_learn_commands(CLI::App& app, Action& action) {
  // learn
  auto lf = std::make_shared<LearnFlags>();
  CLI::App* l = app.add_subcommand("learn", "Revise a specification by active preference learning (one session, "
                                            "JSON Lines log, resumable)");
  l->add_option("--world", lf->world, "World folder or world.yaml (default: the embedded facility)");
  l->add_option("--rules", lf->rules, "rules.yaml of the specification (default: <world>/rules/typical.yaml)");
  l->add_option("--user", lf->user, "Who answers: sim (linear, hidden w*), noisy (Boltzmann) or terminal (you)");
  l->add_option("--policy", lf->policy, "minvertex (Algorithm 2), vertexsearch (Algorithm 1) or random")->capture_default_str();
  l->add_option("--iterations", lf->iterations, "Query budget")->capture_default_str();
  l->add_option("--sample", lf->sample, "Tasks in L' of Algorithm 3, or 'all' for the exact selection")->capture_default_str();
  l->add_option("--seed", lf->seed, "Seed of L', the random policy, the noisy user and drawn hidden weights")->capture_default_str();
  l->add_option("--log", lf->log, "Session log to write (JSON Lines; must not exist)");
  l->add_option("--resume", lf->resume, "Continue an interrupted session log where it stopped");
  l->add_option("--jobs", lf->jobs, "Threads for Algorithm 3 and the metrics")->capture_default_str();
  l->add_option("--k", lf->k, "Weights each policy call returns")->capture_default_str();
  l->add_option("--i-max", lf->i_max, "vertexSearch's maximum iterations (0: unlimited); draws of the random policy")
      ->capture_default_str();
  l->add_option("--beta", lf->beta, "Rationality of the noisy user [1/s]")->capture_default_str();
  l->add_option("--hidden", lf->hidden,
                "Hidden weights w* of a simulated user as a weights file {\"weights\": {id: value}} (default: drawn "
                "from the study's distribution with --seed)");
  add_lattice_flags(l, lf->lattice_m, lf->radius_m, lf->v_max_mps, lf->connectivity, lf->eps);
  l->add_flag("--no-global", lf->no_global, "Skip the global time ratio (one search per vertex)");
  l->add_option("--images", lf->images, "Write each query's image (render/) into this folder as it is asked");
  l->callback([lf, l, &action] { action = [lf, l] { return run_learn(*lf, *l); }; });

  // study
  auto sf = std::make_shared<StudyFlags>();
  CLI::App* s = app.add_subcommand("study", "Run the synthetic study: simulated participants, sessions, the results "
                                            "table, CSV, logs and plots");
  s->add_option("--world", sf->world, "World folder or world.yaml (default: the embedded facility)");
  s->add_option("--participants", sf->participants, "Number of simulated participants")->capture_default_str();
  s->add_option("--policy", sf->policy, "minvertex, vertexsearch or random")->capture_default_str();
  s->add_option("--user", sf->user, "sim (linear, hidden w*) or noisy (Boltzmann)")->capture_default_str();
  s->add_option("--beta", sf->beta, "Rationality of noisy users [1/s]")->capture_default_str();
  s->add_option("--iterations", sf->iterations, "Query budget per participant")->capture_default_str();
  s->add_option("--sample", sf->sample, "Tasks in L' of Algorithm 3, or 'all'")->capture_default_str();
  s->add_option("--seed", sf->seed, "Seed of the whole study")->capture_default_str();
  s->add_option("--jobs", sf->jobs, "Participants run in parallel")->capture_default_str();
  s->add_option("--k", sf->k, "Weights each policy call returns")->capture_default_str();
  s->add_option("--i-max", sf->i_max, "vertexSearch's maximum iterations (0: unlimited)")->capture_default_str();
  s->add_option("--out", sf->out, "Folder for participants.csv, results.txt, logs/, rules/ and plots/ (required)");
  add_lattice_flags(s, sf->lattice_m, sf->radius_m, sf->v_max_mps, sf->connectivity, sf->eps);
  s->add_flag("--no-global", sf->no_global, "Skip the global time ratio (the slowest metric)");
  s->add_flag("--no-plots", sf->no_plots, "Do not write or draw the plots");
  s->require_subcommand(0, 1);  // `aplnav study export` (app/serve_commands.cc) exports a real study
  s->callback([sf, s, &action] {
    if (s->get_subcommands().empty()) action = [sf] { return run_study_command(*sf); };
  });
}

}  // namespace aplnav::app
