// The interaction phase on the real learner: each participant's learning session (learning/session.h
// on learning/planner_problem.h) with the web participant as the user who answers, rebuilt from the
// database after a restart by replaying the stored answers (sessions are deterministic in rules, seed
// and answers), and the query image drawn by a QueryImageRenderer. No HTTP here.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "study/engine.h"
#include "learning/learner.h"
#include "learning/planner_problem.h"
#include "learning/session.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/scenario.h"
#include "planner/metrics.h"
#include "worlds/rules.h"
#include "worlds/world.h"

namespace aplnav::study {

// The study's scenario: the world (a folder, world.yaml or map.yaml; "" = the embedded facility) and
// its graph, without rules; each participant's rules come with them (Scenario::with_rules).
// `aplnav serve` and `aplnav study export` both load it here, so that an export rebuilds every
// session on the graph it ran on.
// @throws InputError as planner::Scenario::load for a bad world.
planner::Scenario load_study_scenario(const std::string& world);

// How the sessions run (the study's settings, paper section 4.2.1).
struct LearnerSettings {
  learning::PolicyOptions policy;  // minVertex by default
  learning::LearnerOptions learner;  // the paper's feasible space by default; bayes for volume, infogain
  int sample = 5;                  // |L'| of Algorithm 3 (<= 0: all tasks)
  int iterations = 20;             // the query budget
  int jobs = 2;                    // threads for Algorithm 3
};

// One participant's learning session, as far as their stored answers go.
struct ReplayedSession {
  std::string rules_yaml;
  std::optional<planner::Scenario> scenario;  // the study's world and graph with the participant's rules
  std::unique_ptr<learning::PlannerProblem> problem;
  std::unique_ptr<learning::Session> session;
  std::optional<learning::Query> pending;  // asked and not answered yet
  int answered = 0;                        // answers applied
};

// Builds a participant's session and applies their stored answers, checking that each stored query is
// the one the learner asks again.
// @throws InputError naming the participant and iteration if the database does not fit the learner
//   (other rules, settings or seed).
// `base` is the study's scenario (its world and graph; its rules do not count), `baseline` its graph's.
std::unique_ptr<ReplayedSession> replay_session(const planner::Scenario& base,
                                                const planner::MetricsBaseline& baseline,
                                                const LearnerSettings& settings, const ParticipantRecord& p,
                                                const std::string& rules_yaml,
                                                const std::vector<QueryRecord>& queries,
                                                const std::vector<AnswerRecord>& answers);

// The first session record the engine stores for each participant: the settings their session ran
// with, so that an export rebuilds it the same way; and its reading.
std::string session_header_record(const LearnerSettings& settings, std::uint64_t seed, const std::string& world);
// @throws InputError naming the participant if the record is malformed.
LearnerSettings settings_from_header(const std::string& record, const std::string& participant);

// Whether the alternative of iteration `iteration` (1-based) is shown as path A or B: balanced at
// random from the participant's seed, so that position does not favour either path.
std::string alternative_label(std::uint64_t participant_seed, int iteration);

// Threads. GLPK keeps a feasible space's memory with the thread that made it, and the HTTP server
// answers on a pool of threads; so every session lives and runs on one worker thread of this object
// (Algorithm 3 still uses `jobs` threads inside), and calls from the server wait for it.
class LearnerInteraction : public InteractionEngine {
 public:
  // `base` is the study's scenario (world and graph); `renderer` (may be null: queries then carry no
  // image and say so) must outlive it.
  LearnerInteraction(planner::Scenario base, LearnerSettings settings, QueryImageRenderer* renderer);
  ~LearnerInteraction() override;
  LearnerInteraction(const LearnerInteraction&) = delete;
  LearnerInteraction& operator=(const LearnerInteraction&) = delete;

  std::optional<PreparedQuery> next_query(const ParticipantRecord& participant, const std::string& rules_yaml,
                                          const std::vector<QueryRecord>& queries,
                                          const std::vector<AnswerRecord>& answers) override;

 private:
  planner::Scenario base_;
  LearnerSettings settings_;
  QueryImageRenderer* renderer_;
  planner::MetricsBaseline baseline_;
  std::map<std::int64_t, std::unique_ptr<ReplayedSession>> sessions_;  // touched by the worker only

  // runs `job` on the worker thread and waits for it, rethrowing what it threw
  void run(const std::function<void()>& job);
  void work();
  void stop_worker();
  std::thread worker_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::packaged_task<void()>> queue_;
  bool stopping_ = false;
};

}  // namespace aplnav::study
