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
