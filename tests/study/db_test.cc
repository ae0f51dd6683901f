// The study database: records round-trip, uniqueness, transactions, persistence across reopening.
#include <catch2/catch.hpp>
#include <sqlite3.h>
#include <unistd.h>

#include <string>

#include "study/db.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using aplnav::study::AnswerRecord;
using aplnav::study::QueryRecord;
using aplnav::study::StudyDb;
using aplnav::test::TempDir;

TEST_CASE("study db: a participant round-trips and codes and tokens are unique") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const auto p = db.create_participant("P01", "tok1", "facility", 42, "trust");
  REQUIRE(p);
  CHECK(p->code == "P01");
  CHECK(p->seed == 42);
  CHECK(p->phase == "trust");
  CHECK(p->created_at.size() == 24);  // 2026-12-12T07:40:01.123Z
  CHECK_FALSE(db.create_participant("P01", "tok2", "facility", 1, "trust"));
  CHECK_FALSE(db.create_participant("P02", "tok1", "facility", 1, "trust"));
  CHECK(db.participant_by_token("tok1")->id == p->id);
  CHECK_FALSE(db.participant_by_token("nope"));
  db.set_phase(p->id, "specification");
  CHECK(db.participant_by_code("P01")->phase == "specification");
}

TEST_CASE("study db: everything written is there after reopening the file") {
  TempDir dir;
  std::int64_t id = 0;
  {
    StudyDb db(dir.file("s.db"));
    id = db.create_participant("P01", "tok1", "tiny", 7, "interaction")->id;
    CHECK(db.save_rules(id, "rules: []\n", "{\"rules\":[]}", false) == 1);
    CHECK(db.save_rules(id, "rules: [x]\n", "{\"rules\":[1]}", true) == 2);
    QueryRecord q{id, 1, "west->east", "{\"alternative\":\"B\"}", {1, 2, 3}, 12.5, ""};
    CHECK(db.save_query(q));
    CHECK_FALSE(db.save_query(q));
    CHECK(db.save_answer(AnswerRecord{id, 1, "B", 2, 4, "", ""}));
    CHECK_FALSE(db.save_answer(AnswerRecord{id, 1, "A", 2, 4, "", ""}));
    CHECK(db.save_questionnaire(id, "trust", {{"trust", 6}}));
    CHECK_FALSE(db.save_questionnaire(id, "trust", {{"trust", 7}}));
    db.append_session_record(id, "first");
    db.append_session_record(id, "second");
  }
  StudyDb db(dir.file("s.db"));
  CHECK(db.latest_rules(id)->revision == 2);
  CHECK(db.submitted_rules(id)->rules_yaml == "rules: [x]\n");
  const auto q = db.query(id, 1, true);
  REQUIRE(q);
  CHECK(q->image_png == std::vector<std::uint8_t>{1, 2, 3});
  CHECK(q->compute_ms == 12.5);
  CHECK(db.query(id, 1, false)->image_png.empty());
  const auto answers = db.answers(id);
  REQUIRE(answers.size() == 1);
  CHECK(answers[0].choice == "B");
  CHECK(answers[0].rating_b == 4);
  const auto items = db.questionnaire(id);
  REQUIRE(items.size() == 1);
  CHECK(items[0].value == 6);
  CHECK(db.session_records(id) == std::vector<std::string>{"first", "second"});
}

TEST_CASE("study db: an answer needs its query, and ratings outside 1..5 are refused") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const auto id = db.create_participant("P01", "tok1", "tiny", 7, "interaction")->id;
  CHECK_THROWS(db.save_answer(AnswerRecord{id, 1, "A", 3, 3, "", ""}));
  REQUIRE(db.save_query(QueryRecord{id, 1, "west->east", "{}", {}, 0.0, ""}));
  CHECK_THROWS(db.save_answer(AnswerRecord{id, 1, "A", 0, 3, "", ""}));
  CHECK_THROWS(db.save_answer(AnswerRecord{id, 1, "C", 3, 3, "", ""}));
  CHECK(db.answers(id).empty());
}

TEST_CASE("study db: a transaction not committed leaves nothing behind") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  const auto id = db.create_participant("P01", "tok1", "tiny", 7, "trust")->id;
  {
    StudyDb::Transaction tx(db);
    db.set_phase(id, "specification");
    db.append_session_record(id, "x");
  }
  CHECK(db.participant(id)->phase == "trust");
  CHECK(db.session_records(id).empty());
  {
    StudyDb::Transaction tx(db);
    db.set_phase(id, "specification");
    CHECK(db.save_questionnaire(id, "trust", {{"trust", 3}}));  // nests
    tx.commit();
  }
  CHECK(db.participant(id)->phase == "specification");
  CHECK(db.questionnaire(id).size() == 1);
}

TEST_CASE("study db: a file that is not a study database is refused with its name") {
  TempDir dir;
  const std::string path = dir.write("junk.db", std::string(4096, 'x'));
  CHECK_THROWS_WITH(StudyDb(path), Catch::Contains("junk.db") && Catch::Contains("study database"));
  CHECK_THROWS_AS(StudyDb(dir.file("no/such/dir/s.db")), aplnav::InputError);
}

TEST_CASE("study db: a second server on the same database is refused, naming the first, the lock dies with it") {
  using aplnav::study::ServeLock;
  TempDir dir;
  const std::string db = dir.file("s.db");
  {
    const ServeLock first(db);
    // another lock on the same file: what a second `aplnav serve --db s.db` takes first
    try {
      const ServeLock second(db);
      FAIL("the second server was not refused");
    } catch (const aplnav::InputError& e) {
      const std::string what = e.what();
      CHECK_THAT(what, Catch::Contains(db) && Catch::Contains("already served by another aplnav serve") &&
                           Catch::Contains("pid " + std::to_string(::getpid())));
    }
    // a different database is free
    const ServeLock other(dir.file("t.db"));
  }
  // the first one gone, the database can be served again
  CHECK_NOTHROW(ServeLock(db));
}

TEST_CASE("study db: a database another process keeps locked is named as locked, not as unusable") {
  TempDir dir;
  const std::string path = dir.file("s.db");
  { StudyDb db(path); }
  sqlite3* other = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &other) == SQLITE_OK);
  REQUIRE(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr) == SQLITE_OK);
  try {
    StudyDb db(path);
    FAIL("a locked database was opened");
  } catch (const aplnav::InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains(path) && Catch::Contains("locked by another process") &&
                                          !Catch::Contains("give --db a new file"));
  }
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  CHECK_NOTHROW(StudyDb(path));
}

TEST_CASE("study db: a condition's scenario is kept, and a database made before that table opens and gains it") {
  TempDir dir;
  const std::string path = dir.file("s.db");
  {
    StudyDb db(path);
    CHECK_FALSE(db.condition_scenario("a"));
    db.store_condition_scenario("a", "{\"lattice\":1.0}");
    db.store_condition_scenario("a", "{\"lattice\":0.5}");
  }
  {
    StudyDb db(path);
    CHECK(db.condition_scenario("a") == std::optional<std::string>("{\"lattice\":0.5}"));
  }
  // an older server's file: no condition_scenarios table
  sqlite3* old = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &old) == SQLITE_OK);
  REQUIRE(sqlite3_exec(old, "DROP TABLE condition_scenarios", nullptr, nullptr, nullptr) == SQLITE_OK);
  sqlite3_close(old);
  StudyDb db(path);
  CHECK_FALSE(db.condition_scenario("a"));
  db.store_condition_scenario("a", "{\"lattice\":2.0}");
  CHECK(db.condition_scenario("a") == std::optional<std::string>("{\"lattice\":2.0}"));
}
