// `aplnav study export`: a study database written out as files a researcher analyses, one row per
// participant, per answer and per questionnaire item, each participant's rules as rules.yaml, and the
// synthetic study's participants.csv and results table from the real sessions. No HTTP here.
#pragma once

#include <condition_variable>
#include <functional>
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
  int session_logs = 0;               // sessions/<participant_id>.jsonl written
  std::vector<std::string> files;     // paths written
  std::vector<std::string> left_out;  // participants not in participants.csv, results.txt and sessions/, and why
};

// One column of an exported CSV file, as codebook.csv describes it. `type` is one of
//   text       written between double quotes, to be read as a string (ids, seeds, labels, free text)
//   integer    a whole number
//   number     a decimal number, printed to round-trip (the shortest text that reads back as the value)
//   boolean    0 or 1
//   category   one of `levels` ("|"-separated), or as the description says; quoted as text is
//   timestamp  ISO 8601 UTC, e.g. 2026-12-12T08:00:02.500Z
// A missing value is an empty field in every file and column.
struct ExportColumn {
  std::string file;    // relative to the export folder; "conditions/<name>/participants.csv" for every condition
  std::string column;
  std::string type;
  std::string unit;    // "s", "m", "ms", or "" for none
  std::string levels;
  std::string description;
  // for a questionnaire item's column (responses.csv): the item's text and scale anchors
  std::string questionnaire, item, item_text, min_label, max_label;
  int scale_min = 0, scale_max = 0;
};

// Every column of every CSV file the export writes, file by file in column order: the one table that
// the writers take their headers (and, for participants.csv, their values) from and that
// codebook.csv is made of. The questionnaire columns come from study/flow.h's questionnaires.
const std::vector<ExportColumn>& export_columns();

// codebook.csv: a row per column of export_columns(), then a row per questionnaire item (file
// questionnaires.csv, column value) with its full text and scale anchors.
std::string codebook_csv();

// The scenario a participant's session ran on (world, graph, lattice; their rules come with them).
using ScenarioOf = std::function<const planner::Scenario&(const ParticipantRecord&)>;

// Writes into `out_dir` (created if needed):
//   responses.csv      one row per participant: phase, questionnaire answers, SUS score, rule count,
//                      answers, alpha_all and alpha_tasks (paper section 5.1)
//   answers.csv        one row per answered query: task, both durations, violated rules and how much
//                      of each, which path was the alternative, the choice, both ratings, the reason,
//                      timestamps
//   questionnaires.csv one row per questionnaire item
//   rules/<id>.yaml    each participant's submitted specification (planner rules.yaml format)
//   conditions.csv     the study design's conditions: name, settings, participants
//   withdrawals.csv    the participants who withdrew (their data is not in any other file)
//   consent_texts.csv  and consent/<version>.txt: every consent text participants agreed to
//   violations.csv     one row per rule a shown path breaks: how much of it (as the page showed it)
//   codebook.csv       every column of every file above and below, and every questionnaire item
// Every row of a participant names them (participant_id) and their condition.
// @throws InputError if the folder cannot be written.
ExportSummary export_study(StudyDb& db, const std::string& out_dir);

// The same, and beside it the synthetic study's participants.csv and results.txt (learning/study.h)
// for every participant whose interaction phase is over, their sessions rebuilt on their condition's
// scenario of `scenarios` (world and graph; one for all, or study/scenarios.h) and measured as
// study_results() does; the same two files for each condition's participants alone, in
// conditions/<name>/; and each such participant's session as a session log,
// sessions/<participant_id>.jsonl (write_session_logs).
// @throws InputError if the folder cannot be written or a stored session does not fit.
ExportSummary export_study(StudyDb& db, const StudyScenarios& scenarios, const std::string& out_dir,
                           const StudyResultsOptions& options = {});

// Writes `dir`/<participant_id>.jsonl for every session of `results` (study_results() of `db`): the
// participant's session replayed through the learner from the database's answers and logged as
// `aplnav learn` logs (learning/session_log.h): the header (policy, learner, seed, constraints, the
// context with the world, lattice, the participant's rules, their id and condition; user kind
// "participant"), every query and answer, and the final record with the stored metrics. Each replay
// must end where the server's session ended (the same answers, the same w_final, bit for bit).
// Sessions run on options.threads threads. Returns the paths written.
// @throws InputError naming the participant if the replay does not fit the database, or the file
//   cannot be written.
std::vector<std::string> write_session_logs(StudyDb& db, const ScenarioOf& scenario_of, const StudyResults& results,
                                            const std::string& dir, const StudyResultsOptions& options);

// A text field of the CSV files, safe to open in a spreadsheet: control characters (bytes below 0x20
// other than tab, line feed and carriage return, and 0x7f) written as \xHH; a field starting with
// = + - @ tab or carriage return, which spreadsheets read as a formula, written with an apostrophe
// first ("'=HYPERLINK(...)"); then quoted (RFC 4180) when it holds a comma, quote or line break.
// The export writes its text fields the same way but always quoted (codebook type text); numbers do
// not pass through it.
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
