// Writing a study database out as CSV files and rules.yaml files (study/export.h).
#include "study/export.h"

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "learning/study.h"
#include "study/flow.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string join(const json& list, const char* sep) {
  std::string out;
  if (!list.is_array()) return out;
  for (const json& v : list) {
    if (!out.empty()) out += sep;
    out += v.is_string() ? v.get<std::string>() : v.dump();
  }
  return out;
}

// Opens a file for writing or throws naming it.
std::ofstream open_out(const std::filesystem::path& path, std::vector<std::string>& files) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write; give --out a writable folder");
  files.push_back(path.string());
  return out;
}

// The synthetic study's participants.csv with each row's participant number (its place among the
// database's participants, 1-based, as study_results() numbers them) replaced by the participant id.
std::string with_participant_ids(const std::string& csv, const std::vector<learning::ParticipantRow>& rows,
                                 const std::vector<ParticipantRecord>& participants) {
  std::istringstream in(csv);
  std::string line, out;
  std::getline(in, line);
  out += line + "\n";  // the header: the column keeps its name, "participant"
  for (const learning::ParticipantRow& row : rows) {
    APLNAV_DEMAND(std::getline(in, line));
    const std::size_t index = static_cast<std::size_t>(row.participant);
    APLNAV_DEMAND(index >= 1 && index <= participants.size());
    out += csv_field(participants[index - 1].code) + line.substr(line.find(',')) + "\n";
  }
  return out;
}

// A participant's condition as exported ("default" for a database made before conditions were kept).
std::string condition_name(const ParticipantRecord& p) { return p.condition.empty() ? "default" : p.condition; }

}  // namespace

std::string csv_field(const std::string& s) {
  // control characters as \xHH (tab and line breaks are kept: they are text, and quoted below)
  std::string text;
  text.reserve(s.size());
  for (const char c : s) {
    const auto b = static_cast<unsigned char>(c);
    if ((b < 0x20 && b != '\t' && b != '\n' && b != '\r') || b == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof(buf), "\\x%02x", b);
      text += buf;
    } else {
      text += c;
    }
  }
  // a spreadsheet reads a field starting with = + - @ tab or carriage return as a formula: an
  // apostrophe first makes it text (and shows the field as typed)
  if (!text.empty() && std::string("=+-@\t\r").find(text[0]) != std::string::npos) text.insert(0, "'");
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

ExportSummary export_study(StudyDb& db, const std::string& out_dir) {
  namespace fs = std::filesystem;
  ExportSummary summary;
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "rules", ec);
  if (ec) throw InputError(out_dir + ": cannot create the export folder (" + ec.message() + ")");

  auto responses_csv = open_out(fs::path(out_dir) / "responses.csv", summary.files);
  auto answers_csv = open_out(fs::path(out_dir) / "answers.csv", summary.files);
  auto questionnaires_csv = open_out(fs::path(out_dir) / "questionnaires.csv", summary.files);

  // the questionnaire columns of responses.csv, in study order
  std::vector<std::pair<std::string, std::string>> q_columns;  // (questionnaire, item)
  for (const Questionnaire& q : all_questionnaires()) {
    if (q.name == "sus") continue;  // the SUS enters as its score
    for (const QuestionItem& it : q.items) q_columns.emplace_back(q.name, it.key);
  }
  responses_csv << "participant_id,condition,world,seed,phase,created_at,rules,rules_submitted_at,answers,"
                      "alternatives_chosen,alpha_all,tasks_shown,alpha_tasks";
  for (const auto& [q, item] : q_columns) responses_csv << "," << q << "." << item;
  responses_csv << ",sus_score,consent_version,consent_at\n";
  answers_csv << "participant_id,condition,iteration,task,alternative,choice,chose_alternative,time_a_s,time_b_s,"
                 "violated_a,violated_b,rating_a,rating_b,reason,query_at,answered_at,response_s,compute_ms\n";
  questionnaires_csv << "participant_id,questionnaire,item,value,answered_at\n";

  for (const ParticipantRecord& p : db.participants()) {
    ++summary.participants;
    const std::string condition = csv_field(condition_name(p));

    // the specification
    const auto rules = db.submitted_rules(p.id);
    int rule_count = 0;
    if (rules) {
      rule_count = static_cast<int>(json::parse(rules->rules_json)["rules"].size());
      auto y = open_out(fs::path(out_dir) / "rules" / (p.code + ".yaml"), summary.files);
      y << rules->rules_yaml;
    }

    // the answers, joined with their queries
    std::map<int, QueryRecord> queries;
    for (QueryRecord& q : db.queries(p.id)) queries[q.iteration] = std::move(q);
    int chosen_alternatives = 0;
    std::set<std::string> tasks_shown, tasks_alternative;
    const auto answers = db.answers(p.id);
    for (const AnswerRecord& a : answers) {
      ++summary.answers;
      const QueryRecord& q = queries.at(a.iteration);
      const json info = json::parse(q.query_json);
      const std::string alternative = info.value("alternative", "");
      const bool chose_alternative = !alternative.empty() && a.choice == alternative;
      chosen_alternatives += chose_alternative;
      tasks_shown.insert(q.task);
      if (chose_alternative) tasks_alternative.insert(q.task);
      const json& paths = info.contains("paths") ? info["paths"] : json::object();
      const auto time_of = [&](const char* label) {
        return paths.contains(label) ? fixed(paths[label].value("time_s", 0.0), 3) : std::string();
      };
      const auto violated_of = [&](const char* label) {
        return paths.contains(label) ? join(paths[label].value("violated", json::array()), ";") : std::string();
      };
      // seconds between the query being stored and answered (ISO timestamps of the same clock)
      std::string response;
      const auto shown = utc_seconds(q.created_at), answered = utc_seconds(a.answered_at);
      if (shown && answered) response = fixed(*answered - *shown, 3);
      answers_csv << csv_field(p.code) << "," << condition << "," << a.iteration << "," << csv_field(q.task) << "," << csv_field(alternative)
                  << "," << a.choice << "," << (chose_alternative ? 1 : 0) << "," << time_of("A") << ","
                  << time_of("B") << "," << csv_field(violated_of("A")) << "," << csv_field(violated_of("B")) << ","
                  << a.rating_a << "," << a.rating_b << "," << csv_field(a.reason) << "," << q.created_at << ","
                  << a.answered_at << "," << response << "," << fixed(q.compute_ms, 1) << "\n";
    }

    // the questionnaires
    std::map<std::pair<std::string, std::string>, int> values;
    std::vector<int> sus;
    for (const QuestionnaireItem& it : db.questionnaire(p.id)) {
      questionnaires_csv << csv_field(p.code) << "," << csv_field(it.questionnaire) << "," << csv_field(it.item) << "," << it.value << ","
                         << it.answered_at << "\n";
      values[{it.questionnaire, it.item}] = it.value;
      if (it.questionnaire == "sus") sus.push_back(it.value);
    }

    // alpha_all: share of answers choosing the alternative; alpha_tasks: share of the tasks shown in
    // which an alternative was chosen at least once (paper section 5.1)
    const std::size_t n = answers.size();
    responses_csv << csv_field(p.code) << "," << condition << "," << csv_field(p.world) << "," << p.seed << "," << csv_field(p.phase) << ","
                     << p.created_at << "," << rule_count << "," << (rules ? rules->created_at : "") << "," << n
                     << "," << chosen_alternatives << ","
                     << (n ? fixed(static_cast<double>(chosen_alternatives) / n, 4) : "") << "," << tasks_shown.size()
                     << ","
                     << (tasks_shown.empty()
                             ? std::string()
                             : fixed(static_cast<double>(tasks_alternative.size()) / tasks_shown.size(), 4));
    for (const auto& key : q_columns) {
      responses_csv << ",";
      if (const auto it = values.find(key); it != values.end()) responses_csv << it->second;
    }
    responses_csv << "," << (sus.size() == 10 ? fixed(sus_score(sus), 1) : "") << "," << csv_field(p.consent_version)
                  << "," << p.consent_at << "\n";
  }

  // the design's conditions, and who withdrew (nothing else of theirs is kept)
  auto conditions_csv = open_out(fs::path(out_dir) / "conditions.csv", summary.files);
  conditions_csv << "condition,settings,participants,defined_at\n";
  for (const ConditionRecord& c : db.conditions()) {
    conditions_csv << csv_field(c.name) << "," << csv_field(c.settings) << "," << c.participants << ","
                   << c.defined_at << "\n";
  }
  auto withdrawals_csv = open_out(fs::path(out_dir) / "withdrawals.csv", summary.files);
  withdrawals_csv << "participant_id,condition,phase,registered_at,withdrawn_at\n";
  for (const WithdrawalRecord& w : db.withdrawals()) {
    withdrawals_csv << csv_field(w.code) << "," << csv_field(w.condition.empty() ? "default" : w.condition) << ","
                    << csv_field(w.phase) << "," << w.registered_at << "," << w.withdrawn_at << "\n";
  }

  // the consent texts participants agreed to, each under its version
  fs::create_directories(fs::path(out_dir) / "consent", ec);
  if (ec) throw InputError(out_dir + ": cannot create the export folder's consent/ (" + ec.message() + ")");
  auto consent_csv = open_out(fs::path(out_dir) / "consent_texts.csv", summary.files);
  consent_csv << "consent_version,first_shown_at,file\n";
  for (const ConsentText& c : db.consent_texts()) {
    const std::string file = "consent/" + c.version + ".txt";
    auto t = open_out(fs::path(out_dir) / file, summary.files);
    t << c.text << "\n";
    consent_csv << csv_field(c.version) << "," << c.first_shown_at << "," << file << "\n";
  }
  return summary;
}

ExportSummary export_study(StudyDb& db, const StudyScenarios& scenarios, const std::string& out_dir,
                           const StudyResultsOptions& options) {
  ExportSummary summary = export_study(db, out_dir);
  const StudyResults results = study_results(db, scenarios, options);
  const std::filesystem::path dir(out_dir);
  auto write = [&](const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw InputError(path + ": cannot write; give --out a writable folder");
    summary.files.push_back(path);
  };
  const std::vector<ParticipantRecord> participants = db.participants();
  write((dir / "participants.csv").string(),
        with_participant_ids(learning::participants_csv(results.rows), results.rows, participants));
  write((dir / "results.txt").string(),
        learning::results_table(results.rows, "Study interface: " + std::to_string(results.rows.size()) +
                                                  " participant(s) on " + scenarios.world_names()));

  // the same per condition (a row's participant number is its place among `participants`, 1-based)
  for (const ConditionRecord& c : db.conditions()) {
    std::vector<learning::ParticipantRow> rows;
    for (const learning::ParticipantRow& row : results.rows) {
      const auto index = static_cast<std::size_t>(row.participant);
      APLNAV_DEMAND(index >= 1 && index <= participants.size());
      if (condition_name(participants[index - 1]) == c.name) rows.push_back(row);
    }
    const std::filesystem::path cdir = dir / "conditions" / c.name;
    std::error_code ec;
    std::filesystem::create_directories(cdir, ec);
    if (ec) throw InputError(cdir.string() + ": cannot create the folder (" + ec.message() + ")");
    write((cdir / "participants.csv").string(),
          with_participant_ids(learning::participants_csv(rows), rows, participants));
    write((cdir / "results.txt").string(),
          learning::results_table(rows, "Study interface, condition " + c.name + " (" + c.settings + "): " +
                                            std::to_string(rows.size()) + " participant(s) on " +
                                            (scenarios.has(c.name) ? scenarios.of(c.name).world().name
                                                                   : scenarios.world_names())));
  }
  summary.left_out = results.left_out;
  return summary;
}

// --- the experimenter's exports

BackgroundExport::BackgroundExport(StudyDb& db, StudyScenarios scenarios, std::string root,
                                   StudyResultsOptions options)
    : db_(db), scenarios_(std::move(scenarios)), root_(std::move(root)), options_(options) {}

BackgroundExport::~BackgroundExport() {
  if (thread_.joinable()) thread_.join();
}

nlohmann::json BackgroundExport::status_locked() const {
  nlohmann::json j = {{"state", state_}};
  if (state_ == "none") return j;
  j["folder"] = folder_;
  j["started_at"] = started_at_;
  if (!finished_at_.empty()) j["finished_at"] = finished_at_;
  j["files"] = files_.size();
  j["left_out"] = left_out_;
  if (!error_.empty()) j["error"] = error_;
  return j;
}

nlohmann::json BackgroundExport::status() {
  std::lock_guard lock(mutex_);
  return status_locked();
}

nlohmann::json BackgroundExport::start() {
  std::lock_guard lock(mutex_);
  if (state_ == "running") return status_locked();
  if (thread_.joinable()) thread_.join();  // the last one is over
  started_at_ = utc_now();
  std::string stamp = started_at_;
  for (char& c : stamp) {
    if (c == ':' || c == '.') c = '-';
  }
  folder_ = (std::filesystem::path(root_) / ("export-" + stamp)).string();
  finished_at_.clear();
  error_.clear();
  files_.clear();
  left_out_.clear();
  state_ = "running";
  thread_ = std::thread([this] {
    // the lowest priority (per thread on Linux; the export's own threads inherit it)
    setpriority(PRIO_PROCESS, 0, 19);
    std::string error;
    ExportSummary summary;
    try {
      summary = export_study(db_, scenarios_, folder_, options_);
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard done(mutex_);
    files_ = std::move(summary.files);
    left_out_ = std::move(summary.left_out);
    error_ = error;
    finished_at_ = utc_now();
    state_ = error.empty() ? "done" : "failed";
    done_cv_.notify_all();
  });
  return status_locked();
}

void BackgroundExport::wait() {
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [this] { return state_ != "running"; });
}

}  // namespace aplnav::study
