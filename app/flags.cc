// The flag groups the commands share (see flags.h).
#include "app/flags.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "learning/name_list.h"
#include "learning/policy.h"
#include "learning/session.h"
#include "render/planner_drawing.h"
#include "worlds/errors.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace fs = std::filesystem;
namespace {

// the simulation steps the --timestep flag accepts [s]
constexpr double kMinTimestepS = 1e-5;
constexpr double kMaxTimestepS = 0.05;

// --snap-tolerance as given, if it is a distance.
// @throws InputError naming the flag.
double checked_snap_tolerance(double m) {
  if (!(m >= 0.0) || !std::isfinite(m)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "--snap-tolerance %g: give a distance >= 0 m (0: two lattice steps)", m);
    throw InputError(buf);
  }
  return m;
}

}  // namespace

void add_scenario_flags(CLI::App* cmd, ScenarioFlags& f, const ScenarioFlagSet& set) {
  cmd->add_option("--world", f.world, "World folder or world.yaml (default: the embedded facility)");
  if (set.rules) {
    cmd->add_option("--rules", f.rules,
                    "rules.yaml of traffic rules (default: <world>/rules.yaml, else <world>/rules/typical.yaml; "
                    "'none' for no rules)");
  }
  cmd->add_option("--lattice", f.lattice_m, "Lattice spacing [m]")->capture_default_str();
  if (set.robot) {
    if (set.shape) {
      cmd->add_option("--radius", f.radius_m, "Planner clearance [m] (default: sim: the robot's footprint radius + the tracker's cross-track bound; teleop: the footprint radius + 0.02)");
    }
    cmd->add_option("--v-max", f.v_max_mps, "Planned full speed [m/s] (default: min(1.0, 80% of the robot's top speed))");
  } else {
    cmd->add_option("--radius", f.radius_m, "Robot radius kept clear of obstacles [m]")->capture_default_str();
    cmd->add_option("--v-max", f.v_max_mps, "Full speed [m/s]; the slow parallel edge runs at half of it, or at a speed zone's factor")->capture_default_str();
  }
  if (set.shape) {
    cmd->add_option("--connectivity", f.connectivity, "Lattice neighbours per vertex, 8 or 16")->capture_default_str();
    cmd->add_option("--eps", f.eps, "eps of the reward lower bound -(1 - eps) t_min")->capture_default_str();
  }
  cmd->add_option("--snap-tolerance", f.snap_tolerance_m,
                  "How far [m] a task endpoint area's point of interest, or a point x,y given as --from/--to, may "
                  "lie from the graph vertex it snaps to (default 0: two lattice steps)");
  if (set.session) {
    const std::string names = set.session_alias ? std::string("--session,") + set.session_alias : "--session";
    cmd->add_option(names, f.session, set.session_help);
  }
}

planner::ScenarioOptions scenario_options(const ScenarioFlags& f, double robot_radius_m, double robot_top_speed_mps) {
  planner::ScenarioOptions o;
  o.world = f.world;
  o.rules_path = f.rules;
  o.lattice.spacing_m = f.lattice_m;
  o.lattice.connectivity = f.connectivity;
  // robot commands: a clearance and a speed the robot can hold while turning
  o.lattice.robot_radius_m = f.radius_m > 0 || robot_radius_m <= 0 ? f.radius_m : robot_radius_m + 0.02;
  o.lattice.v_max_mps = f.v_max_mps > 0 || robot_top_speed_mps <= 0 ? f.v_max_mps : std::min(1.0, 0.8 * robot_top_speed_mps);
  o.eps = f.eps;
  o.lattice.snap_tolerance_m = checked_snap_tolerance(f.snap_tolerance_m);
  return o;
}

planner::Scenario load_scenario(const ScenarioFlags& f, const CLI::App& cmd, std::optional<SessionInput>* session,
                                double robot_radius_m, double robot_top_speed_mps) {
  if (f.session.empty()) {
    planner::Scenario s = planner::Scenario::load(scenario_options(f, robot_radius_m, robot_top_speed_mps));
    print_warnings(s);
    return s;
  }

  // the session's world, rules, lattice and eps; a robot's own clearance and speed only when given
  learning::SessionLog log = learning::read_session_log(f.session);
  for (const char* flag : {"--rules", "--lattice", "--connectivity", "--eps"}) {
    if (cmd.count(flag) > 0) {
      throw InputError(std::string("--session takes the world, rules and lattice from the log; drop ") + flag);
    }
  }
  const bool robot = robot_radius_m > 0;
  for (const char* flag : {"--radius", "--v-max"}) {
    if (!robot && cmd.count(flag) > 0) {
      throw InputError(std::string("--session takes the world, rules and lattice from the log; drop ") + flag);
    }
  }
  planner::ScenarioOptions o = learning::session_scenario_options(log);
  if (robot && f.radius_m > 0) o.lattice.robot_radius_m = f.radius_m;
  if (robot && f.v_max_mps > 0) o.lattice.v_max_mps = f.v_max_mps;
  // the snap tolerance changes no vertex or edge, only which endpoints are accepted
  if (cmd.count("--snap-tolerance") > 0) o.lattice.snap_tolerance_m = checked_snap_tolerance(f.snap_tolerance_m);
  planner::Scenario s = learning::session_scenario(log, o);
  // --world names the same world when it loads from the same file (a folder, its world.yaml, a bare map)
  if (!f.world.empty() && fs::weakly_canonical(f.world) != fs::weakly_canonical(log.context.world) &&
      fs::weakly_canonical(load_world(f.world).source_file()) != fs::weakly_canonical(s.world().source_file())) {
    throw InputError("--session " + f.session + ": that session was learned on world " + log.context.world +
                     ", not " + f.world + "; drop --world or pass that world");
  }
  print_warnings(s);
  if (session) *session = SessionInput{std::move(log), s};
  return s;
}

WeightedScenario load_weighted_scenario(const ScenarioFlags& f, const std::string& weights, const CLI::App& cmd) {
  std::optional<SessionInput> session;
  planner::Scenario s = load_scenario(f, cmd, &session);
  if (!session) {
    planner::Weights w = s.weights(weights);
    return {std::move(s), std::move(w), weights};
  }
  if (cmd.count("--weights") > 0) throw InputError("--session gives the final weights w_final; drop --weights");
  planner::Weights w = session->final_weights();
  return {std::move(s), std::move(w), "final:" + f.session};
}

SessionInput load_session(const std::string& log_path) {
  learning::SessionLog log = learning::read_session_log(log_path);
  planner::Scenario s = learning::session_scenario(log);
  print_warnings(s);
  return SessionInput{std::move(log), std::move(s)};
}

void print_warnings(const planner::Scenario& scenario) {
  for (const std::string& w : scenario.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
}

std::string rules_label(const planner::Scenario& scenario) {
  return scenario.rules_path().empty() ? std::string("no rules") : scenario.rules_path();
}

void add_robot_flags(CLI::App* cmd, RobotFlags& f, bool with_packages) {
  cmd->add_option("--robot", f.robot, "Robot URDF (default: models/diffdrive/urdf/diffdrive.urdf)");
  if (with_packages) {
    cmd->add_option("--package", f.packages, "Register a package for package:// URIs: NAME=DIR (repeatable)");
    cmd->add_option("--package-path", f.package_path, "Add a folder to the package search path (repeatable)");
  }
  cmd->add_option("--wheel-speed-limit", f.wheel_speed_limit,
                  "Wheel speed limit [rad/s] for URDFs whose wheel joints give no <limit velocity>");
  cmd->add_option("--max-accel", f.max_accel, "Linear acceleration limit [m/s^2]")->capture_default_str();
}

models::DiffDriveRobot load_robot(const RobotFlags& f, std::string* urdf) {
  models::RobotLoadOptions ro;
  for (const auto& p : f.packages) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--package " + p + ": expected NAME=DIR, e.g. turtlebot3_description=/path/to/folder");
    }
    ro.packages.add_package(p.substr(0, eq), p.substr(eq + 1));
  }
  for (const auto& root : f.package_path) ro.packages.add_root(root);
  if (!(f.wheel_speed_limit >= 0) || !std::isfinite(f.wheel_speed_limit)) {
    throw InputError("--wheel-speed-limit " + std::to_string(f.wheel_speed_limit) +
                     ": give a positive wheel speed limit [rad/s] (0: none, the URDF's <limit velocity> must give it)");
  }
  ro.fallback_wheel_speed_radps = f.wheel_speed_limit;
  if (!(f.max_accel > 0) || !std::isfinite(f.max_accel)) throw InputError("--max-accel must be positive [m/s^2]");
  ro.max_accel_mps2 = f.max_accel;
  const std::string path = f.robot.empty() ? models::default_robot_urdf() : fs::absolute(f.robot).lexically_normal().string();
  if (urdf) *urdf = path;
  models::DiffDriveRobot robot = models::load_diffdrive_urdf(path, ro);
  for (const auto& w : robot.warnings) std::fprintf(stderr, "aplnav: warning: %s: urdfdom: %s\n", path.c_str(), w.c_str());
  return robot;
}

void add_scene_flags(CLI::App* cmd, SceneFlags& f) {
  cmd->add_option("--timestep", f.timestep_s, "MuJoCo timestep [s]")->capture_default_str();
  cmd->add_option("--obstacle-height", f.obstacle_height_m, "Height of obstacles [m]")->capture_default_str();
  cmd->add_option("--wall-height", f.wall_height_m, "Height of the outer walls (obstacles on the map's border) [m]")
      ->capture_default_str();
}

sim::SceneOptions scene_options(const SceneFlags& f, const RuleSet& rules) {
  if (!(f.obstacle_height_m > 0) || !(f.wall_height_m > 0) || !std::isfinite(f.obstacle_height_m) ||
      !std::isfinite(f.wall_height_m)) {
    throw InputError("--obstacle-height and --wall-height must be positive [m]");
  }
  // MuJoCo steps forever at a zero timestep and goes unstable at large ones; the default is 0.005 s
  if (!(f.timestep_s >= kMinTimestepS && f.timestep_s <= kMaxTimestepS)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "--timestep %g s lies outside %g..%g s; the simulation step is in seconds (default 0.005)",
                  f.timestep_s, kMinTimestepS, kMaxTimestepS);
    throw InputError(buf);
  }
  sim::SceneOptions so;
  so.timestep_s = f.timestep_s;
  so.obstacle_height_m = f.obstacle_height_m;
  so.wall_height_m = f.wall_height_m;
  so.overlays = render::rule_floor_overlays(rules);
  return so;
}

SceneDir::SceneDir(const std::string& keep, const std::string& prefix) : path_(keep) {
  if (path_.empty()) {
    path_ = (fs::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()))).string();
    remove_ = true;
  }
}

SceneDir::~SceneDir() {
  std::error_code ec;
  if (remove_) fs::remove_all(path_, ec);
}

void add_session_flags(CLI::App* cmd, SessionFlags& f, const char* iterations_help, const char* seed_help,
                       bool one_method) {
  if (one_method) {
    cmd->add_option("--policy", f.policy, "Query policy: " + learning::name_list(learning::policy_names()) +
                                              " (minvertex: Algorithm 2, vertexsearch: Algorithm 1)")
        ->capture_default_str();
  }
  cmd->add_option("--iterations", f.iterations, iterations_help)->capture_default_str();
  cmd->add_option("--sample", f.sample, "Tasks in L' of Algorithm 3, or 'all' for the exact selection")
      ->capture_default_str();
  cmd->add_option("--seed", f.seed, seed_help)->capture_default_str();
  cmd->add_option("--k", f.k, "Weights each policy call returns")->capture_default_str();
  cmd->add_option("--i-max", f.i_max, "vertexSearch's maximum iterations (0: unlimited); draws of the random policy")
      ->capture_default_str();
  cmd->add_option("--candidates", f.candidates,
                  "volume, infogain: posterior samples whose optimal paths are candidate alternatives per task")
      ->capture_default_str();
  if (one_method) {
    cmd->add_option("--learner", f.learner,
                    "Learner model: feasible (the paper's hard polytope F) or bayes (a posterior over the weights "
                    "under a Boltzmann likelihood, kept alongside F; needed by volume and infogain)")
        ->capture_default_str();
  }
  cmd->add_option("--learner-beta", f.learner_beta,
                  "bayes: the likelihood's rationality beta [1/s] (default 1)");
  cmd->add_option("--learner-final", f.learner_final,
                  "bayes: the final specification: argmax (argmax 1.w over the answers the best-explaining "
                  "sample agrees with, the paper's rule; default) or mean (the posterior mean)");
  cmd->add_option("--learner-prior", f.learner_prior,
                  "bayes: the prior: loguniform (penalties log-uniform in magnitude, rewards uniform; default) "
                  "or uniform (uniform in the box)");
  cmd->add_option("--learner-samples", f.learner_samples, "bayes: posterior samples M (default 200)");
  cmd->add_option("--learner-moves", f.learner_moves,
                  "bayes: hit-and-run steps per sample after each resampling (default 10)");
  if (one_method) {
    cmd->add_option("--diagnostics", f.diagnostics,
                    "Log per-iteration diagnostics (regret, task time ratio, acceptance, width, distinct paths left) "
                    "with this many sample weights; 0: none")
        ->capture_default_str();
  }
}

const std::vector<std::string>& session_flag_names() {
  static const std::vector<std::string> names = {"--policy", "--iterations", "--sample", "--seed", "--k", "--i-max",
                                                 "--candidates", "--learner", "--learner-beta", "--learner-final",
                                                 "--learner-prior", "--learner-samples", "--learner-moves"};
  return names;
}

learning::SessionOptions session_options(const SessionFlags& f) {
  learning::SessionOptions o;
  o.policy.name = learning::checked_policy_name(f.policy);
  o.policy.k = f.k;
  o.policy.i_max = f.i_max;
  o.iterations = f.iterations;
  o.sample = parse_sample(f.sample);
  o.seed = f.seed;
  if (f.candidates < 0) throw InputError("--candidates " + std::to_string(f.candidates) + ": give 0 or more samples");
  o.policy.candidates = f.candidates;

  // the learner; the bayes learner's settings only with it
  o.learner.model = learning::parse_learner_model(f.learner, "--learner");
  const bool bayes_flags = f.learner_beta || f.learner_final || f.learner_prior || f.learner_samples || f.learner_moves;
  if (!o.learner.bayes() && bayes_flags) {
    throw InputError("--learner-beta, --learner-final, --learner-prior, --learner-samples and --learner-moves set the "
                     "bayes learner; add --learner bayes or drop them");
  }
  learning::PosteriorOptions& p = o.learner.posterior;
  if (f.learner_beta) {
    if (!(*f.learner_beta > 0.0) || !std::isfinite(*f.learner_beta)) {
      throw InputError("--learner-beta " + std::to_string(*f.learner_beta) + ": give a positive rationality [1/s]");
    }
    p.beta = *f.learner_beta;
  }
  if (f.learner_final) o.learner.final_rule = learning::parse_final_rule(*f.learner_final, "--learner-final");
  if (f.learner_prior) p.prior = learning::parse_prior(*f.learner_prior, "--learner-prior");
  if (f.learner_samples) {
    if (*f.learner_samples < 2) throw InputError("--learner-samples " + std::to_string(*f.learner_samples) + ": give at least 2");
    p.samples = *f.learner_samples;
  }
  if (f.learner_moves) {
    if (*f.learner_moves < 1) throw InputError("--learner-moves " + std::to_string(*f.learner_moves) + ": give at least 1");
    p.moves = *f.learner_moves;
  }
  if (f.diagnostics < 0) throw InputError("--diagnostics " + std::to_string(f.diagnostics) + ": give 0 or more samples");
  o.diagnostics = f.diagnostics;
  learning::check_session_options(o);
  return o;
}

int parse_sample(const std::string& text) {
  if (text == "all") return 0;
  try {
    std::size_t used = 0;
    const int n = std::stoi(text, &used);
    if (used == text.size() && n >= 1) return n;
  } catch (const std::exception&) {
  }
  throw InputError("--sample " + text + ": expected a positive number of tasks (the study used 5) or 'all'");
}

}  // namespace aplnav::app
