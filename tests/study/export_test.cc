// `aplnav study export`: the CSV files and rules.yaml files written from a study database.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>

#include "study/export.h"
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
  CHECK_THAT(participants, Catch::Contains("P01,default,tiny,9,done,") && Catch::Contains(",3,2,0.6667,2,0.5000,6,7,8,5,9,100.0,,"));
  CHECK_THAT(participants, Catch::Contains("P02,default,tiny,10,trust,") &&
                               Catch::Contains(",0,,0,0,,0,,,,,,,," + consent_version("We ask you, p\u00e4rticipant.") + ","));

  const std::string answers = read_file(dir.file("out/answers.csv"));
  CHECK_THAT(answers, Catch::Contains("P01,default,1,west->east,B,B,1,10.500,8.000,z;y,,3,4,,2026-12-12T08:00:00.000Z,"
                                      "2026-12-12T08:00:02.500Z,2.500,42.0\n"));
  CHECK_THAT(answers, Catch::Contains("P01,default,2,east->west,A,B,0,"));
  CHECK_THAT(answers, Catch::Contains(",3,4,\"shorter, \"\"safer\"\"\","));

  const std::string questionnaires = read_file(dir.file("out/questionnaires.csv"));
  CHECK(std::count(questionnaires.begin(), questionnaires.end(), '\n') == 1 + 1 + 2 + 2 + 10);
  CHECK(read_file(dir.file("out/rules/P01.yaml")) == "rules:\n  - id: z\n");

  // the consent text under its version
  const std::string v = consent_version("We ask you, p\u00e4rticipant.");
  CHECK(read_file(dir.file("out/consent/" + v + ".txt")) == "We ask you, p\u00e4rticipant.\n");
  CHECK_THAT(read_file(dir.file("out/consent_texts.csv")),
             Catch::StartsWith("consent_version,first_shown_at,file\n" + v + ",") &&
                 Catch::EndsWith(",consent/" + v + ".txt\n"));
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
  CHECK_THAT(csv, Catch::StartsWith("participant,seed,"));
  CHECK_THAT(csv, Catch::Contains("\nP-07,11,"));
  CHECK_THAT(csv, Catch::Contains("\n'=cmd,11,"));  // neutralised like every exported text field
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
  CHECK_THAT(minv, Catch::Contains("\nA1,") && Catch::Contains("\nA2,") && !Catch::Contains("\nB1,"));
  const std::string rand = read_file(dir.file("out/conditions/rand/participants.csv"));
  CHECK_THAT(rand, Catch::Contains("\nB1,") && !Catch::Contains("\nA1,"));
  CHECK(std::count(rand.begin(), rand.end(), '\n') == 2);
  CHECK_THAT(read_file(dir.file("out/conditions/rand/results.txt")),
             Catch::Contains("condition rand") && Catch::Contains("\"policy\":\"random\""));
  CHECK_THAT(read_file(dir.file("out/responses.csv")), Catch::Contains("\nB1,rand,tiny,") && !Catch::Contains("GONE"));
  CHECK_THAT(read_file(dir.file("out/answers.csv")), Catch::Contains("\nA1,minv,1,") && !Catch::Contains("GONE"));
  CHECK_THAT(read_file(dir.file("out/conditions.csv")),
             Catch::StartsWith("condition,settings,participants,defined_at\n") && Catch::Contains("\nminv,") &&
                 Catch::Contains("\nrand,"));
  CHECK_THAT(read_file(dir.file("out/withdrawals.csv")),
             Catch::StartsWith("participant_id,condition,phase,registered_at,withdrawn_at\nGONE,minv,interaction_assessment,"));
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
  const auto fine_row = [](const std::string& csv) { return csv.substr(csv.find("\nF1,")); };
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
  CHECK_THAT(mixed, Catch::Contains("\nC1,"));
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
