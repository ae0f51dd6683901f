// Real participants measured as the synthetic study measures simulated ones.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "study/planner_preview.h"
#include "tests/study/tiny_study.h"
#include "study/results.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::study;
using nlohmann::json;

namespace {

std::string tiny_rules() {
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A participant who answered `n` queries as the server stores them, choosing the alternative first.
void participate(StudyDb& db, InteractionEngine& engine, const std::string& code, int n, const std::string& phase) {
  auto p = *db.create_participant(code, "token-" + code, "tiny", 11, "interaction");
  db.save_rules(p.id, tiny_rules(), "{\"rules\":[]}", true);
  for (int k = 1; k <= n; ++k) {
    const auto q = engine.next_query(p, tiny_rules(), db.queries(p.id), db.answers(p.id));
    REQUIRE(q);
    for (const std::string& r : q->session_records) db.append_session_record(p.id, r);
    REQUIRE(db.save_query({p.id, k, q->task, q->info.dump(), {}, 1.0, ""}));
    const std::string alt = q->info["alternative"];
    REQUIRE(db.save_answer({p.id, k, k == 1 ? alt : (alt == "A" ? "B" : "A"), 3, 3, "", ""}));
  }
  db.set_phase(p.id, phase);
}

}  // namespace

TEST_CASE("study results: a finished participant's row counts their rules, answers and acceptance") {
  test::TempDir dir;
  StudyDb db(dir.file("s.db"));
  PlannerPreview preview(testing::tiny_base());
  {
    LearnerInteraction engine(testing::tiny_base(), LearnerSettings{}, nullptr);
    participate(db, engine, "P1", 3, "interaction_assessment");
    participate(db, engine, "P2", 1, "interaction");  // still choosing
  }
  db.create_participant("P3", "t3", "tiny", 12, "specification");
  StudyResultsOptions options;
  options.global_metrics = false;
  const StudyResults r = study_results(db, testing::tiny_base(), options);
  REQUIRE(r.rows.size() == 1);
  const learning::ParticipantRow& row = r.rows[0];
  CHECK(row.participant == 1);
  CHECK(row.seed == 11);
  CHECK(row.n_rules == 4);
  CHECK(row.n_one_way == 1);
  CHECK(row.n_two_way == 1);
  CHECK(row.n_avoid == 1);
  CHECK(row.n_speed == 1);
  CHECK(row.iterations == 3);
  CHECK(row.accepted == 1);
  CHECK(row.alpha_all == Approx(1.0 / 3.0));
  CHECK(row.time_ratio_task_initial >= 1.0);
  CHECK(std::isnan(row.time_ratio_global_initial));
  CHECK(std::isnan(row.strictness));
  REQUIRE(r.left_out.size() == 2);
  CHECK_THAT(r.left_out[0], Catch::Contains("P2: still in the interaction phase"));
  // the synthetic study's table reads these rows
  const std::string table = learning::results_table(r.rows, "t");
  CHECK_THAT(table, Catch::Contains("alpha_all") && Catch::Contains("no-learning"));
  // people have no hidden weights: no hidden-cost lines, and no "nan" anywhere
  CHECK(table.find("hidden") == std::string::npos);
  CHECK(table.find("nan") == std::string::npos);
}

TEST_CASE("study results: participants of another world are refused naming the world") {
  test::TempDir dir;
  StudyDb db(dir.file("s.db"));
  db.create_participant("P1", "t1", "facility", 1, "done");
  CHECK_THROWS_WITH(study_results(db, testing::tiny_base()), Catch::Contains("world 'facility', not 'tiny'"));
}

TEST_CASE("study results: the final record the engine stores gives the row a replay gives") {
  test::TempDir dir;
  StudyDb db(dir.file("s.db"));
  LearnerSettings settings;
  settings.iterations = 3;
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    participate(db, engine, "P1", 3, "interaction_assessment");
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const StudyResults replayed = study_results(db, testing::tiny_base(), options);
  // the end of the phase as the server stores it: the engine's final record
  const auto p = *db.participant_by_code("P1");
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    const auto records = engine.finish(p, tiny_rules(), db.queries(p.id), db.answers(p.id));
    REQUIRE(records.size() == 1);
    const json f = json::parse(records[0]);
    CHECK(f["type"] == "final");
    CHECK(f["answered"] == 3);
    CHECK(f["accepted"] == 1);
    db.append_session_record(p.id, records[0]);
  }
  const StudyResults stored = study_results(db, testing::tiny_base(), options);
  REQUIRE(replayed.rows.size() == 1);
  REQUIRE(stored.rows.size() == 1);
  const learning::ParticipantRow& a = replayed.rows[0];
  const learning::ParticipantRow& b = stored.rows[0];
  CHECK(a.iterations == b.iterations);
  CHECK(a.accepted == b.accepted);
  CHECK(a.alpha_all == b.alpha_all);
  CHECK(a.alpha_tasks == b.alpha_tasks);
  CHECK(a.inconsistent_answers == b.inconsistent_answers);
  CHECK(a.time_ratio_task_final == b.time_ratio_task_final);
  CHECK(a.entropy_ratio_final == b.entropy_ratio_final);
  CHECK(a.time_ratio_task_no_learning == b.time_ratio_task_no_learning);
  CHECK(learning::participants_csv(replayed.rows) == learning::participants_csv(stored.rows));

  // a malformed final record is named
  db.append_session_record(p.id, R"({"type": "final", "answered": 3})");
  CHECK_THROWS_WITH(study_results(db, testing::tiny_base(), options),
                    Catch::Contains("participant P1") && Catch::Contains("final session record"));
}

TEST_CASE("study results: participants measured in the background are read by the export, not measured again") {
  test::TempDir dir;
  StudyDb db(dir.file("s.db"));
  LearnerSettings settings;
  settings.iterations = 2;
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    participate(db, engine, "P1", 2, "interaction_assessment");
    participate(db, engine, "P2", 1, "interaction");  // not finished: not measured
  }
  StudyResultsOptions options;
  options.global_metrics = false;
  const StudyResults measured_now = study_results(db, testing::tiny_base(), options);
  {
    BackgroundMeasurer measurer(db, testing::tiny_base(), options);
    for (const ParticipantRecord& p : db.participants()) measurer.add(p.id);
    measurer.add(db.participants()[0].id);  // twice: measured once
    measurer.wait_idle();
    CHECK(measurer.errors().empty());
  }
  const auto count = [&](const std::string& code) {
    int n = 0;
    for (const std::string& r : db.session_records(db.participant_by_code(code)->id)) {
      n += json::parse(r).value("type", "") == "measured";
    }
    return n;
  };
  CHECK(count("P1") == 1);
  CHECK(count("P2") == 0);
  const StudyResults read = study_results(db, testing::tiny_base(), options);
  CHECK(learning::participants_csv(read.rows) == learning::participants_csv(measured_now.rows));
  // a record without the global ratio does not serve an export that asks for it: measured again
  options.global_metrics = true;
  const StudyResults with_global = study_results(db, testing::tiny_base(), options);
  REQUIRE(with_global.rows.size() == 1);
  CHECK_FALSE(std::isnan(with_global.rows[0].time_ratio_global_final));
  // a corrupt stored record is named
  db.append_session_record(db.participant_by_code("P1")->id, R"({"type": "measured", "answered": 2, "global": true})");
  CHECK_THROWS_WITH(study_results(db, testing::tiny_base(), options),
                    Catch::Contains("participant P1") && Catch::Contains("measured session record"));
}
