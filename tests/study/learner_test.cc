// The interaction engine on the real learner: queries from the learning session, the alternative's
// side, sessions rebuilt from stored answers after a restart, a database that does not fit refused.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include "study/planner_preview.h"
#include "tests/study/tiny_study.h"
#include "study/learner.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::study;
using nlohmann::json;

namespace {

// the tiny world's example rules (a road along the walkway and zones)
std::string tiny_rules() {
  std::ifstream in(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

ParticipantRecord participant(std::int64_t id, std::uint64_t seed) {
  ParticipantRecord p;
  p.id = id;
  p.code = "P" + std::to_string(id);
  p.seed = seed;
  return p;
}

// Runs a session to `n` answers (alternative chosen in odd iterations), storing what the server stores.
void run(InteractionEngine& engine, const ParticipantRecord& p, int n, std::vector<QueryRecord>& queries,
         std::vector<AnswerRecord>& answers) {
  for (int k = static_cast<int>(answers.size()) + 1; k <= n; ++k) {
    const auto q = engine.next_query(p, tiny_rules(), queries, answers);
    REQUIRE(q);
    queries.push_back({p.id, k, q->task, q->info.dump(), {}, 0.0, ""});
    const std::string alt = q->info["alternative"];
    answers.push_back({p.id, k, k % 2 ? alt : (alt == "A" ? "B" : "A"), 3, 3, "", ""});
  }
}

}  // namespace

TEST_CASE("study learner: queries come from the learning session with both paths described") {
  PlannerPreview preview(testing::tiny_base());
  LearnerInteraction engine(testing::tiny_base(), LearnerSettings{}, nullptr);
  const auto q = engine.next_query(participant(1, 7), tiny_rules(), {}, {});
  REQUIRE(q);
  const json& info = q->info;
  CHECK(info["task"] == q->task);
  CHECK((info["alternative"] == "A" || info["alternative"] == "B"));
  CHECK(info["image"] == false);
  CHECK(q->image_png.empty());
  for (const char* label : {"A", "B"}) {
    const json& path = info["paths"][label];
    CHECK(path["time_s"].get<double>() > 0.0);
    REQUIRE(path["points"].size() >= 2);
  }
  // the two paths differ; the first record is the session header
  CHECK(info["paths"]["A"]["points"] != info["paths"]["B"]["points"]);
  REQUIRE(q->session_records.size() == 2);
  CHECK(json::parse(q->session_records[0])["type"] == "session");
  CHECK(settings_from_header(q->session_records[0], "P1").sample == 5);
}

TEST_CASE("study learner: after a restart the session is rebuilt from the stored answers and goes on the same") {
  PlannerPreview preview(testing::tiny_base());
  LearnerSettings settings;
  settings.iterations = 6;
  const ParticipantRecord p = participant(1, 99);
  std::vector<QueryRecord> q1, q2;
  std::vector<AnswerRecord> a1, a2;
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    run(engine, p, 4, q1, a1);
  }
  // a fresh engine (a restarted server) sees the first two answers, then carries on
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    q2.assign(q1.begin(), q1.begin() + 2);
    a2.assign(a1.begin(), a1.begin() + 2);
    run(engine, p, 4, q2, a2);
  }
  REQUIRE(q2.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(q2[k].task == q1[k].task);
    CHECK(json::parse(q2[k].query_json)["paths"] == json::parse(q1[k].query_json)["paths"]);
  }
}

TEST_CASE("study learner: the alternative's side is balanced and fixed by the seed") {
  int a = 0;
  for (int k = 1; k <= 200; ++k) a += alternative_label(5, k) == "A";
  CHECK(a > 70);
  CHECK(a < 130);
  CHECK(alternative_label(5, 3) == alternative_label(5, 3));
}

TEST_CASE("study learner: stored answers that do not fit the learner are refused naming the iteration") {
  PlannerPreview preview(testing::tiny_base());
  LearnerInteraction engine(testing::tiny_base(), LearnerSettings{}, nullptr);
  const ParticipantRecord p = participant(1, 3);
  std::vector<QueryRecord> queries;
  std::vector<AnswerRecord> answers;
  run(engine, p, 2, queries, answers);
  queries[1].task = "north->west-not-asked";
  LearnerInteraction restarted(testing::tiny_base(), LearnerSettings{}, nullptr);
  CHECK_THROWS_WITH(restarted.next_query(p, tiny_rules(), queries, answers),
                    Catch::Contains("participant P1, iteration 2") && Catch::Contains("other settings"));
}

TEST_CASE("study learner: the bayes learner with volume is recorded in the header and rebuilt after a restart") {
  LearnerSettings settings;
  settings.iterations = 4;
  settings.policy.name = "volume";
  settings.learner.model = learning::LearnerModel::kBayes;
  settings.learner.posterior.samples = 40;
  const ParticipantRecord p = participant(2, 5);
  std::vector<QueryRecord> q1, q2;
  std::vector<AnswerRecord> a1, a2;
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    run(engine, p, 3, q1, a1);
  }
  const json header = json::parse(session_header_record(settings, 5, "tiny"));
  CHECK(header["learner"]["model"] == "bayes");
  const LearnerSettings back = settings_from_header(header.dump(), "P2");
  CHECK(back.learner.bayes());
  CHECK(back.learner.posterior.samples == 40);
  CHECK(back.policy.name == "volume");
  // the default learner leaves the header as it was
  CHECK_FALSE(json::parse(session_header_record(LearnerSettings{}, 5, "tiny")).contains("learner"));
  {
    LearnerInteraction engine(testing::tiny_base(), settings, nullptr);
    q2.assign(q1.begin(), q1.begin() + 1);
    a2.assign(a1.begin(), a1.begin() + 1);
    run(engine, p, 3, q2, a2);
  }
  REQUIRE(q2.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(q2[k].task == q1[k].task);
    CHECK(json::parse(q2[k].query_json)["paths"] == json::parse(q1[k].query_json)["paths"]);
  }
}

// A renderer that counts its images and checks it is only ever called from one thread at a time.
class CountingRenderer : public QueryImageRenderer {
 public:
  std::vector<std::uint8_t> render_png(const World&, const RuleSet& rules, const json& info,
                                       const std::string&) override {
    CHECK(busy_.exchange(true) == false);
    CHECK(!rules.rules.empty());
    CHECK(info.contains("paths"));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ++images;
    busy_ = false;
    return {0x89, 'P', 'N', 'G'};
  }
  std::atomic<int> images{0};

 private:
  std::atomic<bool> busy_{false};
};

TEST_CASE("study learner: participants run in parallel on several workers and get what one worker gives them") {
  LearnerSettings settings;
  settings.iterations = 4;
  settings.jobs = 1;
  // the reference: one worker, participants one after another
  std::vector<std::vector<QueryRecord>> ref_q(4);
  std::vector<std::vector<AnswerRecord>> ref_a(4);
  {
    LearnerSettings one = settings;
    one.workers = 1;
    LearnerInteraction engine(testing::tiny_base(), one, nullptr);
    for (int i = 0; i < 4; ++i) run(engine, participant(i + 1, 10 + i), 4, ref_q[i], ref_a[i]);
  }
  // three workers, four participants at once from four threads, with images
  settings.workers = 3;
  CountingRenderer renderer;
  std::vector<std::vector<QueryRecord>> q(4);
  std::vector<std::vector<AnswerRecord>> a(4);
  {
    LearnerInteraction engine(testing::tiny_base(), settings, &renderer);
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) {
      threads.emplace_back([&, i] { run(engine, participant(i + 1, 10 + i), 4, q[i], a[i]); });
    }
    for (std::thread& t : threads) t.join();
    // a withdrawn participant's session is forgotten; asking again rebuilds it from the answers
    engine.forget(2);
    std::vector<QueryRecord> q2(q[1].begin(), q[1].begin() + 2);
    std::vector<AnswerRecord> a2(a[1].begin(), a[1].begin() + 2);
    run(engine, participant(2, 11), 4, q2, a2);
    CHECK(q2.back().task == q[1].back().task);
  }
  CHECK(renderer.images == 4 * 4 + 2);
  for (int i = 0; i < 4; ++i) {
    REQUIRE(q[i].size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
      CHECK(q[i][k].task == ref_q[i][k].task);
      CHECK(json::parse(q[i][k].query_json)["paths"] == json::parse(ref_q[i][k].query_json)["paths"]);
    }
  }
}

TEST_CASE("study learner: no worker threads is refused") {
  LearnerSettings settings;
  settings.workers = 0;
  CHECK_THROWS_WITH(LearnerInteraction(testing::tiny_base(), settings, nullptr), Catch::Contains("worker"));
}

TEST_CASE("study learner: each path of a query says how much of each rule it breaks (edges, metres, seconds)") {
  LearnerInteraction engine(testing::tiny_base(), LearnerSettings{}, nullptr);
  std::vector<QueryRecord> queries;
  std::vector<AnswerRecord> answers;
  run(engine, participant(3, 11), 4, queries, answers);
  int described = 0;
  for (const QueryRecord& q : queries) {
    const json info = json::parse(q.query_json);
    for (const char* label : {"A", "B"}) {
      const json& path = info["paths"][label];
      // the same rules as `violated`, in its order, each with a positive extent within the path's time
      REQUIRE(path["violations"].size() == path["violated"].size());
      for (std::size_t i = 0; i < path["violations"].size(); ++i) {
        const json& v = path["violations"][i];
        CHECK(v["rule"] == path["violated"][i]);
        CHECK(v["edges"].get<int>() >= 1);
        CHECK(v["length_m"].get<double>() > 0.0);
        CHECK(v["time_s"].get<double>() > 0.0);
        CHECK(v["time_s"].get<double>() <= path["time_s"].get<double>() + 1e-9);
        ++described;
      }
    }
  }
  CHECK(described > 0);
}
