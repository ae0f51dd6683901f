// `aplnav study export`: the CSV files and rules.yaml files written from a study database.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "learning/learn.h"
#include "learning/session_log.h"
#include "study/export.h"
#include "study/flow.h"
#include "study/learner.h"
#include "study/scenarios.h"
#include "tests/study/tiny_study.h"
#include "tests/test_util.h"

using namespace aplnav::study;
using aplnav::test::read_file;
using aplnav::test::TempDir;

namespace {

// One participant who answered three queries on two tasks, choosing the alternative twice, both on
// west->east, and every questionnaire; one who only registered.
void fill(StudyDb& db) {
  const auto id = db.create_participant("P01", "t1", "tiny", 9, "done")->id;
  db.save_rules(id, "rules:\n  - id: z\n", "{\"rules\":[{\"id\":\"z\"}]}", true);
  const char* tasks[3] = {"west->east", "east->west", "west->east"};
  const char* alternative[3] = {"B", "A", "A"};
  const char* choice[3] = {"B", "B", "A"};
  for (int k = 1; k <= 3; ++k) {
    const std::string info = std::string("{\"alternative\":\"") + alternative[k - 1] +
                             "\",\"paths\":{\"A\":{\"time_s\":10.5,\"violated\":[\"z\",\"y\"]},"
                             "\"B\":{\"time_s\":8,\"violated\":[]}}}";
    REQUIRE(db.save_query(QueryRecord{id, k, tasks[k - 1], info, {}, 42.0, "2026-12-12T08:00:00.000Z"}));
    REQUIRE(db.save_answer(AnswerRecord{id, k, choice[k - 1], 3, 4, k == 3 ? "shorter, \"safer\"" : "",
                                        "2026-12-12T08:00:02.500Z"}));
  }
  db.save_questionnaire(id, "trust", {{"trust", 6}});
  db.save_questionnaire(id, "specification_assessment", {{"how_well", 7}, {"confidence", 8}});
  db.save_questionnaire(id, "interaction_assessment", {{"how_well", 5}, {"confidence", 9}});
  std::vector<std::pair<std::string, int>> sus;
  for (int i = 1; i <= 10; ++i) sus.emplace_back("sus_" + std::to_string(i), i % 2 ? 5 : 1);
  db.save_questionnaire(id, "sus", sus);
  const std::string version = db.store_consent_text("We ask you, p\u00e4rticipant.");
  db.create_participant("P02", "t2", "tiny", 10, "trust", version);
}

// Submits `rules` for a participant of the interaction phase, answers A to the engine's first two
// queries and ends the phase, as the server stores them.
void finish_two_queries(StudyDb& db, LearnerInteraction& engine, const ParticipantRecord& p, const std::string& rules) {
  db.save_rules(p.id, rules, "{\"rules\":[]}", true);
  for (int k = 1; k <= 2; ++k) {
    const auto q = engine.next_query(p, rules, db.queries(p.id), db.answers(p.id));
    REQUIRE(q);
    for (const std::string& r : q->session_records) db.append_session_record(p.id, r);
    REQUIRE(db.save_query({p.id, k, q->task, q->info.dump(), {}, 1.0, ""}));
    REQUIRE(db.save_answer({p.id, k, "A", 3, 3, "", ""}));
  }
  db.set_phase(p.id, "interaction_assessment");
}

// Ends a participant's interaction phase as the server does: the engine's final record stored.
void finish_with_final(StudyDb& db, LearnerInteraction& engine, const ParticipantRecord& p, const std::string& rules) {
  finish_two_queries(db, engine, p, rules);
  for (const std::string& r : engine.finish(p, rules, db.queries(p.id), db.answers(p.id))) {
    db.append_session_record(p.id, r);
  }
}

std::string tiny_rules() {
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The fields of one CSV line (RFC 4180 quoting; no line breaks inside fields).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i <= line.size()) {
    std::string v;
    if (i < line.size() && line[i] == '"') {
      for (++i; i < line.size(); ++i) {
        if (line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          v += '"';
          ++i;
        } else if (line[i] == '"') {
          break;
        } else {
          v += line[i];
        }
      }
      i += 2;
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      v = line.substr(i, end - i);
      i = end + 1;
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

TEST_CASE("export: participants, answers, questionnaires and rules are written") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  fill(db);
  const auto summary = export_study(db, dir.file("out"));
  CHECK(summary.participants == 2);
  CHECK(summary.answers == 3);

  const std::string participants = read_file(dir.file("out/responses.csv"));
  CHECK_THAT(participants,
             Catch::StartsWith("participant_id,condition,world,seed,phase,created_at,rules,rules_submitted_at,answers,"
                               "alternatives_chosen,alpha_all,tasks_shown,alpha_tasks,trust.trust,"
                               "specification_assessment.how_well,specification_assessment.confidence,"
                               "interaction_assessment.how_well,interaction_assessment.confidence,sus_score,"
                               "consent_version,consent_at\n"));
  // alpha_all = 2 / 3; alpha_tasks = 1 task with an accepted alternative / 2 tasks shown; P01 consented
  // before consent versions were kept (no version), P02 to the stored text
  CHECK_THAT(participants, Catch::Contains("\"P01\",\"default\",\"tiny\",\"9\",\"done\",") && Catch::Contains(",3,2,0.6667,2,0.5000,6,7,8,5,9,100.0,,"));
  CHECK_THAT(participants, Catch::Contains("\"P02\",\"default\",\"tiny\",\"10\",\"trust\",") &&
                               Catch::Contains(",0,,0,0,,0,,,,,,,,\"" + consent_version("We ask you, p\u00e4rticipant.") + "\","));

  const std::string answers = read_file(dir.file("out/answers.csv"));
  CHECK_THAT(answers, Catch::Contains("\"P01\",\"default\",1,\"west->east\",\"B\",\"B\",1,10.500,8.000,\"z;y\",,,,3,4,,"
                                      "2026-12-12T08:00:00.000Z,2026-12-12T08:00:02.500Z,2.500,42.0\n"));
  CHECK_THAT(answers, Catch::Contains("\"P01\",\"default\",2,\"east->west\",\"A\",\"B\",0,"));
  CHECK_THAT(answers, Catch::Contains(",3,4,\"shorter, \"\"safer\"\"\","));

  const std::string questionnaires = read_file(dir.file("out/questionnaires.csv"));
  CHECK(std::count(questionnaires.begin(), questionnaires.end(), '\n') == 1 + 1 + 2 + 2 + 10);
  CHECK(read_file(dir.file("out/rules/P01.yaml")) == "rules:\n  - id: z\n");

  // the consent text under its version
  const std::string v = consent_version("We ask you, p\u00e4rticipant.");
  CHECK(read_file(dir.file("out/consent/" + v + ".txt")) == "We ask you, p\u00e4rticipant.\n");
  CHECK_THAT(read_file(dir.file("out/consent_texts.csv")),
             Catch::StartsWith("consent_version,first_shown_at,file\n\"" + v + "\",") &&
                 Catch::EndsWith(",\"consent/" + v + ".txt\"\n"));
}

TEST_CASE("export: csv fields are quoted only when needed") {
  CHECK(csv_field("plain") == "plain");
  CHECK(csv_field("a,b") == "\"a,b\"");
  CHECK(csv_field("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csv_field("two\nlines") == "\"two\nlines\"");
}

TEST_CASE("export: text fields cannot become spreadsheet formulas, and control characters are escaped") {
  // a leading = + - @ tab or carriage return gets an apostrophe (then quoting as usual)
  CHECK(csv_field("=HYPERLINK(\"http://evil.example\",\"click\")") ==
        "\"'=HYPERLINK(\"\"http://evil.example\"\",\"\"click\"\")\"");
  CHECK(csv_field("+1") == "'+1");
  CHECK(csv_field("-2+3") == "'-2+3");
  CHECK(csv_field("@SUM(A1)") == "'@SUM(A1)");
  CHECK(csv_field("\t=1") == "'\t=1");
  CHECK(csv_field("\r=1") == "\"'\r=1\"");
  CHECK(csv_field("a = b") == "a = b");
  // control characters but tab and line breaks as \xHH
  CHECK(csv_field(std::string("a\0b", 3)) == "a\\x00b");
  CHECK(csv_field("bell\x07 del\x7f") == "bell\\x07 del\\x7f");
  CHECK(csv_field("tab\tkept") == "tab\tkept");

  // as exported
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const auto id = db.create_participant("P01", "t1", "tiny", 9, "done")->id;
  REQUIRE(db.save_query(QueryRecord{id, 1, "west->east", "{\"alternative\":\"A\"}", {}, 1.0, "2026-12-12T08:00:00.000Z"}));
  REQUIRE(db.save_answer(AnswerRecord{id, 1, "A", 3, 4, std::string("=HYPERLINK(\"x\")\0", 16), "2026-12-12T08:00:01.000Z"}));
  export_study(db, dir.file("out"));
  const std::string answers = read_file(dir.file("out/answers.csv"));
  CHECK_THAT(answers, Catch::Contains(",3,4,\"'=HYPERLINK(\"\"x\"\")\\x00\","));
  CHECK(answers.find('\0') == std::string::npos);
}

TEST_CASE("export: an unwritable folder is an input error naming it") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  dir.write("file", "x");
  CHECK_THROWS_WITH(export_study(db, dir.file("file/out")), Catch::Contains("file/out"));
}

TEST_CASE("export: participants.csv names each participant by id, not by row number") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  const std::string rules((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  db.create_participant("first", "t1", "tiny", 10, "trust");  // left out: still in the trust phase
  {
    LearnerSettings settings;
    settings.iterations = 2;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), settings, nullptr);
    for (const char* code : {"P-07", "=cmd"}) {
      auto p = *db.create_participant(code, std::string("token-") + code, "tiny", 11, "interaction");
      finish_two_queries(db, engine, p, rules);
    }
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const auto summary = export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  REQUIRE(summary.left_out.size() == 1);
  const std::string csv = read_file(dir.file("out/participants.csv"));
  CHECK_THAT(csv, Catch::StartsWith("participant_id,condition,seed,"));
  CHECK_THAT(csv, Catch::Contains("\n\"P-07\",\"default\",\"11\","));
  CHECK_THAT(csv, Catch::Contains("\n\"'=cmd\",\"default\",\"11\","));  // neutralised like every exported text field
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);
}

TEST_CASE("export: each condition gets its own tables, and withdrawals and conditions are listed") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  const std::string rules((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  StudyCondition a, b;
  a.name = "minv";
  a.iterations = 2;
  b.name = "rand";
  b.policy = "random";
  b.iterations = 2;
  db.define_condition(a.name, a.settings_json());
  db.define_condition(b.name, b.settings_json());
  {
    LearnerSettings threads;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), threads,
                              {{"minv", condition_settings(a, threads)}, {"rand", condition_settings(b, threads)}},
                              nullptr);
    int n = 0;
    for (const char* code : {"A1", "B1", "A2", "GONE"}) {
      const std::string condition = code[0] == 'B' ? "rand" : "minv";
      auto p = *db.create_participant(code, std::string("token-") + code, "tiny", 20 + n++, "interaction", "",
                                      condition);
      finish_two_queries(db, engine, p, rules);
    }
    // the rand participant's session header names its condition's policy
    const auto b1 = db.participant_by_code("B1");
    CHECK(settings_from_header(db.session_records(b1->id).at(0), "B1").policy.name == "random");
  }
  REQUIRE(db.withdraw(db.participant_by_code("GONE")->id));

  StudyResultsOptions options;
  options.global_metrics = false;
  const auto summary = export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  CHECK(summary.participants == 3);
  const std::string all = read_file(dir.file("out/participants.csv"));
  CHECK(std::count(all.begin(), all.end(), '\n') == 4);
  const std::string minv = read_file(dir.file("out/conditions/minv/participants.csv"));
  CHECK_THAT(minv, Catch::StartsWith("participant_id,condition,seed,") && Catch::Contains("\n\"A1\",\"minv\",") &&
                       Catch::Contains("\n\"A2\",") && !Catch::Contains("\n\"B1\","));
  const std::string rand = read_file(dir.file("out/conditions/rand/participants.csv"));
  CHECK_THAT(rand, Catch::Contains("\n\"B1\",\"rand\",") && !Catch::Contains("\n\"A1\","));
  CHECK(std::count(rand.begin(), rand.end(), '\n') == 2);
  CHECK_THAT(read_file(dir.file("out/conditions/rand/results.txt")),
             Catch::Contains("condition rand") && Catch::Contains("\"policy\":\"random\""));
  CHECK_THAT(read_file(dir.file("out/responses.csv")), Catch::Contains("\n\"B1\",\"rand\",\"tiny\",") && !Catch::Contains("GONE"));
  CHECK_THAT(read_file(dir.file("out/answers.csv")), Catch::Contains("\n\"A1\",\"minv\",1,") && !Catch::Contains("GONE"));
  CHECK_THAT(read_file(dir.file("out/conditions.csv")),
             Catch::StartsWith("condition,settings,participants,defined_at\n") && Catch::Contains("\n\"minv\",") &&
                 Catch::Contains("\n\"rand\","));
  CHECK_THAT(read_file(dir.file("out/withdrawals.csv")),
             Catch::StartsWith("participant_id,condition,phase,registered_at,withdrawn_at\n\"GONE\",\"minv\",\"interaction_assessment\","));
  CHECK_FALSE(std::filesystem::exists(dir.file("out/rules/GONE.yaml")));
}

TEST_CASE("export: each participant is measured on their condition's scenario") {
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  const std::string rules((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto tiny = [](double lattice_m) {
    aplnav::planner::ScenarioOptions o;
    o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
    o.lattice.spacing_m = lattice_m;
    return o;
  };
  const StudyScenarios both = StudyScenarios::build({{"coarse", tiny(1.0), "t"}, {"fine", tiny(0.5), "t"}});
  StudyCondition coarse, fine;
  coarse.name = "coarse";
  coarse.iterations = 2;
  fine.name = "fine";
  fine.iterations = 2;
  LearnerSettings threads;
  const std::map<std::string, LearnerSettings> settings = {{"coarse", condition_settings(coarse, threads)},
                                                           {"fine", condition_settings(fine, threads)}};
  StudyResultsOptions options;
  options.global_metrics = false;

  // a study of both conditions, and one of the fine participant alone on the fine scenario only
  TempDir dir;
  const auto fine_row = [](const std::string& csv) { return csv.substr(csv.find("\n\"F1\",")); };
  StudyDb db(dir.file("both.db"));
  StudyDb alone(dir.file("alone.db"));
  for (StudyDb* d : {&db, &alone}) {
    d->define_condition("coarse", coarse.settings_json());
    d->define_condition("fine", fine.settings_json());
  }
  {
    LearnerInteraction engine(both, threads, settings, nullptr);
    finish_two_queries(db, engine, *db.create_participant("C1", "tc", "tiny", 21, "interaction", "", "coarse"), rules);
    finish_two_queries(db, engine, *db.create_participant("F1", "tf", "tiny", 22, "interaction", "", "fine"), rules);
    LearnerInteraction engine_fine(both.of("fine"), threads, settings, nullptr);
    finish_two_queries(alone, engine_fine, *alone.create_participant("F1", "tf", "tiny", 22, "interaction", "", "fine"),
                       rules);
  }
  export_study(db, both, dir.file("both"), options);
  export_study(alone, both.of("fine"), dir.file("alone"), options);
  const std::string mixed = read_file(dir.file("both/participants.csv"));
  CHECK(fine_row(mixed) == fine_row(read_file(dir.file("alone/participants.csv"))));
  CHECK_THAT(mixed, Catch::Contains("\n\"C1\",\"coarse\","));
  // on the coarse graph the fine participant's stored queries are not the learner's
  CHECK_THROWS_WITH(export_study(alone, both.of("coarse"), dir.file("coarse"), options),
                    Catch::Contains("participant F1, iteration 1"));
}

TEST_CASE("export: the experimenter's background export writes a new folder each time and reports it") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  fill(db);
  BackgroundExport exporter(db, aplnav::study::testing::tiny_base(), dir.file("exports"));
  CHECK(exporter.status()["state"] == "none");
  const auto first = exporter.start();
  CHECK((first["state"] == "running" || first["state"] == "done"));
  exporter.wait();
  const auto done = exporter.status();
  REQUIRE(done["state"] == "done");
  const std::string folder = done["folder"];
  CHECK_THAT(folder, Catch::StartsWith(dir.file("exports") + "/export-"));
  CHECK(std::filesystem::exists(folder + "/responses.csv"));
  CHECK(std::filesystem::exists(folder + "/participants.csv"));
  CHECK(done["files"].get<int>() > 5);
  CHECK(done["left_out"].size() == 2);  // neither participant has a session to measure
  // a second export goes to a folder of its own
  exporter.start();
  exporter.wait();
  CHECK(exporter.status()["folder"] != folder);
  // a folder that cannot be made: failed, with the reason
  BackgroundExport blocked(db, aplnav::study::testing::tiny_base(), dir.file("s.db") + "/sub");
  blocked.start();
  blocked.wait();
  CHECK(blocked.status()["state"] == "failed");
  CHECK_THAT(blocked.status()["error"].get<std::string>(), Catch::Contains("s.db/sub"));
}

TEST_CASE("export: codebook.csv has a row for every column of every file written, and no value is n/a") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  fill(db);
  StudyCondition a;
  a.name = "paper";
  a.iterations = 2;
  db.define_condition(a.name, a.settings_json());
  {
    LearnerSettings threads;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), threads, {{"paper", condition_settings(a, threads)}},
                              nullptr);
    auto p = *db.create_participant("A1", "token-A1", "tiny", 5, "interaction", "", "paper");
    finish_with_final(db, engine, p, tiny_rules());
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);

  // the codebook's (file, column) pairs
  const std::vector<std::string> codebook = lines_of(read_file(dir.file("out/codebook.csv")));
  REQUIRE(codebook.size() > 1);
  CHECK(codebook[0] == "file,column,type,unit,levels,description,questionnaire,item,item_text,scale_min,scale_max,"
                       "min_label,max_label");
  std::set<std::pair<std::string, std::string>> described;
  int items = 0;
  for (std::size_t k = 1; k < codebook.size(); ++k) {
    const auto f = csv_fields(codebook[k]);
    REQUIRE(f.size() == 13);
    CHECK_FALSE(f[2].empty());  // a type
    CHECK_FALSE(f[5].empty());  // a description
    described.insert({f[0], f[1]});
    if (f[0] == "questionnaires.csv" && !f[6].empty()) {
      ++items;
      CHECK_FALSE(f[8].empty());  // the item's text
      CHECK_FALSE(f[11].empty());
      CHECK_FALSE(f[12].empty());
    }
  }
  int expected_items = 0;
  for (const Questionnaire& q : all_questionnaires()) expected_items += static_cast<int>(q.items.size());
  CHECK(items == expected_items);  // every item with its text and anchors, the SUS's too

  // every header of every CSV file written, per-condition files under their pattern
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.file("out"))) {
    if (e.path().extension() != ".csv") continue;
    ++files;
    std::string file = std::filesystem::relative(e.path(), dir.file("out")).string();
    if (file.rfind("conditions/", 0) == 0) file = "conditions/<name>/" + e.path().filename().string();
    const std::string text = read_file(e.path().string());
    const std::vector<std::string> lines = lines_of(text);
    REQUIRE_FALSE(lines.empty());
    for (const std::string& column : csv_fields(lines[0])) {
      INFO(file << " column " << column);
      CHECK(described.count({file, column}) == 1);
    }
    // a missing value is an empty field, never n/a
    for (const std::string& line : lines) {
      for (const std::string& field : csv_fields(line)) {
        INFO(file << ": " << line);
        CHECK((field != "n/a" && field != "nan" && field != "-nan" && field != "inf"));
      }
    }
  }
  CHECK(files == 10);
  // and the codebook names no file that was not written
  for (const ExportColumn& c : export_columns()) {
    const std::string path = c.file == "conditions/<name>/participants.csv" ? "conditions/paper/participants.csv" : c.file;
    INFO(c.file);
    CHECK(std::filesystem::exists(dir.file("out/" + path)));
  }

  // every per-participant file starts with participant_id and condition
  for (const char* file : {"responses.csv", "answers.csv", "violations.csv", "questionnaires.csv", "participants.csv",
                           "conditions/paper/participants.csv", "withdrawals.csv"}) {
    INFO(file);
    CHECK_THAT(read_file(dir.file(std::string("out/") + file)), Catch::StartsWith("participant_id,condition,"));
  }
  // the simulated participants' columns are empty for a real one
  const auto participants = lines_of(read_file(dir.file("out/participants.csv")));
  REQUIRE(participants.size() == 2);
  const auto header = csv_fields(participants[0]), row = csv_fields(participants[1]);
  REQUIRE(header.size() == row.size());
  for (std::size_t k = 0; k < header.size(); ++k) {
    INFO(header[k]);
    if (header[k] == "strictness" || header[k] == "w_star_in_final_space" || header[k] == "reference_exact" ||
        header[k] == "time_ratio_global_initial") {
      CHECK(row[k].empty());
    }
    if (header[k] == "session_log") CHECK(row[k] == "sessions/A1.jsonl");
  }
}

TEST_CASE("export: ids and 64-bit seeds are written as quoted text") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const std::uint64_t seed = 18446744073709551557ULL;  // above 2^53: a double would round it
  db.create_participant("007", "t", "tiny", seed, "trust");
  export_study(db, dir.file("out"));
  CHECK_THAT(read_file(dir.file("out/responses.csv")), Catch::Contains("\n\"007\",\"default\",\"tiny\",\"18446744073709551557\","));
}

TEST_CASE("export: answers carry the extent of each rule a shown path breaks") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  {
    LearnerSettings settings;
    settings.iterations = 2;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), settings, nullptr);
    auto p = *db.create_participant("P1", "t1", "tiny", 3, "interaction");
    finish_two_queries(db, engine, p, tiny_rules());
  }
  export_study(db, dir.file("out"));

  // what the page was given, per path
  std::map<std::pair<int, std::string>, nlohmann::json> shown;
  int broken = 0;
  for (const QueryRecord& q : db.queries(db.participant_by_code("P1")->id)) {
    const auto info = nlohmann::json::parse(q.query_json);
    for (const char* label : {"A", "B"}) {
      shown[{q.iteration, label}] = info["paths"][label]["violations"];
      broken += static_cast<int>(info["paths"][label]["violations"].size());
    }
  }
  REQUIRE(broken > 0);  // the tiny world's alternatives break rules

  const auto answers = lines_of(read_file(dir.file("out/answers.csv")));
  const auto header = csv_fields(answers.at(0));
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  REQUIRE(answers.size() == 3);
  for (std::size_t k = 1; k < answers.size(); ++k) {
    const auto f = csv_fields(answers[k]);
    const int iteration = std::stoi(f[column("iteration")]);
    for (const char* label : {"A", "B"}) {
      std::string expected;
      for (const auto& v : shown[{iteration, label}]) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s%s:%.3f:%.3f", expected.empty() ? "" : ";",
                      v["rule"].get<std::string>().c_str(), v["length_m"].get<double>(), v["time_s"].get<double>());
        expected += buf;
      }
      CHECK(f[column(std::string("violations_") + (label[0] == 'A' ? "a" : "b"))] == expected);
    }
  }
  // and one row each in violations.csv, the extents exact
  const auto rows = lines_of(read_file(dir.file("out/violations.csv")));
  CHECK(static_cast<int>(rows.size()) == 1 + broken);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto f = csv_fields(rows[k]);
    REQUIRE(f.size() == 9);
    bool found = false;
    for (const auto& v : shown[{std::stoi(f[2]), f[3]}]) {
      found = found || (v["rule"] == f[5] && v["edges"].get<int>() == std::stoi(f[6]) &&
                        v["length_m"].get<double>() == std::stod(f[7]) && v["time_s"].get<double>() == std::stod(f[8]));
    }
    CHECK(found);
  }
}

TEST_CASE("export: each finished participant's session is a session log that replays to the server's w_final") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  std::vector<double> w_server;
  {
    LearnerSettings settings;
    settings.iterations = 2;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), settings, nullptr);
    auto p = *db.create_participant("P1", "t1", "tiny", 3, "interaction");
    finish_with_final(db, engine, p, tiny_rules());
    const auto final_record = nlohmann::json::parse(db.session_records(p.id).back());
    REQUIRE(final_record["type"] == "final");
    w_server = final_record["w_final"].get<std::vector<double>>();
    // one whose interaction phase is not over: no log, and said so
    auto q = *db.create_participant("P2", "t2", "tiny", 4, "interaction");
    db.save_rules(q.id, tiny_rules(), "{\"rules\":[]}", true);
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const ExportSummary summary = export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  CHECK(summary.session_logs == 1);
  REQUIRE(summary.left_out.size() == 1);
  CHECK_THAT(summary.left_out[0], Catch::Contains("P2: still in the interaction phase"));
  CHECK_FALSE(std::filesystem::exists(dir.file("out/sessions/P2.jsonl")));

  const std::string path = dir.file("out/sessions/P1.jsonl");
  const std::string written = read_file(path);
  const aplnav::learning::SessionLog log = aplnav::learning::read_session_log(path);
  CHECK(log.user == nlohmann::json{{"kind", "participant"}});
  CHECK(log.context.participant_id == std::optional<std::string>("P1"));
  CHECK(log.context.condition == std::optional<std::string>("default"));
  CHECK(log.options.policy.name == "minvertex");
  CHECK(log.options.iterations == 2);
  CHECK(log.options.seed == 3);
  CHECK(log.queries() == 2);
  CHECK_THAT(log.context.rules_yaml, Catch::Contains("rules:"));
  const nlohmann::json* final_record = log.final_record();
  REQUIRE(final_record);
  CHECK((*final_record)["w_final"].get<std::vector<double>>() == w_server);
  CHECK((*final_record)["metrics"]["final"]["time_ratio_global"].is_null());
  // the answers are the participant's: the stored choice against the side the alternative was shown on
  int alternatives = 0;
  for (const auto& r : log.records) alternatives += r["type"] == "answer" && r["choice"] == "alternative";
  int stored = 0;
  for (const QueryRecord& q : db.queries(db.participant_by_code("P1")->id)) {
    stored += nlohmann::json::parse(q.query_json)["alternative"] == "A";  // every stored answer chose A
  }
  CHECK(alternatives == stored);

  // the log verifier of `aplnav learn --resume`: every query recomputed and the final record checked,
  // nothing appended
  std::istringstream in;
  std::ostringstream out;
  aplnav::learning::PreparedSession resumed = aplnav::learning::prepare_resumed_session(path, 1, in, out);
  const aplnav::learning::SessionReport again = aplnav::learning::run_prepared_session(resumed, *resumed.user);
  CHECK(std::vector<double>(again.w_final.data(), again.w_final.data() + again.w_final.size()) == w_server);
  CHECK(read_file(path) == written);
  // and the weights of a --session command
  const aplnav::planner::Scenario scenario = aplnav::learning::session_scenario(log);
  CHECK(aplnav::learning::final_weights(log, scenario).size() == static_cast<long>(w_server.size()));

  // exporting again into the same folder gives the same log
  export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  CHECK(read_file(path) == written);
}

TEST_CASE("export: a session log whose answers the learner does not ask is an error naming the participant") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  {
    LearnerSettings settings;
    settings.iterations = 2;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), settings, nullptr);
    auto p = *db.create_participant("P1", "t1", "tiny", 3, "interaction");
    finish_with_final(db, engine, p, tiny_rules());
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const StudyResults results = study_results(db, aplnav::study::testing::tiny_base(), options);
  // a w_final other than the server's session ended with
  StudyResults other = results;
  const ScenarioOf scenario_of = [](const ParticipantRecord&) -> const aplnav::planner::Scenario& {
    return aplnav::study::testing::tiny_base();
  };
  other.sessions[0].w_final[0] += 1.0;
  CHECK_THROWS_WITH(write_session_logs(db, scenario_of, other, dir.file("logs"), options),
                    Catch::Contains("participant P1") && Catch::Contains("w_final"));
  CHECK_FALSE(std::filesystem::exists(dir.file("logs/P1.jsonl")));  // no wrong log is left
  CHECK(write_session_logs(db, scenario_of, results, dir.file("logs"), options).size() == 1);
}

TEST_CASE("export: the example analysis reads the export with its codebook and reproduces results.txt") {
  const std::string python = "/usr/bin/python3";  // Debian's, with python3-pandas and python3-scipy
  const auto have = aplnav::test::run(python + " -c 'import pandas, scipy'");
  INFO("scripts/debian-packages.txt lists python3-pandas and python3-scipy: " << have.output);
  REQUIRE(have.exit_code == 0);

  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyCondition a, b;
  a.name = "paper";
  a.iterations = 2;
  b.name = "random";
  b.policy = "random";
  b.iterations = 2;
  db.define_condition(a.name, a.settings_json());
  db.define_condition(b.name, b.settings_json());
  std::vector<std::string> seeds;
  {
    LearnerSettings threads;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), threads,
                              {{"paper", condition_settings(a, threads)}, {"random", condition_settings(b, threads)}},
                              nullptr);
    // nine participants answering A or B, some seeds above 2^53; the random condition's all with the
    // same rules (so their initial specification's metrics have no spread: those tests are n/a), the
    // paper condition's with one rule fewer or more
    const std::string full = tiny_rules();
    const std::string no_avoid = full.substr(0, full.find("  - id: walkway_avoid")) + full.substr(full.find("  - id: dock_slow"));
    const std::string no_dock = full.substr(0, full.find("  - id: dock_slow"));
    for (int k = 0; k < 9; ++k) {
      const std::string& rules = k % 2 ? full : (k % 4 == 0 ? no_avoid : no_dock);
      const std::uint64_t seed = k % 3 == 0 ? 18446744073709551557ULL - static_cast<std::uint64_t>(k) : 40 + k;
      seeds.push_back(std::to_string(seed));
      const std::string code = std::string("P0") + static_cast<char>('0' + k);
      auto p = *db.create_participant(code, "token-" + code, "tiny", seed, "interaction", "", k % 2 ? "random" : "paper");
      db.save_rules(p.id, rules, "{\"rules\":[]}", true);
      for (int i = 1; i <= 2; ++i) {
        const auto q = engine.next_query(p, rules, db.queries(p.id), db.answers(p.id));
        REQUIRE(q);
        for (const std::string& r : q->session_records) db.append_session_record(p.id, r);
        REQUIRE(db.save_query({p.id, i, q->task, q->info.dump(), {}, 1.0, ""}));
        REQUIRE(db.save_answer({p.id, i, (k + i) % 3 ? "A" : "B", 3, 3, "", ""}));
      }
      db.set_phase(p.id, "interaction_assessment");
    }
  }
  StudyResultsOptions options;
  export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  // the degenerate sample: a constant initial time ratio has no F-test, where it printed F=0.00 p < 0.001
  const std::string results = read_file(dir.file("out/conditions/random/results.txt"));
  CHECK_THAT(results, Catch::Contains("F=n/a p n/a") && !Catch::Contains("F=0.00"));
  CHECK_THAT(read_file(dir.file("out/results.txt")), !Catch::Contains("F=n/a"));
  // the logs' final records carry the measured global ratios, which a resume recomputes and checks
  for (const char* code : {"P00", "P01"}) {
    const std::string log = dir.file(std::string("out/sessions/") + code + ".jsonl");
    const std::string written = read_file(log);
    CHECK(aplnav::learning::read_session_log(log).final_record()->at("metrics").at("final").at("time_ratio_global").is_number());
    std::istringstream in;
    std::ostringstream out;
    auto resumed = aplnav::learning::prepare_resumed_session(log, 1, in, out);
    aplnav::learning::run_prepared_session(resumed, *resumed.user);
    CHECK(read_file(log) == written);
  }

  const std::string script = std::string(APLNAV_SOURCE_DIR) + "/scripts/analysis/reproduce_results.py";
  for (const std::string& condition : {std::string(), std::string(" --condition paper"), std::string(" --condition random")}) {
    const auto r = aplnav::test::run(python + " " + script + " " + dir.file("out") + condition + " --check");
    INFO(condition << ": " << r.output);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("results.txt reproduced"));
  }

  // a folder that is no export, or a condition it does not have: exit 2 naming the file
  const auto wrong = aplnav::test::run(python + " " + script + " " + dir.file("out") + " --condition none --check");
  CHECK(wrong.exit_code == 2);
  CHECK_THAT(wrong.output, Catch::Contains("error:") && Catch::Contains("conditions/none/participants.csv"));

  // the reader keeps ids and 64-bit seeds exact
  const auto read = aplnav::test::run(
      python + " -c \"import sys; sys.path.insert(0, '" + std::string(APLNAV_SOURCE_DIR) +
      "/scripts/analysis'); import aplnav_export as e; t = e.read_table('" + dir.file("out") +
      "', 'responses.csv'); print(' '.join(t.seed)); print(e.read_table('" + dir.file("out") +
      "', 'answers.csv').rating_a.dtype)\"");
  INFO(read.output);
  REQUIRE(read.exit_code == 0);
  std::string expected;
  for (const std::string& s : seeds) expected += (expected.empty() ? "" : " ") + s;
  CHECK_THAT(read.output, Catch::StartsWith(expected + "\nInt64"));
}

TEST_CASE("export: a participant whose learner had nothing to ask is listed as left out, not an error") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  // an avoid zone inside the tiny world's central block covers no edge: no constraint, no query
  const std::string rules = "rules:\n  - id: inside\n    type: avoid\n    polygon: [[5.2, 3.6], [6.8, 3.6], [6.8, 4.4], [5.2, 4.4]]\n";
  {
    LearnerSettings settings;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), settings, nullptr);
    auto p = *db.create_participant("P1", "t1", "tiny", 3, "interaction");
    db.save_rules(p.id, rules, "{\"rules\":[]}", true);
    REQUIRE_FALSE(engine.next_query(p, rules, db.queries(p.id), db.answers(p.id)));
    for (const std::string& r : engine.finish(p, rules, db.queries(p.id), db.answers(p.id))) db.append_session_record(p.id, r);
    db.set_phase(p.id, "interaction_assessment");
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const ExportSummary summary = export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  REQUIRE(summary.left_out.size() == 1);
  CHECK_THAT(summary.left_out[0], Catch::Contains("P1: the learner had no query to ask"));
  CHECK(summary.session_logs == 0);
}

TEST_CASE("export: a bayes condition's session log replays to the server's w_final too") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyCondition c;
  c.name = "vol";
  c.policy = "volume";
  c.learner = "bayes";
  c.iterations = 2;
  db.define_condition(c.name, c.settings_json());
  {
    LearnerSettings threads;
    LearnerInteraction engine(aplnav::study::testing::tiny_base(), threads, {{"vol", condition_settings(c, threads)}},
                              nullptr);
    auto p = *db.create_participant("B1", "t1", "tiny", 12, "interaction", "", "vol");
    finish_with_final(db, engine, p, tiny_rules());
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const ExportSummary summary = export_study(db, aplnav::study::testing::tiny_base(), dir.file("out"), options);
  REQUIRE(summary.session_logs == 1);
  const aplnav::learning::SessionLog log = aplnav::learning::read_session_log(dir.file("out/sessions/B1.jsonl"));
  CHECK(log.header().contains("learner"));
  CHECK(log.options.policy.name == "volume");
  CHECK(log.final_record()->contains("posterior"));
  CHECK(log.context.condition == std::optional<std::string>("vol"));
  // verified by a resume with another thread count than the export's
  const std::string written = read_file(dir.file("out/sessions/B1.jsonl"));
  std::istringstream in;
  std::ostringstream out;
  auto resumed = aplnav::learning::prepare_resumed_session(dir.file("out/sessions/B1.jsonl"), 2, in, out);
  aplnav::learning::run_prepared_session(resumed, *resumed.user);
  CHECK(read_file(dir.file("out/sessions/B1.jsonl")) == written);
}
