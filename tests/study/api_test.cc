// The study's routes without HTTP (study/api.h): tokens, the phase order, answers out of order, the
// API's own body limit, errors as replies, and the rule kinds the page is given. What only HTTP has
// (page files, limits before and while reading, headers, JSON 404s) is tested in server_test.cc.
#include <catch2/catch.hpp>
#include <set>

#include <fstream>
#include <iterator>
#include <latch>
#include <map>
#include <stdexcept>
#include <thread>

#include "study/api.h"
#include "study/flow.h"
#include "tests/test_util.h"
#include "worlds/rules.h"

using namespace aplnav::study;
using aplnav::test::TempDir;
using nlohmann::json;

namespace {

const aplnav::World& tiny() {
  static const aplnav::World w = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  return w;
}

// Query k asks the world's task k mod its task count; throws from query `throw_at` on.
class CountingEngine : public InteractionEngine {
 public:
  explicit CountingEngine(int throw_at = 1000) : throw_at_(throw_at) {}
  std::optional<PreparedQuery> next_query(const ParticipantRecord&, const std::string&,
                                          const std::vector<QueryRecord>&,
                                          const std::vector<AnswerRecord>& answers) override {
    const int k = static_cast<int>(answers.size()) + 1;
    if (k >= throw_at_) throw std::runtime_error("engine broke at query " + std::to_string(k));
    const auto& task = tiny().tasks[static_cast<std::size_t>(k) % tiny().tasks.size()];
    PreparedQuery q;
    q.task = tiny().task_name(task);
    q.info = {{"task", q.task},
              {"alternative", "A"},
              {"time_saving_s", 1.5},
              {"paths", {{"A", {{"time_s", 10.0}, {"violated", json::array()}, {"points", json::array()}, {"hash", 7}}},
                         {"B", {{"time_s", 12.0}, {"violated", json::array()}, {"points", json::array()}}}}}};
    q.image_png = {0x89, 'P', 'N', 'G', static_cast<std::uint8_t>(k)};
    return q;
  }

 private:
  int throw_at_;
};

ApiRequest with(const std::string& token, const json& body = nullptr) {
  return ApiRequest{token, body.is_null() ? std::string() : body.dump()};
}

std::string error_of(const ApiReply& r) { return r.json().value("error", std::string()); }

std::string join(StudyApi& api, const std::string& code) {
  const ApiReply r = api.join(with("", {{"participant_id", code}, {"consent", true}}));
  REQUIRE(r.status == 201);
  return r.json()["token"];
}

const json kAvoid = {{"rules", {{{"id", "z"}, {"type", "avoid"}, {"polygon", {{4, 3}, {6, 3}, {6, 5}, {4, 5}}}}}}};

// Takes a participant from registering to the interaction phase.
std::string to_interaction(StudyApi& api, const std::string& code) {
  const std::string t = join(api, code);
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 200);
  REQUIRE(api.save_rules(with(t, kAvoid)).status == 200);
  REQUIRE(api.submit_specification(with(t)).status == 200);
  const ApiReply r =
      api.questionnaire(with(t, {{"answers", {{"how_well", 7}, {"confidence", 8}}}}), "specification_assessment");
  REQUIRE(r.json()["phase"] == "interaction");
  return t;
}

json answer(int iteration, const std::string& reason = "") {
  json a = {{"iteration", iteration}, {"choice", "A"}, {"rating_a", 3}, {"rating_b", 3}};
  if (!reason.empty()) a["reason"] = reason;
  return a;
}

}  // namespace

TEST_CASE("study api: options out of range are refused naming the flag") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ApiOptions too_many;
  too_many.iterations = 21;
  CHECK_THROWS_WITH(StudyApi(tiny(), db, nullptr, nullptr, too_many), Catch::Contains("--iterations is 21"));
  ApiOptions small;
  small.max_body_bytes = 100;
  CHECK_THROWS_WITH(StudyApi(tiny(), db, nullptr, nullptr, small), Catch::Contains("at least 1024 bytes"));
}

TEST_CASE("study api: a route needs a well-formed token of a registered participant") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, {});
  const std::string t = join(api, "P1");
  const ApiReply none = api.state(with(""));
  CHECK(none.status == 401);
  CHECK_THAT(error_of(none), Catch::Contains("missing participant token"));
  CHECK(api.state(with("ABCDEF" + t.substr(6))).status == 401);  // upper case is not a token
  CHECK(api.state(with(t + "0")).status == 401);
  const ApiReply unknown = api.state(with(std::string(32, 'a')));
  CHECK(unknown.status == 401);
  CHECK(error_of(unknown) == "unknown participant token");
  const ApiReply ok = api.state(with(t));
  CHECK(ok.status == 200);
  CHECK(ok.cache_control == "no-store");
  CHECK(ok.json()["participant_id"] == "P1");
  // every route of a participant asks for it
  CHECK(api.save_rules(with("", kAvoid)).status == 401);
  CHECK(api.query_image(with(""), 1).status == 401);
  CHECK(api.answer(with("", answer(1))).status == 401);
}

TEST_CASE("study api: the steps come in the phase order, each refused outside its phase with 409") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  ApiOptions options;
  options.iterations = 1;
  StudyApi api(tiny(), db, &engine, nullptr, options);
  const std::string t = join(api, "P1");
  const auto phase_of = [&] { return api.state(with(t)).json()["phase"].get<std::string>(); };

  // trust: nothing else yet
  CHECK(phase_of() == "trust");
  const ApiReply early = api.save_rules(with(t, kAvoid));
  CHECK(early.status == 409);
  CHECK(error_of(early) == "this step belongs to the specification phase; participant P1 is in the trust phase");
  CHECK(api.query(with(t)).status == 409);
  CHECK(api.questionnaire(with(t, {{"answers", {{"how_well", 1}, {"confidence", 1}}}}), "specification_assessment")
            .status == 409);
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 200);

  // specification, then its assessment
  CHECK(phase_of() == "specification");
  CHECK(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 409);
  REQUIRE(api.save_rules(with(t, kAvoid)).status == 200);
  REQUIRE(api.submit_specification(with(t)).status == 200);
  CHECK(phase_of() == "specification_assessment");
  CHECK(api.submit_specification(with(t)).status == 409);
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"how_well", 7}, {"confidence", 8}}}}), "specification_assessment")
              .status == 200);

  // interaction: one iteration, then the last questionnaires
  CHECK(phase_of() == "interaction");
  CHECK(api.save_rules(with(t, kAvoid)).status == 409);
  CHECK(api.answer(with(t, answer(1))).json()["phase"] == "interaction_assessment");
  CHECK(api.answer(with(t, answer(2))).status == 409);
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"how_well", 5}, {"confidence", 5}}}}), "interaction_assessment")
              .status == 200);
  json sus = json::object();
  for (int i = 1; i <= 10; ++i) sus["sus_" + std::to_string(i)] = 3;
  const ApiReply done = api.questionnaire(with(t, {{"answers", sus}}), "sus");
  CHECK(done.json()["phase"] == "done");
  // the participant is not shown their SUS score unless the design says so
  CHECK_FALSE(done.json().contains("sus_score"));
  CHECK_FALSE(api.state(with(t)).json().contains("sus_score"));
  CHECK(api.questionnaire(with(t, {{"answers", sus}}), "sus").status == 409);
}

TEST_CASE("study api: the state gives the participant's SUS score only when the design shows it") {
  for (const bool shown : {false, true}) {
    INFO("show_sus_score " << shown);
    TempDir dir;
    StudyDb db(dir.file("s.db"));
    CountingEngine engine;
    ApiOptions options;
    options.iterations = 1;
    options.design.show_sus_score = shown;
    StudyApi api(tiny(), db, &engine, nullptr, options);
    const std::string t = to_interaction(api, "P1");
    REQUIRE(api.answer(with(t, answer(1))).json()["phase"] == "interaction_assessment");
    REQUIRE(api.questionnaire(with(t, {{"answers", {{"how_well", 5}, {"confidence", 5}}}}), "interaction_assessment")
                .status == 200);
    json sus = json::object();
    for (int i = 1; i <= 10; ++i) sus["sus_" + std::to_string(i)] = i % 2 ? 4 : 2;
    const json done = api.questionnaire(with(t, {{"answers", sus}}), "sus").json();
    REQUIRE(done["phase"] == "done");
    const json state = api.state(with(t)).json();
    if (shown) {
      CHECK(done["sus_score"] == 75.0);
      CHECK(state["sus_score"] == 75.0);
    } else {
      CHECK_FALSE(done.contains("sus_score"));
      CHECK_FALSE(state.contains("sus_score"));
    }
  }
}

TEST_CASE("study api: only the open query can be answered, once, and images are the participant's own") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  StudyApi api(tiny(), db, &engine, nullptr, {});
  const std::string t = to_interaction(api, "P1");
  const std::string other = to_interaction(api, "P2");
  REQUIRE(api.query(with(t)).json()["query"]["iteration"] == 1);

  // ahead of, or behind, the open query
  const ApiReply ahead = api.answer(with(t, answer(2)));
  CHECK(ahead.status == 409);
  CHECK(error_of(ahead) == "query 2 is not the open one; the open query is 1");
  REQUIRE(api.answer(with(t, answer(1))).json()["query"]["iteration"] == 2);
  const ApiReply again = api.answer(with(t, answer(1)));
  CHECK(again.status == 409);
  CHECK(error_of(again) == "query 1 is not the open one; the open query is 2");
  CHECK(api.answer(with(t, json{{"choice", "A"}})).status == 400);

  // the image of a query shown, to its participant only
  const ApiReply image = api.query_image(with(t), 1);
  CHECK(image.status == 200);
  CHECK(image.content_type == "image/png");
  CHECK(image.cache_control == "private, max-age=3600");
  CHECK(image.body.substr(1, 3) == "PNG");
  CHECK(api.query_image(with(t), 3).status == 404);
  CHECK(api.query(with(other)).json()["query"]["iteration"] == 1);
  CHECK(api.query_image(with(other), 2).status == 404);
}

TEST_CASE("study api: malformed and oversized bodies, missing engines and failing engines are replies") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine(2);
  ApiOptions options;
  options.max_body_bytes = 1024;
  StudyApi api(tiny(), db, &engine, nullptr, options);

  // bodies: the API's own limit, whatever the transport checked before
  CHECK_THAT(error_of(api.join(ApiRequest{"", "{\"participant_id\": "})), Catch::Contains("malformed JSON"));
  CHECK_THAT(error_of(api.join(ApiRequest{"", "[1]"})), Catch::Contains("must be a JSON object"));
  const ApiReply big = api.join(ApiRequest{"", std::string(1025, ' ')});
  CHECK(big.status == 413);
  CHECK(error_of(big) == "request body of 1025 bytes; at most 1024");

  // no preview engine: 503 saying what is missing
  const std::string t = to_interaction(api, "P1");
  const std::string s = join(api, "P2");
  REQUIRE(api.questionnaire(with(s, {{"answers", {{"trust", 6}}}}), "trust").status == 200);
  const ApiReply preview = api.preview(with(s, kAvoid));
  CHECK(preview.status == 503);
  CHECK_THAT(error_of(preview), Catch::Contains("no planner wired in"));

  // an engine that breaks: 500 naming the failure, with the answer kept
  REQUIRE(api.query(with(t)).json()["query"]["iteration"] == 1);
  const ApiReply broken = api.answer(with(t, answer(1)));
  CHECK(broken.status == 500);
  CHECK_THAT(error_of(broken), Catch::Contains("internal error: engine broke at query 2"));
  CHECK(db.answers(db.participant_by_code("P1")->id).size() == 1);
}

TEST_CASE("study api: the world gives each area's display name and each task's, ids kept beside them") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, {});
  const json world = api.world().json();
  const json& areas = world["areas"];
  REQUIRE(areas.size() == tiny().areas.size());
  CHECK(areas[0]["id"] == "west");
  CHECK(areas[0]["name"] == "West storage");
  CHECK(areas[1]["id"] == "east");
  CHECK(areas[1]["name"] == "East dock");
  CHECK(world["tasks"][0] == "west->east");
  CHECK(world["task_names"]["west->east"] == "West storage -> East dock");
  CHECK(world["task_names"].size() == world["tasks"].size());

  // an area without a name shows its id
  TempDir dir2;
  aplnav::World unnamed = tiny();
  for (aplnav::Area& a : unnamed.areas) a.name.clear();
  StudyDb db2(dir2.file("s.db"));
  StudyApi api2(unnamed, db2, nullptr, nullptr, {});
  const json w2 = api2.world().json();
  CHECK(w2["areas"][0]["name"] == "west");
  CHECK(w2["task_names"]["west->east"] == "west -> east");
}

TEST_CASE("study api: the world lists every rule kind of worlds/rules.h, as the page needs them") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, {});
  const ApiReply world = api.world();
  CHECK(world.status == 200);
  CHECK(world.cache_control == "no-store");  // a participant's token may pick another world
  const json kinds = world.json()["rule_kinds"];
  REQUIRE(kinds.size() == aplnav::rule_kinds().size());
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    const aplnav::RuleKind& k = aplnav::rule_kinds()[i];
    INFO(k.name);
    CHECK(kinds[i]["type"] == k.name);
    CHECK(kinds[i]["label"] == k.label);
    CHECK(kinds[i]["direction"] == k.road);
    CHECK(kinds[i]["both_ways"] == k.both_ways);
    CHECK(kinds[i]["colour"].get<std::string>().size() == 7);
    if (k.speed_factor) {
      CHECK(kinds[i]["factor"] == json{{"default", aplnav::kDefaultSpeedFactor},
                                       {"min", kSpeedFactorMin},
                                       {"min_exclusive", aplnav::kSpeedFactorMinExclusive},
                                       {"max_exclusive", aplnav::kSpeedFactorMaxExclusive}});
    } else {
      CHECK(kinds[i]["factor"].is_null());
    }
  }
  CHECK(kinds[3] == json{{"type", "speed_limit"}, {"label", "speed limit"}, {"direction", false},
                         {"both_ways", false}, {"factor", {{"default", 0.5}, {"min", 0.05}, {"min_exclusive", 0.0},
                                                           {"max_exclusive", 1.0}}},
                         {"colour", kinds[3]["colour"]}});
  const ApiReply map = api.map_image();
  CHECK(map.content_type == "image/png");
  CHECK(map.body.substr(1, 3) == "PNG");
}

TEST_CASE("study api: each condition's world is the page's and checks the rules, the default one before registering") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  static const aplnav::World facility = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/facility");
  ApiOptions options;
  StudyCondition small, large;
  small.name = "small";
  large.name = "large";
  options.design.conditions = {small, large};
  options.design.assignment = AssignmentRule::kTable;
  options.design.table = {{"P1", "small"}, {"P2", "large"}};
  StudyApi api(ConditionWorlds({&tiny(), &facility}, {{"small", 0}, {"large", 1}}), db, nullptr, nullptr, options);

  // before registration (and with a token nobody has) the first condition's world
  CHECK(api.world().json()["name"] == "tiny");
  CHECK(api.world().json()["map_url"] == "/api/world/0/map.png");
  CHECK(api.world(with(std::string(32, 'a'))).json()["name"] == "tiny");
  const std::string t1 = join(api, "P1");
  const std::string t2 = join(api, "P2");
  CHECK(api.world(with(t1)).json()["name"] == "tiny");
  const json w2 = api.world(with(t2)).json();
  CHECK(w2["name"] == facility.name);
  CHECK(w2["map_url"] == "/api/world/1/map.png");
  CHECK(w2["width_m"] == facility.grid.width_m());
  CHECK(db.participant_by_code("P2")->world == facility.name);

  // each world's map; one the study does not have is 404
  CHECK(api.map_image(1).body.substr(1, 3) == "PNG");
  CHECK(api.map_image(1).body != api.map_image(0).body);
  CHECK(api.map_image(0).body == api.map_image().body);
  CHECK(api.map_image(2).status == 404);

  // a rule beyond the tiny map lies on the facility's
  const json far = {{"rules", {{{"id", "z"}, {"type", "avoid"}, {"polygon", {{20, 20}, {22, 20}, {22, 22}, {20, 22}}}}}}};
  for (const std::string& t : {t1, t2}) {
    REQUIRE(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 200);
  }
  CHECK(api.save_rules(with(t1, far)).status == 400);
  CHECK(api.save_rules(with(t2, far)).status == 200);
}

TEST_CASE("study api: a submit racing a rules save leaves no draft after the submitted rules (phase checked under the lock)") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, {});
  const json other = {{"rules", {{{"id", "w"}, {"type", "avoid"}, {"polygon", {{1, 1}, {2, 1}, {2, 2}, {1, 2}}}}}}};
  int saves_refused = 0, both_ok = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // a participant with a draft, then a submit and a save at the same moment
    const std::string t = join(api, "R" + std::to_string(trial));
    REQUIRE(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 200);
    REQUIRE(api.save_rules(with(t, kAvoid)).status == 200);
    std::latch start(2);
    int submit_status = 0, save_status = 0;
    std::thread submit([&] {
      start.arrive_and_wait();
      submit_status = api.submit_specification(with(t)).status;
    });
    std::thread save([&] {
      start.arrive_and_wait();
      save_status = api.save_rules(with(t, other)).status;
    });
    submit.join();
    save.join();

    // the submit wins; the save is either refused (after it) or submitted with it (before it)
    INFO("trial " << trial);
    REQUIRE(submit_status == 200);
    REQUIRE((save_status == 200 || save_status == 409));
    const auto id = db.participant_by_code("R" + std::to_string(trial))->id;
    CHECK(db.latest_rules(id)->submitted);
    if (save_status == 409) {
      ++saves_refused;
      CHECK(json::parse(db.submitted_rules(id)->rules_json)["rules"][0]["id"] == "z");
    } else {
      ++both_ok;
      CHECK(json::parse(db.submitted_rules(id)->rules_json)["rules"][0]["id"] == "w");
    }
  }
  CHECK(saves_refused + both_ok == 60);
}

TEST_CASE("study api: unknown fields and values out of range are 400 naming the field, never 500") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  ApiOptions options;
  options.iterations = 5;
  StudyApi api(tiny(), db, &engine, nullptr, options);
  const auto refused = [](const ApiReply& r, const std::string& field) {
    INFO(r.body);
    CHECK(r.status == 400);
    REQUIRE(r.json().is_object());  // a readable reply, whatever the request held
    CHECK_THAT(error_of(r), Catch::Contains(field));
  };

  // registering: an unknown field, a number beyond double, text that is not UTF-8
  refused(api.join(with("", {{"participant_id", "P1"}, {"consent", true}, {"evil", 1}})), "'evil'");
  refused(api.join(ApiRequest{"", R"({"participant_id": "P1", "consent": true, "x": 1e400})"}), "'x'");
  refused(api.join(ApiRequest{"", "{\"participant_id\": \"P\xff\xfe\", \"consent\": true}"}), "participant_id");
  CHECK_FALSE(db.participant_by_code("P1"));

  // questionnaires and rules
  const std::string t = join(api, "P1");
  refused(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}, {"extra", true}}), "trust"), "'extra'");
  refused(api.questionnaire(ApiRequest{t, R"({"answers": {"trust": 18446744073709551615}})"}, "trust"), "'trust'");
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"trust", 6}}}}), "trust").status == 200);
  refused(api.save_rules(with(t, {{"rules", kAvoid["rules"]}, {"evil", 1}})), "'evil'");
  const json far_road = {{"rules", {{{"id", "r"}, {"type", "one_way_road"}, {"polygon", {{4, 3}, {6, 3}, {6, 5}, {4, 5}}},
                                     {"direction", {{4.5, 4}, {1e9, 4}}}}}}};
  refused(api.save_rules(with(t, far_road)), "direction point 2");
  const json tiny_factor = {{"rules", {{{"id", "s"}, {"type", "speed_limit"}, {"polygon", {{4, 3}, {6, 3}, {6, 5}}},
                                        {"factor", 1e-300}}}}};
  refused(api.save_rules(with(t, tiny_factor)), "factor");
  refused(api.save_rules(ApiRequest{t, R"({"rules": [{"id": "z", "type": "avoid", "polygon": [[4, 3], [1e400, 3], [6, 5]]}]})"}),
          "out of range");
  refused(api.submit_specification(with(t, {{"now", true}})), "'now'");

  // answers
  REQUIRE(api.save_rules(with(t, kAvoid)).status == 200);
  REQUIRE(api.submit_specification(with(t, json::object())).status == 200);
  REQUIRE(api.questionnaire(with(t, {{"answers", {{"how_well", 7}, {"confidence", 8}}}}), "specification_assessment")
              .status == 200);
  json huge = answer(1);
  huge["iteration"] = 18446744073709551615ULL;
  refused(api.answer(with(t, huge)), "iteration");
  json zero = answer(1);
  zero["iteration"] = 0;
  refused(api.answer(with(t, zero)), "iteration");
  json rating = answer(1);
  rating["rating_a"] = -9223372036854775807LL;
  refused(api.answer(with(t, rating)), "rating_a");
  json evil = answer(1);
  evil["evil"] = 1;
  refused(api.answer(with(t, evil)), "'evil'");
  CHECK(db.answers(db.participant_by_code("P1")->id).empty());
  CHECK(api.answer(with(t, answer(1))).status == 200);
  CHECK(api.answer(with(t, answer(2))).status == 200);
  json nul = answer(3, "because");
  nul["reason"] = std::string("=HYPERLINK(\"x\")\0", 16);
  refused(api.answer(with(t, nul)), "control character");
  CHECK(api.answer(with(t, answer(3, "tabs\tand\nlines are text"))).status == 200);
}

TEST_CASE("study api: the page's query says nothing of which path is the alternative") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  StudyApi api(tiny(), db, &engine, nullptr, {});
  const std::string t = to_interaction(api, "P1");
  for (const json& shown : {api.query(with(t)).json()["query"], api.state(with(t)).json()["query"],
                            api.answer(with(t, answer(1))).json()["query"]}) {
    INFO(shown.dump());
    REQUIRE(shown.is_object());
    // only what the page shows: the task, both paths as drawn, the iteration, whether a reason is asked
    for (const auto& [key, value] : shown.items()) {
      CHECK((key == "iteration" || key == "task" || key == "from" || key == "to" || key == "image" ||
             key == "paths" || key == "reason_asked"));
    }
    CHECK_FALSE(shown.contains("alternative"));
    CHECK_FALSE(shown.contains("time_saving_s"));
    CHECK(shown["paths"]["A"] == json{{"time_s", 10.0}, {"violated", json::array()}, {"points", json::array()}});
    CHECK(shown["paths"]["B"].size() == 3);
  }
  // the server keeps it
  const auto queries = db.queries(db.participant_by_code("P1")->id);
  REQUIRE(queries.size() == 2);
  CHECK(json::parse(queries[0].query_json)["alternative"] == "A");
  CHECK(json::parse(queries[0].query_json)["time_saving_s"] == 1.5);
}

namespace {

// CountingEngine with a final record at the end of the phase.
class FinishingEngine : public CountingEngine {
 public:
  std::vector<std::string> finish(const ParticipantRecord&, const std::string&, const std::vector<QueryRecord>& queries,
                                  const std::vector<AnswerRecord>& answers) override {
    ++finished;
    CHECK(queries.size() == answers.size());
    return {"final after " + std::to_string(answers.size())};
  }
  int finished = 0;
};

}  // namespace

TEST_CASE("study api: the end of the interaction phase stores the engine's last records and says so once") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  FinishingEngine engine;
  ApiOptions options;
  options.iterations = 2;
  std::vector<std::int64_t> ended;
  options.on_interaction_end = [&ended](std::int64_t id) { ended.push_back(id); };
  StudyApi api(tiny(), db, &engine, nullptr, options);
  const std::string t = to_interaction(api, "P1");
  REQUIRE(api.answer(with(t, answer(1))).status == 200);
  const ApiReply r = api.answer(with(t, answer(2)));
  REQUIRE(r.status == 200);
  CHECK(r.json()["phase"] == "interaction_assessment");
  CHECK(api.state(with(t)).status == 200);  // a later read does not end it again
  CHECK(engine.finished == 1);
  REQUIRE(ended.size() == 1);
  CHECK(ended[0] == db.participant_by_code("P1")->id);
  const auto records = db.session_records(ended[0]);
  REQUIRE(!records.empty());
  CHECK(records.back() == "final after 2");
}

TEST_CASE("study api: participant ids are registered without surrounding white space and in upper case") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, ApiOptions{});
  CHECK(normalised_participant_id("  p001\t") == "P001");
  CHECK(normalised_participant_id("ab-c_9") == "AB-C_9");
  const ApiReply r = api.join(with("", {{"participant_id", " p001 "}, {"consent", true}}));
  REQUIRE(r.status == 201);
  CHECK(r.json()["state"]["participant_id"] == "P001");
  const ApiReply again = api.join(with("", {{"participant_id", "P001"}, {"consent", true}}));
  CHECK(again.status == 409);
  CHECK_THAT(error_of(again), Catch::Contains("P001"));
  // white space inside an id is still refused
  CHECK(api.join(with("", {{"participant_id", "p 001"}, {"consent", true}})).status == 400);
  CHECK(api.join(with("", {{"participant_id", "   "}, {"consent", true}})).status == 400);
}

TEST_CASE("study api: with an allow-list only the listed ids register, in any case, the list's errors name file:line") {
  TempDir dir;
  dir.write("ids.txt", "# study 3, session 1\n  p001\nP002   # second\n\np-03\n");
  const auto ids = load_participant_list(dir.file("ids.txt"));
  CHECK(ids == std::set<std::string>{"P001", "P002", "P-03"});
  StudyDb db(dir.file("s.db"));
  ApiOptions opt;
  opt.allowed_participants = ids;
  StudyApi api(tiny(), db, nullptr, nullptr, opt);
  CHECK(api.join(with("", {{"participant_id", "p002"}, {"consent", true}})).status == 201);
  const ApiReply stranger = api.join(with("", {{"participant_id", "P004"}, {"consent", true}}));
  CHECK(stranger.status == 403);
  CHECK_THAT(error_of(stranger), Catch::Contains("P004") && Catch::Contains("not on this study's list"));
  CHECK(db.participants().size() == 1);

  dir.write("bad.txt", "P001\np 002\n");
  CHECK_THROWS_WITH(load_participant_list(dir.file("bad.txt")), Catch::Contains("bad.txt:2:") && Catch::Contains("'P 002'"));
  dir.write("twice.txt", "P001\np001\n");
  CHECK_THROWS_WITH(load_participant_list(dir.file("twice.txt")), Catch::Contains("twice.txt:2:") && Catch::Contains("twice"));
  dir.write("empty.txt", "# nobody yet\n\n");
  CHECK_THROWS_WITH(load_participant_list(dir.file("empty.txt")), Catch::Contains("holds no id"));
  CHECK_THROWS_WITH(load_participant_list(dir.file("missing.txt")), Catch::Contains("not found"));
  CHECK_THROWS_WITH(load_participant_list(dir.path().string()), Catch::Contains("not a regular file"));
}

TEST_CASE("study api: the consent text is versioned, offered with the world, and each consent stored with its version") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ApiOptions opt;
  opt.consent_text = "First paragraph.\n\nSecond: you may stop at any time.";
  StudyApi api(tiny(), db, nullptr, nullptr, opt);
  const json world = api.world().json();
  const std::string version = world["consent"]["version"];
  CHECK(version == consent_version(opt.consent_text));
  CHECK(world["consent"]["text"] == opt.consent_text);
  // the version the page showed is the one stored
  REQUIRE(api.join(with("", {{"participant_id", "P1"}, {"consent", true}, {"consent_version", version}})).status == 201);
  CHECK(db.participant_by_code("P1")->consent_version == version);
  // a page loaded before the text changed is sent back to read the new one
  const ApiReply stale =
      api.join(with("", {{"participant_id", "P2"}, {"consent", true}, {"consent_version", consent_version("old text")}}));
  CHECK(stale.status == 409);
  CHECK_THAT(error_of(stale), Catch::Contains("consent text has changed"));
  CHECK_FALSE(db.participant_by_code("P2"));
  CHECK(api.join(with("", {{"participant_id", "P3"}, {"consent", true}, {"consent_version", 7}})).status == 400);
  // a server started with another text keeps both, and the earlier consent keeps its version
  ApiOptions next = opt;
  next.consent_text = "A revised text.";
  StudyApi api2(tiny(), db, nullptr, nullptr, next);
  join(api2, "P4");
  CHECK(db.participant_by_code("P4")->consent_version == consent_version(next.consent_text));
  CHECK(db.participant_by_code("P1")->consent_version == version);
  const auto texts = db.consent_texts();
  REQUIRE(texts.size() == 2);
  CHECK(texts[0].text == opt.consent_text);
  CHECK(texts[1].text == next.consent_text);

  // a consent file: trailing white space is not part of the text; empty, non-UTF-8 and missing refused
  dir.write("consent.txt", "Be welcome.\n\n");
  CHECK(load_consent_text(dir.file("consent.txt")) == "Be welcome.");
  dir.write("blank.txt", " \n\n");
  CHECK_THROWS_WITH(load_consent_text(dir.file("blank.txt")), Catch::Contains("blank.txt") && Catch::Contains("empty"));
  dir.write("latin1.txt", "Gr\xfc\xdf" "e");
  CHECK_THROWS_WITH(load_consent_text(dir.file("latin1.txt")), Catch::Contains("not UTF-8"));
  CHECK_THROWS_WITH(load_consent_text(dir.file("none.txt")), Catch::Contains("not found"));
}

// --- conditions and the experimenter's routes

namespace {

const std::string kAdmin = "0123456789abcdef0123456789abcdef";

ApiOptions two_conditions(AssignmentRule rule = AssignmentRule::kBalanced) {
  ApiOptions o;
  StudyCondition a;
  a.name = "short";
  a.iterations = 2;
  StudyCondition b;
  b.name = "long";
  b.iterations = 3;
  b.policy = "random";
  b.seed_rule = SeedRule::kCondition;
  o.design.conditions = {a, b};
  o.design.assignment = rule;
  o.admin_token = kAdmin;
  return o;
}

json admin_row(StudyApi& api, const std::string& code) {
  const ApiReply r = api.admin_participants(with(kAdmin));
  REQUIRE(r.status == 200);
  const json all = r.json();
  for (const json& p : all["participants"]) {
    if (p["participant_id"] == code) return p;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("study api: participants are assigned to the design's conditions, each with its own budget and seed") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  StudyApi api(tiny(), db, &engine, nullptr, two_conditions());

  // four arrivals: two blocks, each holding both conditions
  std::map<std::string, int> count;
  std::vector<std::string> tokens;
  for (const char* code : {"P1", "P2", "P3", "P4"}) {
    tokens.push_back(to_interaction(api, code));
    ++count[db.participant_by_code(code)->condition];
  }
  CHECK(count == std::map<std::string, int>{{"long", 2}, {"short", 2}});

  // each participant's budget is their condition's; the seed rule "condition" gives one seed to all
  std::set<std::uint64_t> long_seeds, short_seeds;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const ParticipantRecord p = *db.participant_by_token(tokens[i]);
    const ApiReply s = api.state(with(tokens[i]));
    CHECK(s.json()["iterations"] == (p.condition == "long" ? 3 : 2));
    (p.condition == "long" ? long_seeds : short_seeds).insert(p.seed);
    int k = 1;
    std::string phase = "interaction";
    while (phase == "interaction") {
      const ApiReply r = api.answer(with(tokens[i], answer(k, reason_asked(k) ? "why" : "")));
      REQUIRE(r.status == 200);
      phase = r.json()["phase"];
      ++k;
    }
    CHECK(k - 1 == (p.condition == "long" ? 3 : 2));
  }
  CHECK(long_seeds.size() == 1);
  CHECK(short_seeds.size() == 2);

  // the experimenter sees the conditions
  const json row = admin_row(api, "P1");
  CHECK((row["condition"] == "long" || row["condition"] == "short"));
  CHECK(row["phase"] == "interaction_assessment");
  CHECK(row["answered"] == row["iterations"]);
  const json design = api.admin_participants(with(kAdmin)).json()["design"];
  CHECK(design["assignment"] == "balanced");
  CHECK(design["conditions"].size() == 2);
  CHECK(design["conditions"][1]["settings"]["policy"] == "random");
}

TEST_CASE("study api: a table assigns by id and refuses ids it does not list, the latin square rotates blocks") {
  TempDir dir;
  {
    StudyDb db(dir.file("t.db"));
    ApiOptions o = two_conditions(AssignmentRule::kTable);
    o.design.table = {{"P1", "long"}, {"P2", "short"}};
    StudyApi api(tiny(), db, nullptr, nullptr, o);
    join(api, "p2");
    join(api, "P1");
    CHECK(db.participant_by_code("P1")->condition == "long");
    CHECK(db.participant_by_code("P2")->condition == "short");
    const ApiReply r = api.join(with("", {{"participant_id", "P3"}, {"consent", true}}));
    CHECK(r.status == 403);
    CHECK_THAT(error_of(r), Catch::Contains("not in the study design's table"));
  }
  StudyDb db(dir.file("l.db"));
  StudyApi api(tiny(), db, nullptr, nullptr, two_conditions(AssignmentRule::kLatinSquare));
  std::string order;
  for (int i = 1; i <= 6; ++i) {
    join(api, "Q" + std::to_string(i));
    order += db.participant_by_code("Q" + std::to_string(i))->condition.substr(0, 1);
  }
  CHECK(order == "slls" "sl");
}

TEST_CASE("study api: a condition's settings cannot change while participants are in it") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  {
    StudyApi api(tiny(), db, nullptr, nullptr, two_conditions());
    join(api, "P1");
  }
  const std::string in = db.participant_by_code("P1")->condition;
  ApiOptions changed = two_conditions();
  for (StudyCondition& c : changed.design.conditions) {
    if (c.name == in) c.sample = 7;
  }
  CHECK_THROWS_WITH(StudyApi(tiny(), db, nullptr, nullptr, changed),
                    Catch::Contains("condition '" + in + "' has 1 participant(s)") &&
                        Catch::Contains("cannot change during a study"));
  // the other condition, empty, may change; a design without the participant's condition is refused
  ApiOptions other = two_conditions();
  for (StudyCondition& c : other.design.conditions) {
    if (c.name != in) c.sample = 7;
  }
  CHECK_NOTHROW(StudyApi(tiny(), db, nullptr, nullptr, other));
  ApiOptions without;
  without.design.conditions = {StudyCondition{}};
  CHECK_THROWS_WITH(StudyApi(tiny(), db, nullptr, nullptr, without),
                    Catch::Contains("participant P1 is in condition '" + in + "'"));
}

TEST_CASE("study api: the experimenter's routes need the experimenter token") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  {
    StudyApi none(tiny(), db, nullptr, nullptr, {});
    CHECK(none.admin_participants(with(kAdmin)).status == 404);
  }
  StudyApi api(tiny(), db, nullptr, nullptr, two_conditions());
  const std::string t = join(api, "P1");
  CHECK(api.admin_participants(with("")).status == 401);
  CHECK(api.admin_participants(with(t)).status == 401);  // a participant's token is not the experimenter's
  CHECK(api.admin_participants(with(kAdmin.substr(1) + "0")).status == 401);
  CHECK(api.admin_reissue(with(t), "P1").status == 401);
  CHECK(api.admin_withdraw(with(t, {{"confirm", "P1"}}), "P1").status == 401);
  CHECK(api.admin_export(with(t)).status == 401);
  CHECK(api.admin_export(with(kAdmin)).status == 503);  // no export folder wired in
  const ApiReply ok = api.admin_participants(with(kAdmin));
  CHECK(ok.status == 200);
  CHECK(ok.json()["participants"].size() == 1);
  CHECK(ok.json()["participants"][0]["phase"] == "trust");
  CHECK(ok.json()["participants"][0]["time_in_phase_s"].is_number());
  CHECK(ok.json()["participants"][0]["last_activity_at"].is_string());
}

TEST_CASE("study api: a re-issued token replaces the old one and continues where the participant was") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  StudyApi api(tiny(), db, &engine, nullptr, two_conditions());
  const std::string old = to_interaction(api, "P1");
  CHECK(api.answer(with(old, answer(1))).status == 200);
  // the registration's reply was lost, say: the id cannot register again, the experimenter re-issues
  CHECK(api.join(with("", {{"participant_id", "P1"}, {"consent", true}})).status == 409);
  CHECK(api.admin_reissue(with(kAdmin), "nobody").status == 404);
  const ApiReply r = api.admin_reissue(with(kAdmin), "p1");
  REQUIRE(r.status == 200);
  const std::string fresh = r.json()["token"];
  CHECK(fresh != old);
  CHECK(r.json()["link"] == "/#token=" + fresh);
  CHECK(api.state(with(old)).status == 401);
  const json s = api.state(with(fresh)).json();
  CHECK(s["phase"] == "interaction");
  CHECK(s["query"]["iteration"] == 2);
}

TEST_CASE("study api: a withdrawal deletes every row of the participant and records it") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  CountingEngine engine;
  std::vector<std::int64_t> forgotten;
  ApiOptions o;
  o.iterations = 5;
  o.admin_token = kAdmin;
  o.on_withdraw = [&forgotten](std::int64_t id) { forgotten.push_back(id); };
  StudyApi api(tiny(), db, &engine, nullptr, o);
  const std::string t1 = to_interaction(api, "P1");
  CHECK(api.answer(with(t1, answer(1))).status == 200);
  CHECK(api.answer(with(t1, answer(2))).status == 200);
  CHECK(api.answer(with(t1, answer(3, "a reason to forget"))).status == 200);
  const std::string t2 = to_interaction(api, "P2");
  const ParticipantRecord p1 = *db.participant_by_code("P1");

  // confirmed by naming the participant
  CHECK(api.admin_withdraw(with(kAdmin), "P1").status == 400);
  const ApiReply wrong = api.admin_withdraw(with(kAdmin, {{"confirm", "P2"}}), "P1");
  CHECK(wrong.status == 400);
  CHECK_THAT(error_of(wrong), Catch::Contains("{\"confirm\": \"P1\"}"));
  CHECK(api.admin_withdraw(with(kAdmin, {{"confirm", "P9"}}), "P9").status == 404);
  const ApiReply done = api.admin_withdraw(with(kAdmin, {{"confirm", "p1"}}), "P1");
  REQUIRE(done.status == 200);
  CHECK(forgotten == std::vector<std::int64_t>{p1.id});
  CHECK(api.admin_withdraw(with(kAdmin, {{"confirm", "P1"}}), "P1").status == 409);

  // nothing of P1 is left; P2 is untouched
  CHECK_FALSE(db.participant_by_code("P1"));
  CHECK(db.answers(p1.id).empty());
  CHECK(db.queries(p1.id).empty());
  CHECK_FALSE(db.latest_rules(p1.id));
  CHECK(db.questionnaire(p1.id).empty());
  CHECK(db.session_records(p1.id).empty());
  CHECK(api.state(with(t1)).status == 401);
  CHECK(api.state(with(t2)).json()["phase"] == "interaction");
  // the raw file holds none of P1's text (secure_delete, the log truncated)
  {
    std::ifstream in(dir.file("s.db"), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(bytes.find("a reason to forget") == std::string::npos);
    CHECK(bytes.find(t1) == std::string::npos);
  }

  // recorded, shown, and the id cannot come back
  const auto w = db.withdrawal("P1");
  REQUIRE(w);
  CHECK(w->condition == p1.condition);
  CHECK(w->phase == "interaction");
  const json overview = api.admin_participants(with(kAdmin)).json();
  CHECK(overview["participants"].size() == 1);
  CHECK(overview["withdrawn"].size() == 1);
  CHECK(overview["withdrawn"][0]["participant_id"] == "P1");
  const ApiReply again = api.join(with("", {{"participant_id", "P1"}, {"consent", true}}));
  CHECK(again.status == 409);
  CHECK_THAT(error_of(again), Catch::Contains("withdrew"));
  // a withdrawal still counts as an arrival: the next block of the balanced order is not disturbed
  CHECK(db.arrivals() == 2);
}
