// The synthetic study's outputs (learning/study.h: participants.csv, one row per participant, and the
// results table of section 5.3) from real participants of the study interface: each participant's
// learning session is rebuilt from the database (rules, seed, answers) and measured exactly as the
// synthetic study measures its simulated participants. No HTTP here.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "study/db.h"
#include "study/learner.h"
#include "study/scenarios.h"
#include "learning/study.h"
#include "worlds/world.h"

namespace aplnav::study {

struct StudyResultsOptions {
  bool global_metrics = true;  // the global time ratio (one search per vertex, the slow part)
  int threads = 2;
};

// How a finished participant's session ended and what its three specifications measure (the stored
// "measured" record, or measured now): what their session log's final record holds.
struct MeasuredParticipant {
  std::int64_t participant_id = 0;  // the database row
  int answered = 0;
  planner::Weights w_final;
  planner::Weights w_no_learning;  // the final rule with zero answers; empty if a stored record lacks it
  bool global = false;  // the global time ratios were computed
  learning::SpecMetrics initial, final_spec, no_learning;
};

struct StudyResults {
  std::vector<learning::ParticipantRow> rows;  // participants whose interaction phase is over
  std::vector<MeasuredParticipant> sessions;   // the same participants' sessions, row by row
  std::vector<std::string> left_out;           // "P07: still in the specification phase", ...
};

// The rows of the participants of `db` whose interaction phase is over, each measured on their
// condition's scenario of `scenarios` (world and graph; one for all, or study/scenarios.h). Columns
// that only simulated participants have (strictness, hidden-weight costs) are NaN / false.
// @throws InputError if a participant's stored session does not fit the learner, or belongs to
//   another world.
// Participants measured by store_measured_session() (a "measured" record for their answers, with the
// global ratio if asked for) are read, not measured again.
StudyResults study_results(StudyDb& db, const StudyScenarios& scenarios, const StudyResultsOptions& options = {});

// Measures a finished participant's session as study_results() does (the slow part of an export: the
// metrics of w^0, the final and the no-learning specification, with the global ratio if
// options.global_metrics) and stores it as a "measured" session record, which study_results() then
// reads instead; nothing if the participant has no row yet, is of another world or is measured
// already. `base` is the scenario of the participant's condition, `baseline` compute_baseline() of its
// graph with the options' metrics.
// @throws InputError as study_results().
void store_measured_session(StudyDb& db, const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                            std::int64_t participant_id, const StudyResultsOptions& options);

// A thread at the lowest CPU priority (nice 19) that measures participants as their interaction
// phase ends (store_measured_session), so that an export of a running study finds them measured and
// live participants' queries are not slowed by it, each on their condition's scenario. The database
// must outlive it.
class BackgroundMeasurer {
 public:
  BackgroundMeasurer(StudyDb& db, StudyScenarios scenarios, StudyResultsOptions options = {});
  ~BackgroundMeasurer();  // stops after the participant being measured
  BackgroundMeasurer(const BackgroundMeasurer&) = delete;
  BackgroundMeasurer& operator=(const BackgroundMeasurer&) = delete;

  // Queues a participant (by row id); one not finished or measured already is skipped.
  void add(std::int64_t participant_id);
  // Waits until the queue is empty and nothing is being measured.
  void wait_idle();
  // What failed so far (the export measures those participants itself and reports it).
  std::vector<std::string> errors();

 private:
  void work();
  StudyDb& db_;
  StudyScenarios scenarios_;
  StudyResultsOptions options_;
  std::mutex mutex_;
  std::condition_variable cv_, idle_cv_;
  std::deque<std::int64_t> queue_;
  bool stopping_ = false;
  bool busy_ = true;  // until the thread first waits
  std::vector<std::string> errors_;
  std::thread thread_;
};

}  // namespace aplnav::study
