// The synthetic replication of the paper's study (section 5): simulated participants draw rule sets on
// a world (learning/participants.h), each runs a learning session against a simulated user with hidden
// weights, and the results are summarised as in section 5.3: acceptance (alpha_all, alpha_tasks), the
// task and global time ratios and the entropy ratio of the initial and final specifications with
// paired one-sided t-tests, F-tests on the variances and the correlation between initial value and
// change, and plots in the manner of Figs. 7 and 8.
//
// Outputs in the study folder: participants.csv (one row per participant), results.txt (the table),
// rules/pNN.yaml (each participant's rules), logs/pNN.jsonl (each session log, resumable with
// `aplnav learn --resume`), plots/ (gnuplot scripts, their data and, when gnuplot is installed, PNGs).
//
// Determinism: participant i's rules, hidden weights, session and user all derive from (seed, i), and
// participants run in parallel on `jobs` threads into their own slots, so the same seed gives the
// same CSV, table and logs whatever the number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "learning/session.h"
#include "learning/session_log.h"
#include "learning/users.h"
#include "planner/lattice_graph.h"
#include "planner/metrics.h"
#include "planner/scenario.h"

namespace aplnav::learning {

// A deterministic share of a study's or comparison's sessions (`--shard I/N`, 0 <= I < N): unit k of the
// whole run (a participant of a study; a (seed, participant, arm) of a comparison, in their run order)
// belongs to shard k mod N, so shards differ in size by at most one unit and interleave participants
// and arms. A session's result depends on (seed, participant, arm) only, never on the shard.
struct Shard {
  int index = 0;
  int count = 1;  // 1: the whole run
  bool whole() const { return count == 1; }
  bool has(std::size_t unit) const { return static_cast<int>(unit % static_cast<std::size_t>(count)) == index; }
  std::string name() const { return std::to_string(index) + "/" + std::to_string(count); }
};
// "I/N" as `--shard` takes it.
// @throws InputError naming `flag` unless 0 <= I < N.
Shard parse_shard(const std::string& text, const std::string& flag);

struct StudyOptions {
  std::string world_path;            // "" for the embedded facility
  planner::LatticeOptions lattice;
  double eps = 0.01;                 // reward lower bound -(1 - eps) t_min
  int participants = 31;
  SessionOptions session;            // policy, iterations, sample, base seed (jobs is ignored)
  std::string user = "sim";          // a registered simulated user model (simulated_user_names())
  double beta = 1.0;                 // the noisy models' rationality [1/s]
  SimulatedUserParams user_params;   // the models' other parameters (its beta is replaced by `beta`)
  int jobs = 2;                      // participants in parallel
  std::string out_dir;               // required
  bool plots = true;
  bool global_metrics = true;        // the global time ratio (one search per vertex, the slow part)
  // Sharding (learning/shards.h): a shard runs only its participants and writes their logs, rules and
  // rows (participants.csv) and shard.json, no table or plots; `aplnav study merge` makes the whole.
  Shard shard;
  bool resume = false;      // continue the logs in out_dir; read ended ones instead of running them again
  bool ended_only = false;  // (merge) every log must have ended: read them back, never run a session
};

// One participant's results (one CSV row).
struct ParticipantRow {
  int participant = 0;  // 1-based
  std::uint64_t seed = 0;
  int n_rules = 0, n_roads = 0, n_one_way = 0, n_two_way = 0, n_avoid = 0, n_speed = 0, n_constraints = 0;
  double strictness = 1.0;
  int iterations = 0;
  bool converged = false;
  int accepted = 0;
  double alpha_all = 0.0, alpha_tasks = 0.0;
  int tasks_asked = 0;
  double time_ratio_task_initial = 0.0, time_ratio_task_final = 0.0;
  double time_ratio_global_initial = 0.0, time_ratio_global_final = 0.0;
  double entropy_ratio_initial = 0.0, entropy_ratio_final = 0.0;
  int inconsistent_answers = 0;
  double hidden_cost_excess_initial = 0.0, hidden_cost_excess_final = 0.0;
  bool w_star_in_final_space = false;  // sim and noisy only (0 for the rule-level models)
  int w_star_outside_bounds = 0;       // hidden weights outside the learner's bounds
  bool reference_exact = true;         // the user's best paths are optimal, not the best of candidates
  // the baselines: the final rule with zero answers (no learning), and the w*-optimal specification
  // (NaN where unknown: real participants, no global ratio)
  double time_ratio_task_no_learning = 0.0, time_ratio_task_w_star = 0.0;
  double time_ratio_global_no_learning = 0.0, time_ratio_global_w_star = 0.0;
  double entropy_ratio_no_learning = 0.0, entropy_ratio_w_star = 0.0;
  double hidden_cost_excess_no_learning = 0.0;
};

// One simulated participant's session, as the study runs it and as each arm of a comparison runs it:
// the rules drawn for (study_seed, index), the hidden weights, the user model, the session logged.
struct SimulatedSessionOptions {
  std::uint64_t study_seed = 1;
  int index = 0;                 // 0-based participant
  SessionOptions session;        // policy, iterations, sample, k, i_max, diagnostics (seed and jobs set here)
  std::string user = "sim";      // a registered simulated user model
  double beta = 1.0;             // the noisy models' rationality [1/s]
  SimulatedUserParams user_params;  // the model's other parameters (its beta is replaced by `beta`)
  bool global_metrics = true;
  std::string rules_file;        // where the participant's rules.yaml is written
  std::string rules_label;       // what the log calls it
  std::string log_path;
  bool resume = false;           // continue a log there; read an ended one instead of running it again
  bool ended_only = false;       // the log must have ended (it is read back); never run the session
};

struct SimulatedSessionResult {
  ParticipantRow row;
  SessionReport report;  // with the per-iteration diagnostics when asked for
};

// Runs (or resumes, or reads back) one simulated participant's session.
// @throws InputError for bad options, an unwritable file or a log that does not fit.
SimulatedSessionResult run_simulated_session(const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                                             const SimulatedSessionOptions& options);

// The world of a study or comparison with no rules (every participant draws their own), its graph
// built once: `world_path` ("" for the embedded facility) made absolute.
// @throws InputError for a world that does not load.
planner::Scenario load_base_scenario(const std::string& world_path, const planner::LatticeOptions& lattice, double eps);

// Creates out_dir/sub for each of `subs`.
// @throws InputError naming `what` (the command) and the folder if one cannot be created.
void create_output_folders(const std::string& out_dir, const std::vector<std::string>& subs, const std::string& what);

// "p01", "p02", ... for participant index 0, 1, ...
std::string participant_name(int index);

struct StudyResult {
  std::vector<ParticipantRow> rows;
  std::vector<std::vector<Diagnostics>> diagnostics;  // per participant, after each answer (when asked for)
  std::string table;       // results.txt
  bool plotted = false;    // gnuplot made the PNGs
  std::string plot_note;   // why not, if not
};

// Runs the study and writes its outputs. `progress` gets one line per finished participant.
// @throws InputError for a bad world, options or output folder.
StudyResult run_study(const StudyOptions& options, const std::function<void(const std::string&)>& progress = {});

// The per-iteration diagnostics as a long CSV: participant, iteration, regret, time_ratio_task, alpha_all,
// width, distinct_paths (iteration 0: the no-learning start).
std::string diagnostics_csv(const std::vector<ParticipantRow>& rows,
                            const std::vector<std::vector<Diagnostics>>& diagnostics);

// The CSV header and rows.
std::string participants_csv(const std::vector<ParticipantRow>& rows);
// The results table of section 5.3 for these rows; `title` heads it.
std::string results_table(const std::vector<ParticipantRow>& rows, const std::string& title);
// Writes the Fig. 7 and Fig. 8 plot data and gnuplot scripts to `dir` and runs gnuplot when it is on
// the PATH; returns true if the PNGs were made, else sets `note`.
bool write_plots(const std::vector<ParticipantRow>& rows, const std::string& dir, std::string& note);

}  // namespace aplnav::learning
