// Writing a study database out as CSV files, rules.yaml files and session logs (study/export.h).
#include "study/export.h"

#include <sys/resource.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "learning/feasible_space.h"
#include "learning/planner_problem.h"
#include "learning/session_log.h"
#include "learning/study.h"
#include "study/flow.h"
#include "study/learner.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// A number printed to round-trip (the shortest text that reads back as the value); empty when it is
// missing (NaN).
std::string exact(double v) { return std::isfinite(v) ? json(v).dump() : std::string(); }

std::string join(const json& list, const char* sep) {
  std::string out;
  if (!list.is_array()) return out;
  for (const json& v : list) {
    if (!out.empty()) out += sep;
    out += v.is_string() ? v.get<std::string>() : v.dump();
  }
  return out;
}

// Control characters written as \xHH and a leading formula character neutralised (see csv_field).
std::string neutralised(const std::string& s) {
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
  return text;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// A field of type text (ids, seeds, labels, free text): neutralised and always quoted, so that a
// reader sees it is text; empty (unquoted) when missing.
std::string text(const std::string& s) { return s.empty() ? std::string() : quoted(neutralised(s)); }

// A participant's condition as exported ("default" for a database made before conditions were kept).
std::string condition_name(const std::string& condition) { return condition.empty() ? "default" : condition; }
std::string condition_name(const ParticipantRecord& p) { return condition_name(p.condition); }

// The columns of participants.csv: the synthetic study's (learning/study.h ParticipantRow) with the
// participant's id and condition first; the columns only simulated participants have are empty.
struct ParticipantColumn {
  const char* column;
  const char* type;
  const char* unit;
  const char* description;
  std::function<std::string(const learning::ParticipantRow&)> value;  // empty: missing for real participants
};

const std::vector<ParticipantColumn>& participant_columns() {
  using Row = learning::ParticipantRow;
  auto integer = [](int Row::*m) { return [m](const Row& r) { return std::to_string(r.*m); }; };
  auto number = [](double Row::*m) { return [m](const Row& r) { return exact(r.*m); }; };
  auto boolean = [](bool Row::*m) { return [m](const Row& r) { return std::string(r.*m ? "1" : "0"); }; };
  static const std::vector<ParticipantColumn> columns = {
      {"seed", "text", "", "seed of the participant's learning session (64 bits, decimal)",
       [](const Row& r) { return text(std::to_string(r.seed)); }},
      {"n_rules", "integer", "", "rules in the participant's submitted specification", integer(&Row::n_rules)},
      {"n_roads", "integer", "", "roads among them (one-way and two-way)", integer(&Row::n_roads)},
      {"n_one_way", "integer", "", "one-way roads", integer(&Row::n_one_way)},
      {"n_two_way", "integer", "", "two-way roads", integer(&Row::n_two_way)},
      {"n_avoid", "integer", "", "avoid zones", integer(&Row::n_avoid)},
      {"n_speed", "integer", "", "speed limits", integer(&Row::n_speed)},
      {"n_constraints", "integer", "", "constraints the rules give on the graph (the learner's dimension)",
       integer(&Row::n_constraints)},
      {"strictness", "number", "", "a simulated participant's strictness; empty for study participants", nullptr},
      {"iterations", "integer", "", "queries answered", integer(&Row::iterations)},
      {"converged", "boolean", "", "1 if the learner had nothing left to ask before the budget was spent",
       boolean(&Row::converged)},
      {"accepted", "integer", "", "answers that chose the alternative and were accepted by the learner",
       integer(&Row::accepted)},
      {"alpha_all", "number", "", "share of answers choosing the alternative (paper section 5.1)",
       number(&Row::alpha_all)},
      {"alpha_tasks", "number", "", "share of the tasks asked in which an alternative was chosen (section 5.1)",
       number(&Row::alpha_tasks)},
      {"tasks_asked", "integer", "", "distinct tasks asked about", integer(&Row::tasks_asked)},
      {"time_ratio_task_initial", "number", "", "task time ratio of the initial specification w^0 (section 3.6)",
       number(&Row::time_ratio_task_initial)},
      {"time_ratio_task_final", "number", "", "task time ratio of the final specification w_final",
       number(&Row::time_ratio_task_final)},
      {"time_ratio_global_initial", "number", "", "global time ratio of w^0; empty with --no-global",
       number(&Row::time_ratio_global_initial)},
      {"time_ratio_global_final", "number", "", "global time ratio of w_final; empty with --no-global",
       number(&Row::time_ratio_global_final)},
      {"entropy_ratio_initial", "number", "", "entropy ratio of w^0", number(&Row::entropy_ratio_initial)},
      {"entropy_ratio_final", "number", "", "entropy ratio of w_final", number(&Row::entropy_ratio_final)},
      {"inconsistent_answers", "integer", "", "answers the learner set aside as inconsistent with earlier ones",
       integer(&Row::inconsistent_answers)},
      {"hidden_cost_excess_initial", "number", "", "simulated participants only; empty", nullptr},
      {"hidden_cost_excess_final", "number", "", "simulated participants only; empty", nullptr},
      {"w_star_in_final_space", "boolean", "", "simulated participants only; empty", nullptr},
      {"time_ratio_task_no_learning", "number", "",
       "task time ratio of the no-learning baseline (the final rule applied with zero answers)",
       number(&Row::time_ratio_task_no_learning)},
      {"time_ratio_task_w_star", "number", "", "simulated participants only; empty", nullptr},
      {"time_ratio_global_no_learning", "number", "", "global time ratio of the no-learning baseline; empty with "
       "--no-global", number(&Row::time_ratio_global_no_learning)},
      {"time_ratio_global_w_star", "number", "", "simulated participants only; empty", nullptr},
      {"entropy_ratio_no_learning", "number", "", "entropy ratio of the no-learning baseline",
       number(&Row::entropy_ratio_no_learning)},
      {"entropy_ratio_w_star", "number", "", "simulated participants only; empty", nullptr},
      {"hidden_cost_excess_no_learning", "number", "", "simulated participants only; empty", nullptr},
      {"w_star_outside_bounds", "integer", "", "simulated participants only; empty", nullptr},
      {"reference_exact", "boolean", "", "simulated participants only; empty", nullptr},
  };
  return columns;
}

const char* kParticipantsCsv = "participants.csv";
const char* kConditionParticipantsCsv = "conditions/<name>/participants.csv";

std::vector<ExportColumn> make_export_columns() {
  std::vector<ExportColumn> out;
  auto add = [&](const std::string& file, const std::string& column, const std::string& type, const std::string& unit,
                 const std::string& levels, const std::string& description) {
    ExportColumn c;
    c.file = file;
    c.column = column;
    c.type = type;
    c.unit = unit;
    c.levels = levels;
    c.description = description;
    out.push_back(c);
  };
  const std::string conditions = "";  // the design's names: see conditions.csv
  const std::string id_text = "the participant id (normalised: upper case)";
  const std::string condition_text = "the participant's condition (conditions.csv; default without a design)";
  // the two columns every per-participant file starts with
  auto keys = [&](const std::string& file) {
    add(file, "participant_id", "text", "", "", id_text);
    add(file, "condition", "category", "", conditions, condition_text);
  };
  std::string phases;
  for (Phase ph : {Phase::kTrust, Phase::kSpecification, Phase::kSpecificationAssessment, Phase::kInteraction,
                   Phase::kInteractionAssessment, Phase::kSus, Phase::kDone}) {
    phases += (phases.empty() ? "" : "|") + std::string(to_string(ph));
  }

  // responses.csv
  const std::string r = "responses.csv";
  keys(r);
  add(r, "world", "text", "", "", "name of the world the participant worked on");
  add(r, "seed", "text", "", "", "seed of the participant's learning session (64 bits, decimal)");
  add(r, "phase", "category", "", phases, "the phase the participant is in (done: finished)");
  add(r, "created_at", "timestamp", "", "", "when the participant registered");
  add(r, "rules", "integer", "", "", "rules in the submitted specification (0 before it was submitted)");
  add(r, "rules_submitted_at", "timestamp", "", "", "when the specification was submitted; empty before");
  add(r, "answers", "integer", "", "", "queries answered");
  add(r, "alternatives_chosen", "integer", "", "", "answers that chose the alternative path");
  add(r, "alpha_all", "number", "", "", "alternatives_chosen / answers (paper section 5.1); empty without answers");
  add(r, "tasks_shown", "integer", "", "", "distinct tasks asked about");
  add(r, "alpha_tasks", "number", "", "",
      "share of the tasks shown in which an alternative was chosen at least once (section 5.1); empty without answers");
  for (const Questionnaire& q : all_questionnaires()) {
    if (q.name == "sus") continue;  // the SUS enters as its score
    for (const QuestionItem& it : q.items) {
      add(r, q.name + "." + it.key, "integer", "", std::to_string(it.min) + ".." + std::to_string(it.max),
          q.title + ": " + it.text + " (empty if not answered)");
      ExportColumn& c = out.back();
      c.questionnaire = q.name;
      c.item = it.key;
      c.item_text = it.text;
      c.scale_min = it.min;
      c.scale_max = it.max;
      c.min_label = it.min_label;
      c.max_label = it.max_label;
    }
  }
  add(r, "sus_score", "number", "", "0..100",
      "System Usability Scale score (Brooke 1996: odd items answer - 1, even items 5 - answer, sum times 2.5); "
      "empty unless all ten items were answered");
  add(r, "consent_version", "text", "", "", "version of the consent text agreed to (consent_texts.csv); empty for "
      "participants from before consent versions were kept");
  add(r, "consent_at", "timestamp", "", "", "when consent was given");

  // answers.csv
  const std::string a = "answers.csv";
  keys(a);
  add(a, "iteration", "integer", "", "", "the query's number, 1-based (a session log counts from 0)");
  add(a, "task", "text", "", "", "the task, from->to (area ids)");
  add(a, "alternative", "category", "", "A|B", "which of the two paths shown was the learner's alternative");
  add(a, "choice", "category", "", "A|B", "the path the participant chose");
  add(a, "chose_alternative", "boolean", "", "", "1 if the choice was the alternative");
  for (const char* side : {"a", "b"}) {
    const std::string S = side[0] == 'a' ? "A" : "B";
    add(a, std::string("time_") + side + "_s", "number", "s", "", "duration of path " + S + " as shown");
  }
  for (const char* side : {"a", "b"}) {
    const std::string S = side[0] == 'a' ? "A" : "B";
    add(a, std::string("violated_") + side, "text", "", "", "ids of the rules path " + S + " breaks, ';'-separated");
  }
  for (const char* side : {"a", "b"}) {
    const std::string S = side[0] == 'a' ? "A" : "B";
    add(a, std::string("violations_") + side, "text", "", "",
        "how much of each rule path " + S + " breaks, as shown: rule:length_m:time_s entries, ';'-separated "
        "(one row each in violations.csv)");
  }
  add(a, "rating_a", "integer", "", "1..5", "acceptability of path A (1 not acceptable .. 5 fully)");
  add(a, "rating_b", "integer", "", "1..5", "acceptability of path B (1 not acceptable .. 5 fully)");
  add(a, "reason", "text", "", "", "the participant's free-text reason (asked every third iteration); empty if none");
  add(a, "query_at", "timestamp", "", "", "when the query was stored (shown)");
  add(a, "answered_at", "timestamp", "", "", "when the answer was stored");
  add(a, "response_s", "number", "s", "", "seconds between query_at and answered_at");
  add(a, "compute_ms", "number", "ms", "", "the server's time to select and render this query after the previous answer");

  // violations.csv
  const std::string v = "violations.csv";
  keys(v);
  add(v, "iteration", "integer", "", "", "the query's number, 1-based (answers.csv)");
  add(v, "path", "category", "", "A|B", "the path shown");
  add(v, "alternative", "boolean", "", "", "1 if this path was the learner's alternative");
  add(v, "rule", "text", "", "", "the rule's id");
  add(v, "edges", "integer", "", "", "edges of the path in the rule's penalty constraints (the learner's features)");
  add(v, "length_m", "number", "m", "",
      "the length of those edges: driven inside an avoid zone, against a road's direction, above a speed limit");
  add(v, "time_s", "number", "s", "", "their time; for a speed limit the time above the limit");

  // questionnaires.csv
  const std::string q = "questionnaires.csv";
  keys(q);
  add(q, "questionnaire", "category", "", "trust|specification_assessment|interaction_assessment|sus",
      "the questionnaire (codebook rows of file questionnaires.csv give each item's text and scale)");
  add(q, "item", "text", "", "", "the item's key");
  add(q, "value", "integer", "", "", "the answer on the item's scale");
  add(q, "answered_at", "timestamp", "", "", "when the questionnaire was submitted");

  // participants.csv and the same per condition
  for (const std::string& file : {std::string(kParticipantsCsv), std::string(kConditionParticipantsCsv)}) {
    keys(file);
    for (const ParticipantColumn& c : participant_columns()) add(file, c.column, c.type, c.unit, "", c.description);
    add(file, "session_log", "text", "", "", "the participant's session log, relative to the export folder: sessions/<participant_id>.jsonl");
  }

  // conditions.csv, withdrawals.csv, consent_texts.csv
  add("conditions.csv", "condition", "text", "", "", "the condition's name");
  add("conditions.csv", "settings", "text", "", "", "its settings (JSON: policy, learner, sample, iterations, seed)");
  add("conditions.csv", "participants", "integer", "", "", "participants registered in it (withdrawn ones not counted)");
  add("conditions.csv", "defined_at", "timestamp", "", "", "when the condition was first defined");
  const std::string w = "withdrawals.csv";
  keys(w);
  add(w, "phase", "category", "", phases, "the phase at withdrawal");
  add(w, "registered_at", "timestamp", "", "", "when the participant registered");
  add(w, "withdrawn_at", "timestamp", "", "", "when they withdrew (all their other data was deleted then)");
  const std::string c = "consent_texts.csv";
  add(c, "consent_version", "text", "", "", "version of a consent text: c and the FNV-1a hash of its bytes");
  add(c, "first_shown_at", "timestamp", "", "", "when a server first offered it");
  add(c, "file", "text", "", "", "the text, word for word, in this folder");

  // codebook.csv itself
  const std::string b = "codebook.csv";
  add(b, "file", "text", "", "", "the file, relative to the export folder");
  add(b, "column", "text", "", "", "the column");
  add(b, "type", "category", "", "text|integer|number|boolean|category|timestamp",
      "how to read it: text (a string, also when it looks like a number: read with dtype=str or colClasses = "
      "\"character\"), integer, number, boolean (0/1), category (one of levels), timestamp (ISO 8601 UTC)");
  add(b, "unit", "text", "", "", "s, m or ms; empty for none");
  add(b, "levels", "text", "", "", "a category's values ('|'-separated) or a scale's range (min..max)");
  add(b, "description", "text", "", "", "what the column holds");
  add(b, "questionnaire", "text", "", "", "for a questionnaire item: its questionnaire");
  add(b, "item", "text", "", "", "for a questionnaire item: its key");
  add(b, "item_text", "text", "", "", "for a questionnaire item: the question as the page showed it");
  add(b, "scale_min", "integer", "", "", "for a questionnaire item: the lowest answer");
  add(b, "scale_max", "integer", "", "", "for a questionnaire item: the highest answer");
  add(b, "min_label", "text", "", "", "for a questionnaire item: the label of the lowest answer");
  add(b, "max_label", "text", "", "", "for a questionnaire item: the label of the highest answer");
  return out;
}

// The header of `file` from export_columns().
std::vector<std::string> columns_of(const std::string& file) {
  std::vector<std::string> out;
  for (const ExportColumn& c : export_columns()) {
    if (c.file == file) out.push_back(c.column);
  }
  APLNAV_DEMAND(!out.empty());
  return out;
}

// A CSV file with the columns export_columns() gives it; each row must have one cell per column.
class CsvFile {
 public:
  CsvFile(const fs::path& path, const std::string& file, std::vector<std::string>& files)
      : path_(path.string()), columns_(columns_of(file).size()), out_(path, std::ios::binary) {
    if (!out_) throw InputError(path_ + ": cannot write; give --out a writable folder");
    files.push_back(path_);
    std::string header;
    for (const std::string& c : columns_of(file)) header += (header.empty() ? "" : ",") + c;
    out_ << header << "\n";
  }
  void row(const std::vector<std::string>& cells) {
    APLNAV_DEMAND(cells.size() == columns_);
    std::string line;
    for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
    out_ << line << "\n";
  }
  void close() {
    out_.close();
    if (!out_) throw InputError(path_ + ": cannot write; give --out a writable folder");
  }

 private:
  std::string path_;
  std::size_t columns_;
  std::ofstream out_;
};

// Opens a file for writing or throws naming it.
std::ofstream open_out(const fs::path& path, std::vector<std::string>& files) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write; give --out a writable folder");
  files.push_back(path.string());
  return out;
}

// participants.csv of these rows (a row's participant number is its place among `participants`, 1-based).
void write_participants(const fs::path& path, const std::string& file, const std::vector<learning::ParticipantRow>& rows,
                        const std::vector<ParticipantRecord>& participants, std::vector<std::string>& files) {
  CsvFile csv(path, file, files);
  for (const learning::ParticipantRow& row : rows) {
    const auto index = static_cast<std::size_t>(row.participant);
    APLNAV_DEMAND(index >= 1 && index <= participants.size());
    const ParticipantRecord& p = participants[index - 1];
    std::vector<std::string> cells = {text(p.code), text(condition_name(p))};
    for (const ParticipantColumn& c : participant_columns()) cells.push_back(c.value ? c.value(row) : std::string());
    cells.push_back(text("sessions/" + p.code + ".jsonl"));
    csv.row(cells);
  }
  csv.close();
}

}  // namespace

const std::vector<ExportColumn>& export_columns() {
  static const std::vector<ExportColumn> columns = make_export_columns();
  return columns;
}

std::string codebook_csv() {
  std::ostringstream out;
  std::string header;
  for (const std::string& c : columns_of("codebook.csv")) header += (header.empty() ? "" : ",") + c;
  out << header << "\n";
  auto line = [&](const ExportColumn& c) {
    out << text(c.file) << "," << text(c.column) << "," << text(c.type) << "," << text(c.unit) << "," << text(c.levels)
        << "," << text(c.description) << "," << text(c.questionnaire) << "," << text(c.item) << ","
        << text(c.item_text) << "," << (c.questionnaire.empty() ? "" : std::to_string(c.scale_min)) << ","
        << (c.questionnaire.empty() ? "" : std::to_string(c.scale_max)) << "," << text(c.min_label) << ","
        << text(c.max_label) << "\n";
  };
  for (const ExportColumn& c : export_columns()) line(c);
  // every questionnaire item, the SUS's included, as questionnaires.csv holds their answers
  for (const Questionnaire& q : all_questionnaires()) {
    for (const QuestionItem& it : q.items) {
      ExportColumn c;
      c.file = "questionnaires.csv";
      c.column = "value";
      c.type = "integer";
      c.levels = std::to_string(it.min) + ".." + std::to_string(it.max);
      c.description = q.title + ": the answer to item " + it.key + " (rows with questionnaire " + q.name +
                      " and item " + it.key + ")";
      c.questionnaire = q.name;
      c.item = it.key;
      c.item_text = it.text;
      c.scale_min = it.min;
      c.scale_max = it.max;
      c.min_label = it.min_label;
      c.max_label = it.max_label;
      line(c);
    }
  }
  return out.str();
}

std::string csv_field(const std::string& s) {
  const std::string t = neutralised(s);
  if (t.find_first_of(",\"\r\n") == std::string::npos) return t;
  return quoted(t);
}

ExportSummary export_study(StudyDb& db, const std::string& out_dir) {
  ExportSummary summary;
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "rules", ec);
  if (ec) throw InputError(out_dir + ": cannot create the export folder (" + ec.message() + ")");

  CsvFile responses_csv(fs::path(out_dir) / "responses.csv", "responses.csv", summary.files);
  CsvFile answers_csv(fs::path(out_dir) / "answers.csv", "answers.csv", summary.files);
  CsvFile violations_csv(fs::path(out_dir) / "violations.csv", "violations.csv", summary.files);
  CsvFile questionnaires_csv(fs::path(out_dir) / "questionnaires.csv", "questionnaires.csv", summary.files);

  // the questionnaire columns of responses.csv, in study order (as export_columns() lists them)
  std::vector<std::pair<std::string, std::string>> q_columns;  // (questionnaire, item)
  for (const ExportColumn& c : export_columns()) {
    if (c.file == "responses.csv" && !c.questionnaire.empty()) q_columns.emplace_back(c.questionnaire, c.item);
  }

  for (const ParticipantRecord& p : db.participants()) {
    ++summary.participants;
    const std::string id = text(p.code);
    const std::string condition = text(condition_name(p));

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
      // the extent of each broken rule as the page showed it, listed and one row each
      const auto violations_of = [&](const char* label) {
        std::string list;
        if (!paths.contains(label)) return list;
        for (const json& v : paths[label].value("violations", json::array())) {
          const std::string rule = v.value("rule", "");
          const double length = v.value("length_m", 0.0), time = v.value("time_s", 0.0);
          if (!list.empty()) list += ";";
          list += rule + ":" + fixed(length, 3) + ":" + fixed(time, 3);
          violations_csv.row({id, condition, std::to_string(a.iteration), text(label), label == alternative ? "1" : "0",
                              text(rule), std::to_string(v.value("edges", 0)), exact(length), exact(time)});
        }
        return list;
      };
      // seconds between the query being stored and answered (ISO timestamps of the same clock)
      std::string response;
      const auto shown = utc_seconds(q.created_at), answered = utc_seconds(a.answered_at);
      if (shown && answered) response = fixed(*answered - *shown, 3);
      const std::string violations_a = violations_of("A"), violations_b = violations_of("B");
      answers_csv.row({id, condition, std::to_string(a.iteration), text(q.task), text(alternative), text(a.choice),
                       chose_alternative ? "1" : "0", time_of("A"), time_of("B"), text(violated_of("A")),
                       text(violated_of("B")), text(violations_a), text(violations_b), std::to_string(a.rating_a),
                       std::to_string(a.rating_b), text(a.reason), q.created_at, a.answered_at, response,
                       fixed(q.compute_ms, 1)});
    }

    // the questionnaires
    std::map<std::pair<std::string, std::string>, int> values;
    std::vector<int> sus;
    for (const QuestionnaireItem& it : db.questionnaire(p.id)) {
      questionnaires_csv.row({id, condition, text(it.questionnaire), text(it.item), std::to_string(it.value),
                              it.answered_at});
      values[{it.questionnaire, it.item}] = it.value;
      if (it.questionnaire == "sus") sus.push_back(it.value);
    }

    // alpha_all: share of answers choosing the alternative; alpha_tasks: share of the tasks shown in
    // which an alternative was chosen at least once (paper section 5.1)
    const std::size_t n = answers.size();
    std::vector<std::string> cells = {
        id, condition, text(p.world), text(std::to_string(p.seed)), text(p.phase), p.created_at,
        std::to_string(rule_count), rules ? rules->created_at : "", std::to_string(n),
        std::to_string(chosen_alternatives), n ? fixed(static_cast<double>(chosen_alternatives) / n, 4) : "",
        std::to_string(tasks_shown.size()),
        tasks_shown.empty() ? std::string()
                            : fixed(static_cast<double>(tasks_alternative.size()) / tasks_shown.size(), 4)};
    for (const auto& key : q_columns) {
      const auto it = values.find(key);
      cells.push_back(it != values.end() ? std::to_string(it->second) : std::string());
    }
    cells.push_back(sus.size() == 10 ? fixed(sus_score(sus), 1) : "");
    cells.push_back(text(p.consent_version));
    cells.push_back(p.consent_at);
    responses_csv.row(cells);
  }
  responses_csv.close();
  answers_csv.close();
  violations_csv.close();
  questionnaires_csv.close();

  // the design's conditions, and who withdrew (nothing else of theirs is kept)
  CsvFile conditions_csv(fs::path(out_dir) / "conditions.csv", "conditions.csv", summary.files);
  for (const ConditionRecord& c : db.conditions()) {
    conditions_csv.row({text(c.name), text(c.settings), std::to_string(c.participants), c.defined_at});
  }
  conditions_csv.close();
  CsvFile withdrawals_csv(fs::path(out_dir) / "withdrawals.csv", "withdrawals.csv", summary.files);
  for (const WithdrawalRecord& w : db.withdrawals()) {
    withdrawals_csv.row({text(w.code), text(condition_name(w.condition)), text(w.phase), w.registered_at,
                         w.withdrawn_at});
  }
  withdrawals_csv.close();

  // the consent texts participants agreed to, each under its version
  fs::create_directories(fs::path(out_dir) / "consent", ec);
  if (ec) throw InputError(out_dir + ": cannot create the export folder's consent/ (" + ec.message() + ")");
  CsvFile consent_csv(fs::path(out_dir) / "consent_texts.csv", "consent_texts.csv", summary.files);
  for (const ConsentText& c : db.consent_texts()) {
    const std::string file = "consent/" + c.version + ".txt";
    auto t = open_out(fs::path(out_dir) / file, summary.files);
    t << c.text << "\n";
    consent_csv.row({text(c.version), c.first_shown_at, text(file)});
  }
  consent_csv.close();

  // what every column means
  auto codebook = open_out(fs::path(out_dir) / "codebook.csv", summary.files);
  codebook << codebook_csv();
  codebook.close();
  if (!codebook) throw InputError(out_dir + "/codebook.csv: cannot write; give --out a writable folder");
  return summary;
}

namespace {

// A study participant's answers, read from the database, given to the learner as it asks again: each
// query must be the stored one (task and both paths' hashes, as the server's session records hold them).
class StoredAnswers : public learning::StudyParticipantUser {
 public:
  StoredAnswers(std::string code, std::vector<QueryRecord> queries, std::vector<AnswerRecord> answers,
                std::vector<json> query_records)
      : code_(std::move(code)), queries_(std::move(queries)), answers_(std::move(answers)),
        query_records_(std::move(query_records)) {}

  learning::Choice choose(const learning::Query& q, const learning::Problem& problem) override {
    const std::size_t k = next_;
    const std::string where = "participant " + code_ + ", iteration " + std::to_string(k + 1);
    if (k >= answers_.size()) {
      throw InputError(where + ": the learner asks a query the database has no answer to (the session was "
                       "recorded with other settings or another scenario)");
    }
    if (k >= queries_.size() || queries_[k].iteration != answers_[k].iteration) {
      throw InputError(where + ": the answer has no stored query");
    }
    if (problem.task_name(q.task) != queries_[k].task) {
      throw InputError(where + ": the learner asks task " + problem.task_name(q.task) + " where the database has " +
                       queries_[k].task + "; the scenario or settings are not the study's");
    }
    if (k < query_records_.size()) {
      const json& r = query_records_[k];
      if (r.value("best_hash", "") != std::to_string(q.best.hash) ||
          r.value("alternative_hash", "") != std::to_string(q.alternative.hash)) {
        throw InputError(where + ": the learner's paths are not the ones the participant was shown");
      }
    }
    const std::string alternative = json::parse(queries_[k].query_json).value("alternative", "");
    ++next_;
    return answers_[k].choice == alternative ? learning::Choice::kAlternative : learning::Choice::kBest;
  }
  std::size_t used() const { return next_; }

 private:
  std::string code_;
  std::vector<QueryRecord> queries_;
  std::vector<AnswerRecord> answers_;
  std::vector<json> query_records_;
  std::size_t next_ = 0;
};

// What one participant's log is made from, read from the database before the sessions run.
struct LogJob {
  ParticipantRecord participant;
  const MeasuredParticipant* measured = nullptr;
  LearnerSettings settings;
  std::string rules_yaml;
  std::vector<QueryRecord> queries;
  std::vector<AnswerRecord> answers;
  std::vector<json> query_records;
  std::string path;
  std::string error;
};

void write_session_log(LogJob& job, const planner::Scenario& base, const planner::MetricsBaseline& baseline,
                       const StudyResultsOptions& options) {
  const ParticipantRecord& p = job.participant;
  const planner::Scenario scenario = base.with_rules(job.rules_yaml, "participant " + p.code + " rules");
  planner::MetricsOptions metrics;
  metrics.global = options.global_metrics;
  metrics.threads = 1;
  const learning::PlannerProblem problem(scenario, baseline, metrics);
  LearnerSettings settings = job.settings;
  settings.jobs = 1;  // the participants run in parallel
  const learning::SessionOptions session = session_options(settings, p.seed);

  learning::SessionContext context = learning::SessionContext::of(scenario, options.global_metrics);
  context.participant_id = p.code;
  context.condition = condition_name(p);

  // the metrics as measured (the global ratio only when this export computes it)
  const MeasuredParticipant& m = *job.measured;
  learning::KnownMetrics known{m.initial, m.no_learning, m.final_spec, std::nullopt};
  if (m.w_no_learning.size() == m.w_final.size() && m.w_final.size() > 0) known.w_no_learning = m.w_no_learning;
  if (!options.global_metrics) {
    for (learning::SpecMetrics* s : {&known.initial, &known.no_learning, &known.final_spec}) {
      s->time_ratio_global = std::numeric_limits<double>::quiet_NaN();
    }
  }

  StoredAnswers user(p.code, job.queries, job.answers, job.query_records);
  learning::RunOptions run;
  run.log_path = job.path;
  run.known_metrics = known;
  std::error_code ec;
  fs::remove(job.path, ec);  // an earlier export's log into the same folder
  const learning::SessionReport report = learning::run_session(problem, session, user, context.to_json(), run);

  // the replay must end where the server's session ended
  const std::string where = "participant " + p.code + ": the replayed session ";
  if (user.used() != job.answers.size() || report.iterations != m.answered) {
    throw InputError(where + "ends after " + std::to_string(report.iterations) + " answers, the database has " +
                     std::to_string(job.answers.size()));
  }
  if (report.w_final.size() != m.w_final.size() || report.w_final != m.w_final) {
    throw InputError(where + "gives another w_final than the server's session did");
  }
}

}  // namespace

std::vector<std::string> write_session_logs(StudyDb& db, const ScenarioOf& scenario_of, const StudyResults& results,
                                            const std::string& dir, const StudyResultsOptions& options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the folder (" + ec.message() + ")");

  // everything from the database first (the sessions then run on threads of their own)
  std::vector<LogJob> jobs;
  for (const MeasuredParticipant& m : results.sessions) {
    const auto p = db.participant(m.participant_id);
    APLNAV_DEMAND(p);
    LogJob job;
    job.participant = *p;
    job.measured = &m;
    const auto records = db.session_records(p->id);
    APLNAV_DEMAND(!records.empty());
    job.settings = settings_from_header(records.front(), p->code);
    for (const std::string& r : records) {
      json j = json::parse(r, nullptr, false);
      if (j.is_object() && j.value("type", "") == "query") job.query_records.push_back(std::move(j));
    }
    const auto rules = db.submitted_rules(p->id);
    APLNAV_DEMAND(rules);
    job.rules_yaml = rules->rules_yaml;
    job.queries = db.queries(p->id);
    job.answers = db.answers(p->id);
    job.path = (fs::path(dir) / (p->code + ".jsonl")).string();
    jobs.push_back(std::move(job));
  }

  // the metrics' baseline of each scenario, which the logs' problems need to be made; their metrics
  // are known (measured), so the global part (one search per vertex) is not computed
  std::map<const planner::Scenario*, planner::MetricsBaseline> baselines;
  planner::MetricsOptions metrics;
  metrics.global = false;
  metrics.threads = options.threads;
  for (const LogJob& job : jobs) {
    const planner::Scenario* s = &scenario_of(job.participant);
    if (!baselines.count(s)) baselines.emplace(s, planner::compute_baseline(s->graph(), metrics));
  }

  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      try {
        const planner::Scenario& s = scenario_of(jobs[k].participant);
        write_session_log(jobs[k], s, baselines.at(&s), options);
      } catch (const std::exception& e) {
        // no log rather than a wrong or partial one
        jobs[k].error = e.what();
        std::error_code ignored;
        fs::remove(jobs[k].path, ignored);
      }
    }
    learning::release_thread_lp_memory();
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::max(1, options.threads); ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();

  std::vector<std::string> written;
  for (const LogJob& job : jobs) {
    if (!job.error.empty()) throw InputError(job.error);
    written.push_back(job.path);
  }
  return written;
}

ExportSummary export_study(StudyDb& db, const StudyScenarios& scenarios, const std::string& out_dir,
                           const StudyResultsOptions& options) {
  // the scenario of each participant's session: their condition's
  const ScenarioOf scenario_of = [&scenarios](const ParticipantRecord& p) -> const planner::Scenario& {
    return scenarios.of(p);
  };
  ExportSummary summary = export_study(db, out_dir);
  const StudyResults results = study_results(db, scenarios, options);
  const fs::path dir(out_dir);
  const std::vector<ParticipantRecord> participants = db.participants();
  write_participants(dir / kParticipantsCsv, kParticipantsCsv, results.rows, participants, summary.files);
  auto write = [&](const std::string& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary);
    out << content;
    out.close();
    if (!out) throw InputError(path + ": cannot write; give --out a writable folder");
    summary.files.push_back(path);
  };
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
    const fs::path cdir = dir / "conditions" / c.name;
    std::error_code ec;
    fs::create_directories(cdir, ec);
    if (ec) throw InputError(cdir.string() + ": cannot create the folder (" + ec.message() + ")");
    write_participants(cdir / "participants.csv", kConditionParticipantsCsv, rows, participants, summary.files);
    write((cdir / "results.txt").string(),
          learning::results_table(rows, "Study interface, condition " + c.name + " (" + c.settings + "): " +
                                            std::to_string(rows.size()) + " participant(s) on " +
                                            (scenarios.has(c.name) ? scenarios.of(c.name).world().name
                                                                   : scenarios.world_names())));
  }

  // every finished participant's session as a session log
  const std::vector<std::string> logs = write_session_logs(db, scenario_of, results, (dir / "sessions").string(), options);
  summary.session_logs = static_cast<int>(logs.size());
  summary.files.insert(summary.files.end(), logs.begin(), logs.end());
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
