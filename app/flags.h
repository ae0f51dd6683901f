// Flag groups the commands share, each turned into the options of the library call it feeds: the
// problem (world, rules, lattice, eps, or a finished session), the robot and the MuJoCo scene. So every
// command spells and defaults them alike, and prints the scenario's warnings the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "learning/session_log.h"
#include "models/robot_model.h"
#include "planner/scenario.h"
#include "sim/scene_builder.h"

namespace aplnav::app {

// --world, --rules, --lattice, --radius, --v-max, --connectivity, --eps, --snap-tolerance and --session.
struct ScenarioFlags {
  std::string world;
  std::string rules;
  double lattice_m = 1.0;
  double radius_m = 0.3;   // robot commands: 0 = the robot's footprint radius + 2 cm
  double v_max_mps = 1.0;  // robot commands: 0 = min(1.0, 80% of the robot's top speed)
  int connectivity = 16;
  double eps = 0.01;
  double snap_tolerance_m = 0.0;  // planner::LatticeOptions::snap_tolerance_m; 0 = two lattice steps
  std::string session;     // a finished session's log: its world, rules, lattice, eps and w_final
};

// Which flags a command offers.
struct ScenarioFlagSet {
  bool rules = true;        // --rules (the synthetic study draws each participant's own)
  bool robot = false;       // --radius and --v-max default to the robot's (sim, teleop)
  bool shape = true;        // --radius, --connectivity and --eps (teleop records only --lattice and --v-max)
  bool session = true;      // --session LOG
  const char* session_alias = nullptr;  // an older spelling kept as an alias, e.g. "--log"
  const char* session_help = "A finished learning session's log (aplnav learn, aplnav study): its world, rules, "
                             "lattice, eps and final weights w_final";
};

void add_scenario_flags(CLI::App* cmd, ScenarioFlags& flags, const ScenarioFlagSet& set = {});

// The lattice, world and rules the flags name, for a robot with `robot_radius_m` and `robot_top_speed_mps`
// (robot commands; otherwise ignored).
// @throws InputError for a --snap-tolerance that is negative or not finite.
planner::ScenarioOptions scenario_options(const ScenarioFlags& flags, double robot_radius_m = 0,
                                          double robot_top_speed_mps = 0);

// A session named by --session (or an alias), with the scenario it ran on.
struct SessionInput {
  learning::SessionLog log;
  planner::Scenario scenario;
  // w_final of the session on `scenario`.
  // @throws InputError if the session has not finished (see learning::final_weights).
  planner::Weights final_weights() const { return learning::final_weights(log, scenario); }
};

// The problem the flags name: from --session when given (the flags that the log fixes must not be
// given, `cmd` tells; --snap-tolerance may be, it changes which endpoints are accepted, not the graph),
// else from the flags. Prints the scenario's warnings.
// `robot_*`: as for scenario_options(); with a session the robot's clearance and speed count only
// when --radius or --v-max are given.
// @throws InputError for bad flags, files or logs.
planner::Scenario load_scenario(const ScenarioFlags& flags, const CLI::App& cmd,
                                std::optional<SessionInput>* session = nullptr, double robot_radius_m = 0,
                                double robot_top_speed_mps = 0);

// The problem and the weight vector the flags name: `weights` (--weights: initial, base or a weights
// file), or with --session the session's w_final (then --weights must not be given, `cmd` tells).
struct WeightedScenario {
  planner::Scenario scenario;
  planner::Weights w;
  std::string weights;  // what the weights are, for the output: the spec, or "final:LOG"
};
// @throws InputError as load_scenario and Scenario::weights, and for --weights with --session.
WeightedScenario load_weighted_scenario(const ScenarioFlags& flags, const std::string& weights, const CLI::App& cmd);

// A session's log and the scenario it ran on, for commands whose own scenario is another (teleop
// analyze). Prints the scenario's warnings.
// @throws InputError for an unreadable log or a scenario that no longer fits it.
SessionInput load_session(const std::string& log_path);

// Prints each warning of the scenario as `aplnav: warning: ...` on stderr.
void print_warnings(const planner::Scenario& scenario);

// "no rules" or the rules' path, for the commands' headlines.
std::string rules_label(const planner::Scenario& scenario);

// --robot, --package, --package-path, --wheel-speed-limit, --max-accel.
struct RobotFlags {
  std::string robot;                      // URDF; "" = models/diffdrive
  std::vector<std::string> packages;      // NAME=DIR
  std::vector<std::string> package_path;  // roots
  double wheel_speed_limit = 0;           // fallback [rad/s]
  double max_accel = 1.0;                 // [m/s^2]
};

void add_robot_flags(CLI::App* cmd, RobotFlags& flags, bool with_packages = true);

// The robot and the URDF it came from (absolute).
// @throws InputError for bad flags or a bad URDF.
models::DiffDriveRobot load_robot(const RobotFlags& flags, std::string* urdf = nullptr);

// --timestep, --obstacle-height, --wall-height.
struct SceneFlags {
  double timestep_s = 0.005;
  double obstacle_height_m = 1.2;
  double wall_height_m = 2.5;
};

void add_scene_flags(CLI::App* cmd, SceneFlags& flags);

// The MuJoCo scene options of the flags, with the scenario's rules drawn on the floor.
// @throws InputError for non-positive heights.
sim::SceneOptions scene_options(const SceneFlags& flags, const RuleSet& rules);

// A folder that is removed with this object (the generated MJCF scene of a command).
class SceneDir {
 public:
  // `keep` non-empty: that folder, kept; else a new folder under the temporary directory.
  SceneDir(const std::string& keep, const std::string& prefix);
  ~SceneDir();
  SceneDir(const SceneDir&) = delete;
  SceneDir& operator=(const SceneDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool remove_ = false;
};

// --policy, --iterations, --sample, --seed, --k, --i-max, --candidates: how a learning session runs; and
// its learner model: --learner feasible|bayes with the bayes learner's --learner-beta, --learner-final,
// --learner-prior, --learner-samples and --learner-moves (unset: learning::PosteriorOptions' defaults).
struct SessionFlags {
  std::string policy = "minvertex";
  int iterations = 20;
  std::string sample = "5";
  std::uint64_t seed = 1;
  int k = 1;
  int i_max = 50;
  int candidates = 16;
  std::string learner = "feasible";
  std::optional<double> learner_beta;
  std::optional<std::string> learner_final;
  std::optional<std::string> learner_prior;
  std::optional<int> learner_samples;
  std::optional<int> learner_moves;
  int diagnostics = 0;  // per-iteration diagnostics' sample weights; 0: none
};

// `one_method` false: without --policy and --learner (aplnav compare takes lists of them).
void add_session_flags(CLI::App* cmd, SessionFlags& flags, const char* iterations_help, const char* seed_help,
                       bool one_method = true);

// The session options the flags name (jobs left at its default).
// @throws InputError for an unknown policy or learner, a bad --sample, a --learner-* flag without
//   --learner bayes or with a bad value, or a policy that needs the bayes learner without it.
learning::SessionOptions session_options(const SessionFlags& flags);

// The names of the flags add_session_flags adds that a resumed session takes from its log.
const std::vector<std::string>& session_flag_names();

// Parses a positive count or "all" (0), for --sample.
// @throws InputError naming the flag.
int parse_sample(const std::string& text);

}  // namespace aplnav::app
