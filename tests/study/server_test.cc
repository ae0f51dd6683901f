// The study server's HTTP API, over real HTTP on a free loopback port: the page whitelist, tokens and
// isolation, error statuses with messages, request limits, the phase order, commit-before-next-query
// and resuming after a restart. The interaction phase runs against a scripted engine defined here,
// which checks what the server hands it (the learner and renderer have their own tests); the preview
// runs on the real planner.
#include <catch2/catch.hpp>
#include <chrono>

#include <memory>
#include <thread>

#include "study/learner.h"
#include "study/planner_preview.h"
#include "study/server.h"
#include "tests/study/raw_connection.h"
#include "tests/test_util.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses as a name
#include <httplib.h>

using namespace aplnav::study;
using aplnav::test::RawConnection;
using aplnav::test::status_of;
using aplnav::test::TempDir;
using nlohmann::json;

namespace {

const aplnav::World& tiny() {
  static const aplnav::World w = aplnav::load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  return w;
}

// A scripted interaction engine: query k asks task k mod 6 with path A the alternative on even k.
// Before each query it reads the database through its own connection, so a test fails if the server
// asks for the next query before the previous answer is committed.
class ScriptedEngine : public InteractionEngine {
 public:
  explicit ScriptedEngine(std::string db_path, int converge_after = 100)
      : db_path_(std::move(db_path)), converge_after_(converge_after) {}

  std::optional<PreparedQuery> next_query(const ParticipantRecord& p, const std::string& rules_yaml,
                                          const std::vector<QueryRecord>& queries,
                                          const std::vector<AnswerRecord>& answers) override {
    ++calls;
    StudyDb own(db_path_);
    committed_ok = committed_ok && own.answers(p.id).size() == answers.size() && queries.size() == answers.size();
    last_rules = rules_yaml;
    const int k = static_cast<int>(answers.size()) + 1;
    if (k > converge_after_) return std::nullopt;
    const auto& task = tiny().tasks[static_cast<std::size_t>(k % tiny().tasks.size())];
    const std::string alternative = k % 2 == 0 ? "A" : "B";
    PreparedQuery q;
    q.task = tiny().task_name(task);
    q.info = {{"task", q.task},
              {"from", tiny().areas[task.from].id},
              {"to", tiny().areas[task.to].id},
              {"alternative", alternative},
              {"paths", {{"A", {{"time_s", 10.0 + k}, {"violated", json::array({"z"})}, {"points", json::array()}}},
                         {"B", {{"time_s", 20.0 + k}, {"violated", json::array()}, {"points", json::array()}}}}}};
    q.image_png = {0x89, 'P', 'N', 'G', static_cast<std::uint8_t>(p.id), static_cast<std::uint8_t>(k)};
    q.session_records = {"query " + std::to_string(k)};
    return q;
  }

  int calls = 0;
  bool committed_ok = true;
  std::string last_rules;

 private:
  std::string db_path_;
  int converge_after_;
};

// A server on a free port of 127.0.0.1, run in a thread, stopped on destruction.
class Running {
 public:
  Running(StudyDb& db, InteractionEngine* engine, PreviewEngine* preview, ServerOptions options = {},
          const std::string& host = "127.0.0.1") {
    options.web_dir = std::string(APLNAV_SOURCE_DIR) + "/study/web";
    server_ = std::make_unique<StudyServer>(tiny(), db, engine, preview, options);
    port = server_->bind(host, 0);
    thread_ = std::thread([this] { server_->run(); });
  }
  ~Running() {
    server_->stop();
    thread_.join();
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(10);
    return c;
  }
  int port = 0;

 private:
  std::unique_ptr<StudyServer> server_;
  std::thread thread_;
};

struct Reply {
  int status = 0;
  json body;
  std::string raw;
};

Reply call_raw(const Running& s, const std::string& method, const std::string& path, const std::string& token,
               const std::string& body) {
  auto c = s.client();
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  httplib::Result r = method == "GET"   ? c.Get(path.c_str(), h)
                      : method == "PUT" ? c.Put(path.c_str(), h, body, "application/json")
                                        : c.Post(path.c_str(), h, body, "application/json");
  REQUIRE(r);
  Reply out{r->status, json(), r->body};
  if (r->get_header_value("Content-Type") == "application/json") out.body = json::parse(r->body);
  return out;
}
Reply call(const Running& s, const std::string& method, const std::string& path, const std::string& token,
           const json& body) {
  return call_raw(s, method, path, token, body.dump());
}
Reply call(const Running& s, const std::string& method, const std::string& path, const std::string& token = "") {
  return call_raw(s, method, path, token, "");
}

std::string join(const Running& s, const std::string& code) {
  const Reply r = call(s, "POST", "/api/participants", "", json{{"participant_id", code}, {"consent", true}});
  REQUIRE(r.status == 201);
  return r.body["token"];
}

const json kAvoid = {{"rules", {{{"id", "z"}, {"type", "avoid"}, {"polygon", {{4, 3}, {6, 3}, {6, 5}, {4, 5}}}}}}};

// Takes a new participant to the interaction phase.
std::string to_interaction(const Running& s, const std::string& code) {
  const std::string t = join(s, code);
  REQUIRE(call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 6}}}}).status == 200);
  REQUIRE(call(s, "PUT", "/api/rules", t, kAvoid).status == 200);
  REQUIRE(call(s, "POST", "/api/specification/submit", t).status == 200);
  const Reply r = call(s, "POST", "/api/questionnaire/specification_assessment", t,
                       json{{"answers", {{"how_well", 7}, {"confidence", 8}}}});
  REQUIRE(r.status == 200);
  REQUIRE(r.body["phase"] == "interaction");
  return t;
}

json answer(int iteration, const std::string& choice, const std::string& reason = "") {
  json a = {{"iteration", iteration}, {"choice", choice}, {"rating_a", 2}, {"rating_b", 4}};
  if (!reason.empty()) a["reason"] = reason;
  return a;
}

std::string host_header(const Running& s) { return "Host: 127.0.0.1:" + std::to_string(s.port) + "\r\n"; }

}  // namespace

TEST_CASE("study server: serves exactly the page's files and a JSON 404 for anything else") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr);
  const Reply index = call(s, "GET", "/");
  CHECK(index.status == 200);
  CHECK_THAT(index.raw, Catch::Contains("<script src=\"/app.js\">"));
  CHECK(call(s, "GET", "/app.js").status == 200);
  CHECK(call(s, "GET", "/style.css").status == 200);
  for (const char* path : {"/../study/db.h", "/%2e%2e/CMakeLists.txt", "/study/web/app.js", "/db.h",
                           "/index.html/../../CMakeLists.txt", "/api/nothing"}) {
    const Reply r = call(s, "GET", path);
    INFO(path);
    CHECK(r.status == 404);
    CHECK(r.body.contains("error"));
  }
  const Reply world = call(s, "GET", "/api/world");
  CHECK(world.status == 200);
  CHECK(world.body["name"] == "tiny");
  CHECK(world.body["tasks"].size() == 6);
  CHECK(world.body["questionnaires"]["sus"]["items"].size() == 10);
  const Reply map = call(s, "GET", "/api/world/map.png");
  CHECK(map.status == 200);
  CHECK(map.raw.substr(1, 3) == "PNG");
  // the world's own address, as world's map_url gives it; a world the study does not have is a JSON 404
  CHECK(world.body["map_url"] == "/api/world/0/map.png");
  const Reply first = call(s, "GET", "/api/world/0/map.png");
  CHECK(first.status == 200);
  CHECK(first.raw == map.raw);
  const Reply none = call(s, "GET", "/api/world/3/map.png");
  CHECK(none.status == 404);
  CHECK(none.body["error"] == "no world 3 in this study (it has 1)");
}

TEST_CASE("study server: registering needs a valid id and consent, and an id only once") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr);
  CHECK(call(s, "POST", "/api/participants", "", json{{"participant_id", "P 1"}, {"consent", true}}).status == 400);
  const Reply no_consent = call(s, "POST", "/api/participants", "", json{{"participant_id", "P1"}, {"consent", false}});
  CHECK(no_consent.status == 400);
  CHECK_THAT(no_consent.body["error"].get<std::string>(), Catch::Contains("consent"));
  const std::string token = join(s, "P1");
  CHECK(token.size() == 32);
  CHECK(call(s, "POST", "/api/participants", "", json{{"participant_id", "P1"}, {"consent", true}}).status == 409);
  CHECK(db.participant_by_code("P1")->phase == "trust");
}

TEST_CASE("study server: tokens are required and belong to one participant") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr);
  const std::string a = join(s, "PA");
  const std::string b = join(s, "PB");
  CHECK(a != b);
  CHECK(call(s, "GET", "/api/state").status == 401);
  CHECK(call(s, "GET", "/api/state", std::string(32, '0')).status == 401);
  CHECK(call(s, "GET", "/api/state", "not-a-token").status == 401);
  CHECK(call(s, "GET", "/api/state", a).body["participant_id"] == "PA");
  CHECK(call(s, "GET", "/api/state", b).body["participant_id"] == "PB");
  // what B answers changes only B
  CHECK(call(s, "POST", "/api/questionnaire/trust", b, json{{"answers", {{"trust", 9}}}}).status == 200);
  CHECK(call(s, "GET", "/api/state", a).body["phase"] == "trust");
  CHECK(db.questionnaire(db.participant_by_code("PA")->id).empty());
}

TEST_CASE("study server: malformed JSON, bad fields, off-map polygons get 400 and oversized bodies 413 with a message") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.max_body_bytes = 8192;
  Running s(db, nullptr, nullptr, options);
  const std::string t = join(s, "P1");
  const auto error_of = [](const Reply& r) { return r.body.value("error", std::string()); };

  const Reply malformed = call_raw(s, "POST", "/api/questionnaire/trust", t, std::string("{\"answers\": {"));
  CHECK(malformed.status == 400);
  CHECK_THAT(error_of(malformed), Catch::Contains("malformed JSON"));
  const Reply not_object = call_raw(s, "POST", "/api/questionnaire/trust", t, std::string("[1, 2]"));
  CHECK(not_object.status == 400);
  const Reply out_of_scale = call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 11}}}});
  CHECK(out_of_scale.status == 400);
  CHECK_THAT(error_of(out_of_scale), Catch::Contains("from 1 to 10"));

  REQUIRE(call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 5}}}}).status == 200);
  const json off_map = {{"rules", {{{"id", "z"}, {"type", "avoid"}, {"polygon", {{4, 3}, {60, 3}, {6, 5}}}}}}};
  const Reply off = call(s, "PUT", "/api/rules", t, off_map);
  CHECK(off.status == 400);
  CHECK_THAT(error_of(off), Catch::Contains("lies off the map"));
  const Reply big = call_raw(s, "PUT", "/api/rules", t, std::string(9000, ' '));
  CHECK(big.status == 413);
  CHECK_THAT(error_of(big), Catch::Contains("at most 8192"));
  // a chunked body over the limit too
  {
    auto c = s.client();
    const std::string big(9000, ' ');
    const auto r = c.Put("/api/rules", {{"Authorization", "Bearer " + t}},
                         [&](std::size_t offset, httplib::DataSink& sink) {
                           // chunked: no Content-Length for the server to check first
                           if (offset < big.size()) sink.write(big.data() + offset, 1000);
                           else sink.done();
                           return true;
                         },
                         "application/json");
    REQUIRE(r);
    CHECK(r->status == 413);
    CHECK_THAT(r->body, Catch::Contains("at most 8192"));
  }
  // nothing of it was stored
  CHECK_FALSE(db.latest_rules(db.participant_by_code("P1")->id));
  // and the server still answers
  CHECK(call(s, "PUT", "/api/rules", t, kAvoid).status == 200);
}

TEST_CASE("study server: each step belongs to its phase") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr);
  const std::string t = join(s, "P1");
  CHECK(call(s, "PUT", "/api/rules", t, kAvoid).status == 409);
  CHECK(call(s, "POST", "/api/questionnaire/sus", t, json{{"answers", json::object()}}).status == 409);
  CHECK(call(s, "POST", "/api/answer", t, answer(1, "A")).status == 409);
  REQUIRE(call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 5}}}}).status == 200);
  CHECK(call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 5}}}}).status == 409);
  // an empty specification cannot be submitted
  CHECK(call(s, "POST", "/api/specification/submit", t).status == 400);
  const Reply saved = call(s, "PUT", "/api/rules", t, kAvoid);
  CHECK(saved.body["revision"] == 1);
  CHECK(call(s, "PUT", "/api/rules", t, kAvoid).body["revision"] == 2);
  const Reply submitted = call(s, "POST", "/api/specification/submit", t);
  CHECK(submitted.body["phase"] == "specification_assessment");
  CHECK(call(s, "PUT", "/api/rules", t, kAvoid).status == 409);
  const auto id = db.participant_by_code("P1")->id;
  CHECK(db.submitted_rules(id)->revision == 3);
  CHECK_THAT(db.submitted_rules(id)->rules_yaml, Catch::Contains("  - id: z\n    type: avoid\n"));
}

TEST_CASE("study server: without an interaction engine the interaction phase says why it cannot run") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr);
  const std::string t = to_interaction(s, "P1");
  const Reply state = call(s, "GET", "/api/state", t);
  CHECK(state.status == 200);
  CHECK_FALSE(state.body.contains("query"));
  CHECK_THAT(state.body["unavailable"].get<std::string>(), Catch::Contains("no learning session"));
  CHECK(call(s, "POST", "/api/answer", t, answer(1, "A")).status == 503);
  CHECK(call(s, "POST", "/api/preview", t, kAvoid).status == 409);
}

TEST_CASE("study server: the preview gives the planner's initial-specification paths for the rules drawn") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  PlannerPreview preview(load_study_scenario(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny"));
  Running s(db, nullptr, &preview);
  const std::string t = join(s, "P1");
  REQUIRE(call(s, "POST", "/api/questionnaire/trust", t, json{{"answers", {{"trust", 5}}}}).status == 200);
  const auto tasks = preview.preview_tasks("default");
  REQUIRE(tasks.size() == 5);
  const Reply none = call(s, "POST", "/api/preview", t, json{{"rules", json::array()}, {"tasks", {tasks[0]}}});
  REQUIRE(none.status == 200);
  const json& base = none.body["tasks"][0];
  CHECK(base["time_s"] == base["base_time_s"]);
  CHECK(base["points"].size() >= 2);
  // an avoid zone over the whole middle makes no path shorter, and a path through it names it
  const json wall = {{"rules", {{{"id", "middle"}, {"type", "avoid"}, {"polygon", {{2.6, 0.1}, {9.4, 0.1}, {9.4, 7.9}, {2.6, 7.9}}}}}},
                     {"tasks", tasks}};
  const Reply r = call(s, "POST", "/api/preview", t, wall);
  REQUIRE(r.status == 200);
  REQUIRE(r.body["tasks"].size() == 5);
  for (const json& task : r.body["tasks"]) {
    CHECK(task["time_s"].get<double>() >= task["base_time_s"].get<double>() - 1e-9);
  }
  CHECK(call(s, "POST", "/api/preview", t, json{{"rules", json::array()}, {"tasks", {"nowhere->else"}}}).status == 400);
}

TEST_CASE("study server: answers are committed before the next query, and the phase ends at the budget") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ScriptedEngine engine(dir.file("s.db"));
  ServerOptions options;
  options.iterations = 4;
  Running s(db, &engine, nullptr, options);
  const std::string t = to_interaction(s, "P1");
  const std::string other = to_interaction(s, "P2");
  const auto id = db.participant_by_code("P1")->id;

  Reply state = call(s, "GET", "/api/query", t);
  REQUIRE(state.status == 200);
  CHECK(state.body["query"]["iteration"] == 1);
  CHECK(state.body["query"]["reason_asked"] == false);
  CHECK_THAT(engine.last_rules, Catch::Contains("id: z"));
  // asking again shows the same open query without a new one
  const int calls = engine.calls;
  CHECK(call(s, "GET", "/api/state", t).body["query"]["iteration"] == 1);
  CHECK(engine.calls == calls);

  // its image, for its participant only
  const Reply image = call(s, "GET", "/api/query/1/image", t);
  CHECK(image.status == 200);
  CHECK(static_cast<int>(static_cast<unsigned char>(image.raw.at(4))) == id);
  CHECK(call(s, "GET", "/api/query/1/image").status == 401);
  CHECK(call(s, "GET", "/api/query/2/image", t).status == 404);

  // bad answers
  CHECK(call(s, "POST", "/api/answer", t, answer(2, "A")).status == 409);
  CHECK(call(s, "POST", "/api/answer", t, answer(1, "C")).status == 400);
  json bad_rating = answer(1, "A");
  bad_rating["rating_b"] = 6;
  CHECK_THAT(call(s, "POST", "/api/answer", t, bad_rating).body["error"].get<std::string>(),
             Catch::Contains("rating_b"));
  CHECK(call(s, "POST", "/api/answer", t, answer(1, "A", "no reason asked")).status == 400);

  // three answers; the third needs a reason
  state = call(s, "POST", "/api/answer", t, answer(1, "A"));
  CHECK(state.body["query"]["iteration"] == 2);
  state = call(s, "POST", "/api/answer", t, answer(2, "B"));
  CHECK(state.body["query"]["iteration"] == 3);
  CHECK(state.body["query"]["reason_asked"] == true);
  CHECK(call(s, "POST", "/api/answer", t, answer(3, "A")).status == 400);
  CHECK(call(s, "POST", "/api/answer", t, answer(3, "A", "  ")).status == 400);
  state = call(s, "POST", "/api/answer", t, answer(3, "A", "it avoids the walkway"));
  CHECK(state.body["query"]["iteration"] == 4);
  CHECK(call(s, "POST", "/api/answer", t, answer(3, "A", "again")).status == 409);
  state = call(s, "POST", "/api/answer", t, answer(4, "A"));
  CHECK(state.body["phase"] == "interaction_assessment");
  CHECK_FALSE(state.body.contains("query"));
  CHECK(engine.committed_ok);

  // the rows
  const auto answers = db.answers(id);
  REQUIRE(answers.size() == 4);
  CHECK(answers[1].choice == "B");
  CHECK(answers[2].reason == "it avoids the walkway");
  CHECK(answers[0].rating_a == 2);
  CHECK(db.queries(id).size() == 4);
  CHECK(db.session_records(id).size() == 4);
  // the other participant is untouched
  const auto p2 = db.participant_by_code("P2")->id;
  CHECK(db.answers(p2).empty());
  CHECK(call(s, "GET", "/api/state", other).body["query"]["iteration"] == 1);
}

TEST_CASE("study server: a converged session ends the interaction phase early") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ScriptedEngine engine(dir.file("s.db"), 1);
  Running s(db, &engine, nullptr);
  const std::string t = to_interaction(s, "P1");
  CHECK(call(s, "GET", "/api/state", t).body["query"]["iteration"] == 1);
  CHECK(call(s, "POST", "/api/answer", t, answer(1, "B")).body["phase"] == "interaction_assessment");
}

TEST_CASE("study server: after a restart every participant resumes where they were, through to the SUS") {
  TempDir dir;
  std::string t1, t2;
  ServerOptions options;
  options.iterations = 2;  // both servers: a condition's settings do not change during a study
  options.design.show_sus_score = true;  // the score at the end shows that every SUS answer was kept
  {
    StudyDb db(dir.file("s.db"));
    ScriptedEngine engine(dir.file("s.db"));
    Running s(db, &engine, nullptr, options);
    t1 = to_interaction(s, "P1");
    CHECK(call(s, "POST", "/api/answer", t1, answer(1, "A")).body["query"]["iteration"] == 2);
    t2 = join(s, "P2");
    REQUIRE(call(s, "POST", "/api/questionnaire/trust", t2, json{{"answers", {{"trust", 3}}}}).status == 200);
    REQUIRE(call(s, "PUT", "/api/rules", t2, kAvoid).status == 200);
  }
  StudyDb db(dir.file("s.db"));
  ScriptedEngine engine(dir.file("s.db"));
  Running s(db, &engine, nullptr, options);
  const Reply s1 = call(s, "GET", "/api/state", t1);
  CHECK(s1.body["phase"] == "interaction");
  CHECK(s1.body["query"]["iteration"] == 2);
  CHECK(engine.calls == 0);  // the open query came from the database
  const Reply s2 = call(s, "GET", "/api/state", t2);
  CHECK(s2.body["phase"] == "specification");
  CHECK(s2.body["rules"] == kAvoid["rules"]);

  // P1 carries on to the end
  CHECK(call(s, "POST", "/api/answer", t1, answer(2, "B")).body["phase"] == "interaction_assessment");
  CHECK(call(s, "POST", "/api/questionnaire/interaction_assessment", t1,
             json{{"answers", {{"how_well", 6}, {"confidence", 6}}}})
            .body["phase"] == "sus");
  json sus = json::object();
  for (int i = 1; i <= 10; ++i) sus["sus_" + std::to_string(i)] = i % 2 ? 4 : 2;
  const Reply done = call(s, "POST", "/api/questionnaire/sus", t1, json{{"answers", sus}});
  CHECK(done.body["phase"] == "done");
  CHECK(done.body["sus_score"] == 75.0);
  const auto id = db.participant_by_code("P1")->id;
  CHECK(db.questionnaire(id).size() == 1 + 2 + 2 + 10);
}

TEST_CASE("study server: a body over the limit is refused while it arrives, before its end, chunked or announced") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.max_body_bytes = 8192;
  Running s(db, nullptr, nullptr, options);

  // 64 KiB in chunks of 1 KiB and never the last chunk: a server that reads a body to its end before
  // checking it would still be waiting
  {
    RawConnection c(s.port);
    REQUIRE(c.send_all("POST /api/participants HTTP/1.1\r\n" + host_header(s) +
                       "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"));
    for (int i = 0; i < 64; ++i) {
      if (!c.send_all("400\r\n" + std::string(1024, ' ') + "\r\n")) break;
    }
    const std::string r = c.response();
    CHECK(status_of(r) == 413);
    CHECK_THAT(r, Catch::Contains("at most 8192 bytes"));
  }
  // 1 GiB announced and none of it sent
  {
    RawConnection c(s.port);
    REQUIRE(c.send_all("POST /api/participants HTTP/1.1\r\n" + host_header(s) +
                       "Content-Type: application/json\r\nContent-Length: 1073741824\r\n\r\n"));
    const std::string r = c.response();
    CHECK(status_of(r) == 413);
    CHECK_THAT(r, Catch::Contains("at most 8192"));
  }
  // a request line without end and headers without end are bounded too
  {
    RawConnection c(s.port);
    c.send_all("GET /" + std::string(64 * 1024, 'a'));
    CHECK(status_of(c.response()) == 431);
  }
  {
    RawConnection c(s.port);
    c.send_all("GET / HTTP/1.1\r\n" + host_header(s));
    for (int i = 0; i < 2000; ++i) {
      if (!c.send_all("X-Filler-" + std::to_string(i) + ": " + std::string(40, 'x') + "\r\n")) break;
    }
    CHECK(status_of(c.response()) == 431);
  }
  CHECK(db.participants().empty());
  CHECK(call(s, "GET", "/api/world").status == 200);
}

TEST_CASE("study server: slow and idle connections do not hold back another participant's request") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.request_timeout_s = 300;  // the slow connections stay open for the whole test
  options.idle_timeout_s = 300;
  Running s(db, nullptr, nullptr, options);
  std::vector<std::unique_ptr<RawConnection>> slow;
  // idle keep-alive connections after a request of their own
  for (int i = 0; i < 12; ++i) {
    slow.push_back(std::make_unique<RawConnection>(s.port));
    REQUIRE(slow.back()->send_all("GET /style.css HTTP/1.1\r\n" + host_header(s) + "\r\n"));
    REQUIRE(status_of(slow.back()->response()) == 200);
  }
  // connections sending a request's headers slowly (here: not yet ended)
  for (int i = 0; i < 12; ++i) {
    slow.push_back(std::make_unique<RawConnection>(s.port));
    REQUIRE(slow.back()->send_all("GET /api/world HTTP/1.1\r\n" + host_header(s) + "X-Slow: 1\r\n"));
  }
  // connected and silent
  for (int i = 0; i < 12; ++i) slow.push_back(std::make_unique<RawConnection>(s.port));

  // another request is answered while all of them are open
  const Reply r = call(s, "GET", "/api/world");
  CHECK(r.status == 200);
  for (auto& c : slow) CHECK(c->open());
}

TEST_CASE("study server: connections over the cap get 503 at once, and a request must arrive within its deadline") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.max_connections = 4;
  options.request_timeout_s = 1;
  Running s(db, nullptr, nullptr, options);

  // four connections that started a request: a fifth is refused (asked until the four are counted)
  {
    std::vector<std::unique_ptr<RawConnection>> held;
    for (int i = 0; i < 4; ++i) {
      held.push_back(std::make_unique<RawConnection>(s.port));
      REQUIRE(held.back()->send_all("GET /api/world HTTP/1.1\r\n"));
    }
    int status = 0;
    for (int attempt = 0; attempt < 500 && status != 503; ++attempt) {
      if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      RawConnection c(s.port);
      c.send_all("GET /api/world HTTP/1.1\r\n" + host_header(s) + "Connection: close\r\n\r\n");
      status = status_of(c.response());
    }
    CHECK(status == 503);
  }
  // the four are closed: wait until the server has let them go (it counts a connection until its
  // thread sees the close), else the next one may still find the cap reached
  const auto served = [&] {
    std::string reply;
    for (int attempt = 0; attempt < 500 && status_of(reply) != 200; ++attempt) {
      if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      RawConnection c(s.port);
      c.send_all("GET /api/world HTTP/1.1\r\n" + host_header(s) + "Connection: close\r\n\r\n");
      reply = c.response();
    }
    return status_of(reply);
  };
  REQUIRE(served() == 200);

  // a header line every 100 ms: the request's deadline (1 s) ends it long before 300 lines
  RawConnection trickle(s.port);
  REQUIRE(trickle.send_all("GET /api/world HTTP/1.1\r\n" + host_header(s)));
  bool answered = false;
  for (int i = 0; i < 300 && !answered; ++i) {
    if (!trickle.send_all("X-Line-" + std::to_string(i) + ": 1\r\n")) break;
    answered = trickle.readable(100);
  }
  REQUIRE(answered);
  CHECK(status_of(trickle.response()) == 408);

  // and the server serves on
  CHECK(served() == 200);
}

TEST_CASE("study server: requests from other origins, to other host names, or not JSON are refused") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.allowed_origins = {"https://Study.Example.org/"};
  Running s(db, nullptr, nullptr, options);
  const std::string body = json{{"participant_id", "P1"}, {"consent", true}}.dump();
  const auto post = [&](const httplib::Headers& headers, const std::string& type) {
    auto c = s.client();
    const auto r = c.Post("/api/participants", headers, body, type.c_str());
    REQUIRE(r);
    return std::make_pair(r->status, r->body);
  };

  // a page elsewhere posting a "simple" form-like request: refused for its origin, and for its type
  const auto evil = post({{"Origin", "http://evil.example"}}, "text/plain");
  CHECK(evil.first == 403);
  CHECK_THAT(evil.second, Catch::Contains("http://evil.example"));
  CHECK(post({}, "text/plain").first == 415);
  CHECK(post({}, "application/x-www-form-urlencoded").first == 415);
  CHECK(post({{"Sec-Fetch-Site", "cross-site"}}, "application/json").first == 403);
  // DNS rebinding: the browser's origin and host are the attacker's name
  const auto rebound = post({{"Host", "evil.example:" + std::to_string(s.port)},
                             {"Origin", "http://evil.example:" + std::to_string(s.port)}},
                            "application/json");
  CHECK(rebound.first == 421);
  CHECK(post({{"Host", "evil.example"}}, "application/json").first == 421);
  CHECK(post({{"Host", "127.0.0.1.evil.example:" + std::to_string(s.port)}}, "application/json").first == 421);
  CHECK(db.participants().empty());

  // the served address, and the allowed origin (behind a proxy of that name)
  CHECK(post({{"Origin", "http://127.0.0.1:" + std::to_string(s.port)}}, "application/json; charset=utf-8").first ==
        201);
  const json second = {{"participant_id", "P2"}, {"consent", true}};
  auto c = s.client();
  const auto proxied = c.Post("/api/participants",
                              {{"Host", "study.example.org"}, {"Origin", "https://study.example.org"}},
                              second.dump(), "application/json");
  REQUIRE(proxied);
  CHECK(proxied->status == 201);
  CHECK(db.participants().size() == 2);
  CHECK(call(s, "GET", "/").status == 200);
  // the Host's name is checked, not its port (an HTTP/1.0 client may leave the port out)
  {
    RawConnection raw(s.port);
    raw.send_all("GET / HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
    CHECK(status_of(raw.response()) == 200);
  }
  // while an origin is checked with its port (another site on this machine is another origin)
  CHECK(post({{"Origin", "http://127.0.0.1:1"}}, "application/json").first == 403);

  // an allow-list entry that is not an origin is refused when the server is made
  ServerOptions bad;
  bad.web_dir = std::string(APLNAV_SOURCE_DIR) + "/study/web";
  bad.allowed_origins = {"study.example.org/path"};
  CHECK_THROWS_WITH(StudyServer(tiny(), db, nullptr, nullptr, bad), Catch::Contains("--allow-origin study.example.org/path"));
}

TEST_CASE("study server: on every address, the machine's own addresses are its Host and Origin, others are not") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  Running s(db, nullptr, nullptr, {}, "0.0.0.0");
  const std::string port = std::to_string(s.port);
  const auto get = [&](const httplib::Headers& headers) {
    auto c = s.client();
    const auto r = c.Get("/api/world", headers);
    REQUIRE(r);
    return r->status;
  };
  CHECK(get({}) == 200);
  CHECK(get({{"Host", "localhost:" + port}}) == 200);
  CHECK(get({{"Origin", "http://127.0.0.1:" + port}}) == 200);
  CHECK(get({{"Host", "evil.example:" + port}}) == 421);
  CHECK(get({{"Host", "192.0.2.7:" + port}}) == 421);  // an address of no machine (TEST-NET-1)
  CHECK(get({{"Origin", "http://192.0.2.7:" + port}}) == 403);
  CHECK(get({{"Origin", "http://127.0.0.1:1"}}) == 403);
}

TEST_CASE("study server: the experimenter's view is a page and token-guarded routes under the same checks") {
  TempDir dir;
  StudyDb db(dir.file("s.db"));
  ServerOptions options;
  options.admin_token = "00112233445566778899aabbccddeeff";
  Running s(db, nullptr, nullptr, options);
  const std::string t = join(s, "P1");

  // the page and its script, without a token (they hold no data)
  const Reply page = call(s, "GET", "/admin");
  CHECK(page.status == 200);
  CHECK_THAT(page.raw, Catch::Contains("<script src=\"/admin.js\">"));
  CHECK(call(s, "GET", "/admin.js").status == 200);

  // the data only with the experimenter token
  CHECK(call(s, "GET", "/api/admin/participants").status == 401);
  CHECK(call(s, "GET", "/api/admin/participants", t).status == 401);
  const Reply list = call(s, "GET", "/api/admin/participants", options.admin_token);
  REQUIRE(list.status == 200);
  CHECK(list.body["participants"][0]["participant_id"] == "P1");
  CHECK(list.body["participants"][0]["condition"] == "default");

  // the same Origin and body checks as the participants' routes
  auto c = s.client();
  const auto evil = c.Post("/api/admin/participants/P1/withdraw",
                           {{"Authorization", "Bearer " + options.admin_token}, {"Origin", "http://evil.example"}},
                           json{{"confirm", "P1"}}.dump(), "application/json");
  REQUIRE(evil);
  CHECK(evil->status == 403);
  const auto form = c.Post("/api/admin/participants/P1/withdraw", {{"Authorization", "Bearer " + options.admin_token}},
                           json{{"confirm", "P1"}}.dump(), "text/plain");
  REQUIRE(form);
  CHECK(form->status == 415);
  CHECK(db.participant_by_code("P1"));
  CHECK(call(s, "POST", "/api/admin/participants/P1/withdraw", options.admin_token, json{{"evil", 1}}).status == 400);

  // re-issue and withdrawal over HTTP
  const Reply fresh = call(s, "POST", "/api/admin/participants/P1/token", options.admin_token);
  REQUIRE(fresh.status == 200);
  CHECK(call(s, "GET", "/api/state", t).status == 401);
  CHECK(call(s, "GET", "/api/state", fresh.body["token"]).status == 200);
  CHECK(call(s, "POST", "/api/admin/participants/P1/withdraw", options.admin_token, json{{"confirm", "P1"}}).status ==
        200);
  CHECK(call(s, "GET", "/api/state", fresh.body["token"]).status == 401);
  CHECK(call(s, "POST", "/api/admin/export", options.admin_token).status == 503);
  CHECK(call(s, "GET", "/api/admin/participants/../../etc", options.admin_token).status == 404);
}
