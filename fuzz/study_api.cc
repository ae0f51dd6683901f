// Fuzzes the study API's request handling (study/api.h) without HTTP: the first byte picks a route, the
// rest is the request body, sent for a participant in the phase the route belongs to. The engines are
// stand-ins (a query for every iteration, an empty preview), so that every body reaches its route's own
// checks. The routes never throw; a 500 (internal error) reply is a finding, as is a reply that is not
// JSON with an "error" for a 4xx status.
#include <cstdint>
#include <memory>
#include <optional>

#include "fuzz/fuzz_util.h"
#include "study/api.h"
#include "study/db.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::study;
using nlohmann::json;

namespace {

const World& tiny() {
  static const World w = load_world(APLNAV_SOURCE_DIR "/worlds/tiny");
  return w;
}

class FixedEngine : public InteractionEngine {
 public:
  std::optional<PreparedQuery> next_query(const ParticipantRecord&, const std::string&, const std::vector<QueryRecord>&,
                                          const std::vector<AnswerRecord>&) override {
    PreparedQuery q;
    q.task = tiny().task_name(tiny().tasks.front());
    q.info = {{"task", q.task},
              {"alternative", "A"},
              {"paths", {{"A", {{"time_s", 10.0}, {"violated", json::array()}, {"points", json::array()}}},
                         {"B", {{"time_s", 12.0}, {"violated", json::array()}, {"points", json::array()}}}}}};
    return q;
  }
};

class EmptyPreview : public PreviewEngine {
 public:
  std::vector<std::string> preview_tasks(const std::string&) const override {
    return {tiny().task_name(tiny().tasks.front())};
  }
  json preview(const std::string&, const std::string&, const std::vector<std::string>&) override {
    return {{"tasks", json::array()}};
  }
};

void require(bool ok, const char* what) {
  if (!ok) fuzz::finding(std::string("setting up the study failed at ") + what);
}

// A study database in memory, renewed every few thousand inputs, and the participants the routes need.
struct Study {
  FixedEngine engine;
  EmptyPreview preview;
  StudyDb db{":memory:"};
  StudyApi api{tiny(), db, &engine, &preview, ApiOptions{}};
  int joined = 0;

  std::string join() {
    const ApiReply r = api.join({"", json{{"participant_id", "p" + std::to_string(++joined)}, {"consent", true}}.dump()});
    require(r.status == 201, "join");
    return r.json()["token"];
  }
  std::string at_trust() { return join(); }
  std::string at_specification() {
    const std::string t = join();
    require(api.questionnaire({t, R"({"answers": {"trust": 6}})"}, "trust").status == 200, "trust");
    return t;
  }
  std::string at_assessment() {
    const std::string t = at_specification();
    const std::string rules = R"({"rules": [{"id": "z", "type": "avoid", "polygon": [[4, 3], [6, 3], [6, 5], [4, 5]]}]})";
    require(api.save_rules({t, rules}).status == 200, "save_rules");
    require(api.submit_specification({t, ""}).status == 200, "submit");
    return t;
  }
  std::string at_interaction() {
    const std::string t = at_assessment();
    require(api.questionnaire({t, R"({"answers": {"how_well": 7, "confidence": 8}})"}, "specification_assessment").status == 200,
            "specification_assessment");
    return t;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::unique_ptr<Study> study;
  static std::string tokens[8];  // a participant per route, kept until a route moves them on
  static int runs = 0;
  if (!study || ++runs % 5000 == 0) {
    study = std::make_unique<Study>();
    for (std::string& t : tokens) t.clear();
  }
  if (size == 0) return 0;
  const std::string body = fuzz::text(data + 1, size - 1);
  Study& s = *study;
  const int route = data[0] % 8;
  std::string& token = tokens[route];
  if (token.empty()) {
    switch (route) {
      case 0: break;
      case 2: case 3: case 4: token = s.at_specification(); break;
      case 5: token = s.at_assessment(); break;
      case 6: token = s.at_interaction(); break;
      default: token = s.at_trust(); break;
    }
  }
  ApiReply r;
  switch (route) {
    case 0: r = s.api.join({"", body}); break;
    case 1: r = s.api.questionnaire({token, body}, "trust"); break;
    case 2: r = s.api.save_rules({token, body}); break;
    case 3: r = s.api.preview({token, body}); break;
    case 4: r = s.api.submit_specification({token, body}); break;
    case 5: r = s.api.questionnaire({token, body}, "specification_assessment"); break;
    case 6: r = s.api.answer({token, body}); break;
    default: r = s.api.questionnaire({token, body}, std::string(body, 0, 40)); break;
  }
  // a step that went through moved the participant on (saving rules and previews do not)
  if (r.status < 300 && route != 2 && route != 3) token.clear();
  if (r.status >= 500) fuzz::finding("a " + std::to_string(r.status) + " reply: " + r.body);
  if (r.status >= 400) {
    const json j = r.json();
    if (!j.is_object() || !j.contains("error") || !j["error"].is_string() || j["error"].get<std::string>().empty()) {
      fuzz::finding("a " + std::to_string(r.status) + " reply without an error message: " + r.body);
    }
  }
  return 0;
}
