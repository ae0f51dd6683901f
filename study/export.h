// `aplnav study export`: a study database written out as files a researcher analyses, one row per
// participant, per answer and per questionnaire item, each participant's rules as rules.yaml, and the
// synthetic study's participants.csv and results table from the real sessions. No HTTP here.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "planner/scenario.h"
#include "study/api.h"
#include "study/db.h"
#include "study/results.h"
#include "study/scenarios.h"

namespace aplnav::study {

// What export wrote, for the command's summary.
struct ExportSummary {
  int participants = 0;
  int answers = 0;
  std::vector<std::string> files;  // paths written
  std::vector<std::string> left_out;  // participants not in participants.csv and results.txt, and why
};

// Writes into `out_dir` (created if needed):
//   responses.csv      one row per participant: phase, questionnaire answers, SUS score, rule count,
//                      answers, alpha_all and alpha_tasks (paper section 5.1)
//   answers.csv        one row per answered query: task, both durations and violated rules, which
//                      path was the alternative, the choice, both ratings, the reason, timestamps
//   questionnaires.csv one row per questionnaire item
//   rules/<id>.yaml    each participant's submitted specification (planner rules.yaml format)
//   conditions.csv     the study design's conditions: name, settings, participants
//   withdrawals.csv    the participants who withdrew (their data is not in any other file)
//   consent_texts.csv  and consent/<version>.txt: every consent text participants agreed to
// Every row of a participant names their condition.
// @throws InputError if the folder cannot be written.
ExportSummary export_study(StudyDb& db, const std::string& out_dir);

// The same, and beside it the synthetic study's participants.csv and results.txt (learning/study.h)
// for every participant whose interaction phase is over, their sessions rebuilt on their condition's
// scenario of `scenarios` (world and graph; one for all, or study/scenarios.h) and measured as
// study_results() does; and the same two files for each condition's participants alone, in
// conditions/<name>/.
// @throws InputError if the folder cannot be written or a stored session does not fit.
ExportSummary export_study(StudyDb& db, const StudyScenarios& scenarios, const std::string& out_dir,
                           const StudyResultsOptions& options = {});

// A text field of the CSV files, safe to open in a spreadsheet: control characters (bytes below 0x20
// other than tab, line feed and carriage return, and 0x7f) written as \xHH; a field starting with
// = + - @ tab or carriage return, which spreadsheets read as a formula, written with an apostrophe
// first ("'=HYPERLINK(...)"); then quoted (RFC 4180) when it holds a comma, quote or line break.
// Numbers the export writes do not pass through it.
std::string csv_field(const std::string& s);

// The experimenter's exports (the /admin page): each start() writes a new folder
// `root`/export-<UTC time>/ with export_study() on a thread of its own at the lowest CPU priority
// (nice 19, as BackgroundMeasurer), so that live participants' queries come first. One export at a
// time. The database must outlive it.
class BackgroundExport : public ExportService {
 public:
  BackgroundExport(StudyDb& db, StudyScenarios scenarios, std::string root, StudyResultsOptions options = {});
  ~BackgroundExport() override;  // waits for a running export
  BackgroundExport(const BackgroundExport&) = delete;
  BackgroundExport& operator=(const BackgroundExport&) = delete;

  nlohmann::json start() override;
  nlohmann::json status() override;
  // Waits until no export runs.
  void wait();

 private:
  nlohmann::json status_locked() const;
  StudyDb& db_;
  StudyScenarios scenarios_;
  std::string root_;
  StudyResultsOptions options_;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  std::string state_ = "none";  // none, running, done, failed
  std::string folder_, started_at_, finished_at_, error_;
  std::vector<std::string> files_, left_out_;
  std::thread thread_;
};

}  // namespace aplnav::study
