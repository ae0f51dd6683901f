// A participant taken through the study interface over HTTP, their session exported as a session log,
// and that log fed to the commands that take a finished session (`--session LOG`) and to the log
// verifier of `learn --resume`, as a researcher sends one participant's learned specification on.
#include <catch2/catch.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "study/db.h"
#include "tests/app/serving.h"
#include "tests/test_util.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses
#include <httplib.h>

using aplnav::test::aplnav_binary;
using aplnav::test::read_file;
using aplnav::test::run;
using aplnav::test::Serving;
using aplnav::test::TempDir;
using nlohmann::json;

namespace {

// One request to the API; the reply's status and JSON body.
std::pair<int, json> call(int port, const std::string& method, const std::string& path, const std::string& token,
                          const json& body = json::object()) {
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(30);
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  const httplib::Result r = method == "GET"   ? c.Get(path.c_str(), h)
                            : method == "PUT" ? c.Put(path.c_str(), h, body.dump(), "application/json")
                                              : c.Post(path.c_str(), h, body.dump(), "application/json");
  REQUIRE(r);
  return {r->status, json::parse(r->body, nullptr, false)};
}

}  // namespace

TEST_CASE("a participant's session through the HTTP API, exported, drives export nav2 and render spec") {
  TempDir dir;
  const std::string world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  const std::string db = dir.file("s.db");
  int answered = 0;
  {
    Serving serve("--world " + world + " --db " + db + " --port 0 --iterations 3 --no-images --seed 7",
                  dir.file("serve.log"));
    REQUIRE_THAT(serve.output, Catch::Contains("listening on http://127.0.0.1:"));
    const int port = std::stoi(serve.port());

    // registration (the id normalised to upper case), trust, the rules, the self-assessment
    const auto joined = call(port, "POST", "/api/participants", "", {{"participant_id", " e2e01 "}, {"consent", true}});
    REQUIRE(joined.first == 201);
    const std::string t = joined.second["token"];
    REQUIRE(call(port, "POST", "/api/questionnaire/trust", t, {{"answers", {{"trust", 6}}}}).first == 200);
    const json rules = {{"rules",
                         {{{"id", "z"}, {"type", "avoid"}, {"polygon", {{4, 3}, {6, 3}, {6, 5}, {4, 5}}}},
                          {{"id", "slow"}, {"type", "speed_limit"}, {"factor", 0.5},
                           {"polygon", {{1, 1}, {3, 1}, {3, 3}, {1, 3}}}}}}};
    const auto saved = call(port, "PUT", "/api/rules", t, rules);
    INFO(saved.second.dump());
    REQUIRE(saved.first == 200);
    REQUIRE(call(port, "POST", "/api/specification/submit", t).first == 200);
    auto state = call(port, "POST", "/api/questionnaire/specification_assessment", t,
                      {{"answers", {{"how_well", 7}, {"confidence", 8}}}});
    REQUIRE(state.second["phase"] == "interaction");

    // the queries, answered until the phase ends: B, A, B, ...
    state = call(port, "GET", "/api/state", t);
    while (state.second.value("phase", "") == "interaction" && state.second.contains("query")) {
      const json& q = state.second["query"];
      json a = {{"iteration", q["iteration"]}, {"choice", answered % 2 ? "A" : "B"}, {"rating_a", 3}, {"rating_b", 4}};
      if (q.value("reason_asked", false)) a["reason"] = "it keeps off the zone";
      state = call(port, "POST", "/api/answer", t, a);
      REQUIRE(state.first == 200);
      ++answered;
    }
    REQUIRE(answered >= 1);
    REQUIRE(state.second["phase"] == "interaction_assessment");
    REQUIRE(call(port, "POST", "/api/questionnaire/interaction_assessment", t,
                 {{"answers", {{"how_well", 6}, {"confidence", 7}}}}).first == 200);
    json sus = json::object();
    for (int i = 1; i <= 10; ++i) sus["sus_" + std::to_string(i)] = 3;
    REQUIRE(call(port, "POST", "/api/questionnaire/sus", t, {{"answers", sus}}).first == 200);
    serve.stop();
  }

  // the export: the participant's log
  const auto exported = run(aplnav_binary() + " study export --db " + db + " --out " + dir.file("out") + " --world " +
                            world + " --no-global");
  INFO(exported.output);
  REQUIRE(exported.exit_code == 0);
  CHECK_THAT(exported.output, Catch::Contains("1 session log(s)"));
  const std::string log = dir.file("out/sessions/E2E01.jsonl");
  REQUIRE(std::filesystem::exists(log));
  const std::string written = read_file(log);

  // as the server ended it: every answer, and the w_final of the server's final record
  std::vector<json> records;
  {
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);) records.push_back(json::parse(line));
  }
  REQUIRE(records.size() == 1 + 2 * static_cast<std::size_t>(answered) + 1);
  CHECK(records.front()["user"]["kind"] == "participant");
  CHECK(records.front()["context"]["participant"] == json({{"id", "E2E01"}, {"condition", "default"}}));
  CHECK(records.front()["iterations"] == 3);
  CHECK(records.front()["seed"].is_number_unsigned());
  {
    aplnav::study::StudyDb store(db);
    const auto p = store.participant_by_code("E2E01");
    REQUIRE(p);
    CHECK(records.front()["seed"].get<std::uint64_t>() == p->seed);
    json server_final;
    for (const std::string& r : store.session_records(p->id)) {
      const json j = json::parse(r);
      if (j["type"] == "final") server_final = j;
    }
    REQUIRE(server_final.is_object());
    CHECK(records.back()["type"] == "final");
    CHECK(records.back()["w_final"] == server_final["w_final"]);
    // the answers: the participant's choices against the side the alternative was shown on
    const auto queries = store.queries(p->id);
    const auto answers = store.answers(p->id);
    REQUIRE(static_cast<int>(answers.size()) == answered);
    for (int k = 0; k < answered; ++k) {
      const json& a = records[2 + 2 * static_cast<std::size_t>(k)];
      REQUIRE(a["type"] == "answer");
      const std::string alternative = json::parse(queries[k].query_json)["alternative"];
      CHECK(a["choice"] == (answers[k].choice == alternative ? "alternative" : "best"));
    }
  }

  // the log verifier of `learn --resume`: the session replayed to its end, nothing appended
  const auto resumed = run(aplnav_binary() + " learn --resume " + log);
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK(read_file(log) == written);

  // the commands that take a finished session
  const auto nav2 = run(aplnav_binary() + " export nav2 --session " + log + " -o " + dir.file("nav2"));
  INFO(nav2.output);
  CHECK(nav2.exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("nav2/nav2_params.yaml")));
  const auto spec = run(aplnav_binary() + " render spec --session " + log + " -o " + dir.file("spec.png"));
  INFO(spec.output);
  CHECK(spec.exit_code == 0);
  CHECK(std::filesystem::file_size(dir.file("spec.png")) > 1000);
  const auto metrics = run(aplnav_binary() + " metrics --session " + log + " --no-global");
  INFO(metrics.output);
  CHECK(metrics.exit_code == 0);
  CHECK_THAT(metrics.output, Catch::Contains("time_ratio_task"));
  const auto plan = run(aplnav_binary() + " plan --session " + log + " --from west --to east");
  INFO(plan.output);
  CHECK(plan.exit_code == 0);
  const auto query = run(aplnav_binary() + " render query --session " + log + " --iteration 1 -o " + dir.file("q.png"));
  INFO(query.output);
  CHECK(query.exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("q.png")));
  const auto route = run(aplnav_binary() + " export route --session " + log + " -o " + dir.file("graph.geojson"));
  INFO(route.output);
  CHECK(route.exit_code == 0);
  const auto rmf = run(aplnav_binary() + " export rmf --session " + log + " -o " + dir.file("nav_graph.yaml"));
  INFO(rmf.output);
  CHECK(rmf.exit_code == 0);
  const auto sim = run(aplnav_binary() + " sim run --session " + log + " --from west --to east");
  INFO(sim.output);
  CHECK(sim.exit_code == 0);
}
