// The interaction phase on the real learner: each participant's learning session (learning/session.h
// on learning/planner_problem.h) with the web participant as the user who answers, rebuilt from the
// database after a restart by replaying the stored answers (sessions are deterministic in rules, seed
// and answers), and the query image drawn by a QueryImageRenderer. No HTTP here.
#pragma once

#include <atomic>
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

#include "study/design.h"
#include "study/engine.h"
#include "study/scenarios.h"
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

// A study's scenario on the default lattice: the world (a folder, world.yaml or map.yaml; "" = the
// embedded facility) and its graph, without rules; each participant's rules come with them
// (Scenario::with_rules). `aplnav serve` builds each condition's from its flags and design instead,
// and `aplnav study export` from the database (study/scenarios.h).
// @throws InputError as planner::Scenario::load for a bad world.
planner::Scenario load_study_scenario(const std::string& world);

// How the sessions run (the study's settings, paper section 4.2.1).
struct LearnerSettings {
  learning::PolicyOptions policy;  // minVertex by default
  learning::LearnerOptions learner;  // the paper's feasible space by default; bayes for volume, infogain
  int sample = 5;                  // |L'| of Algorithm 3 (<= 0: all tasks)
  int iterations = 20;             // the query budget
  int jobs = 2;                    // threads for Algorithm 3 within one query
  int workers = 2;                 // threads that run sessions (LearnerInteraction), >= 1
};

// The settings of a condition of the study design, with the threads of `threads` (workers, jobs).
// @throws InputError as learning::checked_policy_name and parse_learner_model.
LearnerSettings condition_settings(const StudyCondition& condition, const LearnerSettings& threads);

// The learning session's options for these settings and a participant's seed.
learning::SessionOptions session_options(const LearnerSettings& settings, std::uint64_t seed);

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

// The record the engine stores when a participant's interaction phase ends: what the export needs of
// the finished session (answers applied, w_final, accepted, inconsistent, alpha_all, alpha_tasks), so
// that it measures the session without replaying it:
//   {"type": "final", "answered", "converged", "accepted", "inconsistent", "alpha_all", "alpha_tasks",
//    "w_final": [...]}
std::string final_record(learning::Session& session, int answered);

// Whether the alternative of iteration `iteration` (1-based) is shown as path A or B: balanced at
// random from the participant's seed, so that position does not favour either path.
std::string alternative_label(std::uint64_t participant_seed, int iteration);

// Threads. GLPK keeps a feasible space's memory with the thread that made it, and the HTTP server
// answers on a pool of threads; so every session lives and runs on one of `settings.workers` worker
// threads of this object (Algorithm 3 still uses `jobs` threads inside), and calls from the server
// wait for it. A participant's session is placed on the worker with the least work queued when it
// is first made and stays there, so the learners of different participants run in parallel
// while one participant's steps run in order (the server also calls for one participant at a time).
// The query images are drawn on one more thread of their own (the renderer's OpenGL context belongs
// to it), after the worker has let the session go, so a worker is not held by a picture.
class LearnerInteraction : public InteractionEngine {
 public:
  // `scenarios` gives each condition's scenario (world and graph; one for all, or study/scenarios.h);
  // `renderer` (may be null: queries then carry no image and say so; else it draws every world of
  // `scenarios`) must outlive it.
  // @throws InputError if settings.workers < 1.
  LearnerInteraction(StudyScenarios scenarios, LearnerSettings settings, QueryImageRenderer* renderer);
  // Sessions in several conditions (study/design.h): each participant's session runs with the
  // settings and on the scenario of their record's condition (a record without one is in "default");
  // `settings` gives the threads (workers, jobs).
  // @throws InputError if settings.workers < 1 or there is no condition.
  LearnerInteraction(StudyScenarios scenarios, LearnerSettings settings,
                     std::map<std::string, LearnerSettings> conditions, QueryImageRenderer* renderer);
  ~LearnerInteraction() override;
  LearnerInteraction(const LearnerInteraction&) = delete;
  LearnerInteraction& operator=(const LearnerInteraction&) = delete;

  std::optional<PreparedQuery> next_query(const ParticipantRecord& participant, const std::string& rules_yaml,
                                          const std::vector<QueryRecord>& queries,
                                          const std::vector<AnswerRecord>& answers) override;

  // The "final" record of the session (final_record()), after applying the last answer.
  std::vector<std::string> finish(const ParticipantRecord& participant, const std::string& rules_yaml,
                                  const std::vector<QueryRecord>& queries,
                                  const std::vector<AnswerRecord>& answers) override;

  // Forgets a participant's session (a withdrawal): the memory is freed on its worker.
  void forget(std::int64_t participant_id);

 private:
  // One thread and its queue of jobs.
  class Worker {
   public:
    Worker();
    ~Worker();
    // Runs `job` on this worker's thread and waits for it, rethrowing what it threw.
    void run(const std::function<void()>& job);
    // Jobs queued or running.
    int load() const { return load_.load(); }

   private:
    void work();
    std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<std::packaged_task<void()>> queue_;
    bool stopping_ = false;
    std::atomic<int> load_{0};
    std::thread thread_;
  };

  // A participant's session and the worker it lives on. The session is touched by that worker only.
  struct Slot {
    int worker = -1;
    std::unique_ptr<ReplayedSession> session;
  };
  // The participant's session brought up to `answers` (the pending query answered, or rebuilt from
  // the database). Call on the slot's worker.
  ReplayedSession& up_to_date(Slot& slot, const ParticipantRecord& p, const std::string& rules_yaml,
                              const std::vector<QueryRecord>& queries, const std::vector<AnswerRecord>& answers);
  // The participant's slot, placed on the least loaded worker if new.
  Slot& slot_for(std::int64_t participant_id, int& worker);

  // The settings of the participant's condition.
  // @throws InputError for a condition this engine was not given.
  const LearnerSettings& settings_for(const ParticipantRecord& p) const;

  StudyScenarios scenarios_;
  LearnerSettings settings_;
  std::map<std::string, LearnerSettings> conditions_;
  QueryImageRenderer* renderer_;
  std::vector<planner::MetricsBaseline> baselines_;  // per scenario of scenarios_
  std::mutex slots_mutex_;  // guards the map and each slot's worker, not the sessions
  std::map<std::int64_t, Slot> slots_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::unique_ptr<Worker> render_worker_;  // null without a renderer
};

}  // namespace aplnav::study
