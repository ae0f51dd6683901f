// Comparing methods against simulated participants (`aplnav compare`, issue 12): every arm (a query
// policy, a learner model and a simulated user model) runs every participant of every seed. A
// participant's rules and hidden importances depend on (seed, participant) only, never on the arm, so
// arms are compared on the same participants, paired.
//
// Outputs in the comparison's folder:
//   long.csv    one row per seed, participant, arm and iteration (0: the no-learning start, then after
//               each answer): regret, task time ratio, acceptance, width, distinct paths left
//   arms.csv    one row per seed, participant and arm: the session's results with its baselines
//   table.txt   per arm: final regret, time and entropy ratios, acceptance, each with a 95% t-interval
//               over participants (seeds averaged first); the baselines (initial, no-learning, final,
//               w*-optimal); the learning gain over no-learning; against the reference method (a
//               policy and learner) on the same user model, the paired
//               Wilcoxon signed-rank test with Holm's correction over arms and Cohen's d_z
//   plots/      per user model: each diagnostic against the iteration (mean and 95% CI per arm), and
//               the initial and final task time ratios per arm (the paper's Fig. 9); gnuplot scripts,
//               data and PNGs
//   logs/, rules/  every session's log (resumable) and every participant's rules
// Deterministic: each session's results depend only on (seed, participant, arm); sessions run on
// `jobs` threads into their own slots, so the outputs are the same for any --jobs.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "learning/diagnostics.h"
#include "learning/session.h"
#include "learning/study.h"
#include "planner/lattice_graph.h"

namespace aplnav::learning {

// One method under comparison.
struct Arm {
  std::string policy;   // a registered query policy
  std::string learner;  // a learner model (feasible, bayes)
  std::string user;     // a registered simulated user model
  // "policy/learner/user", as the tables and the log file names show it
  std::string name() const { return policy + "/" + learner + "/" + user; }
};

struct CompareOptions {
  std::string world_path;        // "" for the embedded facility
  planner::LatticeOptions lattice;
  double eps = 0.01;
  std::vector<std::string> policies = {"minvertex"};
  std::vector<std::string> learners = {"feasible"};
  std::vector<std::string> users = {"sim"};
  int participants = 31;
  int seeds = 1;                 // study seeds seed, seed + 1, ...
  std::uint64_t seed = 1;
  SessionOptions session;        // iterations, sample, k, i_max, diagnostics (policy, seed, jobs are set per session)
  double beta = 0.1;             // the noisy users' rationality [1/s]: 0.1, where wrong answers are common
                                 // enough to matter (1, the study's default, is nearly deterministic here)
  std::string reference;         // the reference method, "policy/learner": every arm is tested against the
                                 // arm of this method with the same user (regrets under different users'
                                 // costs are not one measure); "" = the first arm's policy and learner
  int jobs = 2;                  // sessions in parallel
  std::string out_dir;           // required
  bool global_metrics = false;   // the global time ratio (one search per vertex, the slow part)
  bool plots = true;
  bool resume = false;           // continue the logs in out_dir; read ended ones instead of running them
  // Sharding (learning/shards.h): a shard runs its sessions only and writes their logs, rules, rows
  // (arms.csv) and shard.json, no table or plots; `aplnav compare merge` makes the whole.
  Shard shard;
  bool ended_only = false;       // (merge) every log must have ended: read them back, never run a session
};

// A session's log file relative to the comparison's folder: logs/s{seed}/pNN/{policy}-{learner}-{user}.jsonl
std::string compare_log_file(std::uint64_t study_seed, int participant_index, const Arm& arm);

// The default grid of `aplnav compare`: every registered policy x feasible and bayes (where the policy
// works with the learner) x the users sim, noisy and rule, 31 participants, one seed, 20 iterations,
// L' = 5, diagnostics with 8 sample weights, noisy users at beta 0.1.
CompareOptions default_compare_options();

// The arms of the grid: every policy x learner x user where the policy works with the learner (those
// that need a posterior only with a learner that keeps one), in flag order.
// @throws InputError for an unknown policy, learner or user, or an empty grid.
std::vector<Arm> compare_arms(const CompareOptions& options);

// One session of the comparison.
struct ArmRun {
  int seed_index = 0;            // 0-based
  std::uint64_t study_seed = 0;
  int participant = 0;           // 1-based
  std::size_t arm = 0;           // index into CompareResult::arms
  ParticipantRow row;
  std::vector<Diagnostics> diagnostics;
};

struct CompareResult {
  std::vector<Arm> arms;
  std::size_t reference = 0;     // index of the reference method's first arm (its first user)
  std::vector<ArmRun> runs;      // by seed, participant, arm
  std::string table;             // table.txt
  bool plotted = false;
  std::string plot_note;
};

// Runs the comparison and writes its outputs. `progress` gets one line per finished session.
// @throws InputError for bad options, an unwritable folder, or logs that do not fit when resuming.
CompareResult run_compare(const CompareOptions& options, const std::function<void(const std::string&)>& progress = {});

// The outputs of a result, as written.
std::string compare_long_csv(const CompareResult& result);
std::string compare_arms_csv(const CompareResult& result);
std::string compare_table(const CompareResult& result, const std::string& title);

}  // namespace aplnav::learning
