// Tests of the session log and runner (learning/session_log.h): resuming a log cut after any record
// reproduces the uninterrupted session byte for byte.
#include "learning/session_log.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "learning/name_list.h"
#include "tests/learning/enumerated_problem.h"
#include "planner/scenario.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::learning;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;
namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// The byte offsets just after each record.
std::vector<std::size_t> record_ends(const std::string& text) {
  std::vector<std::size_t> ends;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') ends.push_back(i + 1);
  }
  return ends;
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("aplnav_log_test_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::unique_ptr<User> make_user(const std::string& kind, const Problem& p, std::uint64_t seed) {
  return make_simulated_user(kind, hidden_weight(p, seed), SimulatedUserParams{0.3}, seed);
}

SessionOptions options(std::uint64_t seed) {
  SessionOptions o;
  o.iterations = 8;
  o.sample = 2;
  o.seed = seed;
  return o;
}

const nlohmann::json kContext = {{"world", "grid 4x3"}, {"rules", "inline"}};

}  // namespace

TEST_CASE("session log: every record is a JSON line of the documented types") {
  TempDir dir;
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
  auto user = make_user("sim", problem, 3);
  RunOptions run;
  run.log_path = (dir.path / "a.jsonl").string();
  const SessionReport report = run_session(problem, options(5), *user, kContext, run);
  const auto records = read_log(run.log_path, false);
  REQUIRE(records.size() == 2 + 2 * static_cast<std::size_t>(report.iterations));
  CHECK(records.front()["type"] == "session");
  CHECK(records.front()["format"] == kLogFormat);
  CHECK(records.front()["context"] == kContext);
  CHECK(records.front()["user"]["kind"] == "sim");
  for (int i = 0; i < report.iterations; ++i) {
    const auto& q = records[static_cast<std::size_t>(1 + 2 * i)];
    const auto& a = records[static_cast<std::size_t>(2 + 2 * i)];
    CHECK(q["type"] == "query");
    CHECK(q["iteration"] == i);
    CHECK(q["best"]["phi"].size() == static_cast<std::size_t>(problem.dim()));
    CHECK(q["alternative"].contains("violated"));
    CHECK(q["evaluated"].size() == 2);
    CHECK(a["type"] == "answer");
    CHECK(a["iteration"] == i);
  }
  const auto& fin = records.back();
  CHECK(fin["type"] == "final");
  CHECK(fin["iterations"] == report.iterations);
  CHECK(fin["w_final"].size() == static_cast<std::size_t>(problem.dim()));
  CHECK(fin["metrics"]["initial"].contains("time_ratio_task"));
  CHECK(fin["hidden"]["w_star_in_final_space"] == true);
}

TEST_CASE("session log: resuming a log cut after any record reproduces the session byte for byte") {
  TempDir dir;
  for (const std::string& kind : simulated_user_names()) {
    EnumeratedProblem problem(4, 3, 4, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}});
    const fs::path full = dir.path / ("full_" + kind + ".jsonl");
    {
      auto user = make_user(kind, problem, 8);
      RunOptions run;
      run.log_path = full.string();
      run_session(problem, options(9), *user, kContext, run);
    }
    const std::string expected = read_all(full);
    const auto ends = record_ends(expected);
    REQUIRE(ends.size() >= 4);
    for (std::size_t cut = 0; cut < ends.size(); ++cut) {
      // after a whole record, and in the middle of the next one (a crash mid-write)
      for (const bool partial : {false, true}) {
        if (partial && cut + 1 >= ends.size()) continue;
        const std::size_t at = partial ? ends[cut] + (ends[cut + 1] - ends[cut]) / 2 : ends[cut];
        const fs::path part = dir.path / "part.jsonl";
        write_all(part, expected.substr(0, at));
        auto user = make_user(kind, problem, 8);  // a fresh user, as after a crash
        RunOptions run;
        run.log_path = part.string();
        run.resume = true;
        INFO(kind << " user, cut after record " << cut + 1 << (partial ? " and half of the next" : ""));
        run_session(problem, options(9), *user, kContext, run);
        CHECK(read_all(part) == expected);
      }
    }
  }
}

TEST_CASE("session log: a bayes session's log, cut after any record and resumed, is reproduced byte for byte") {
  TempDir dir;
  for (const std::string& policy : {std::string("infogain"), std::string("minvertex")}) {
    EnumeratedProblem problem(4, 3, 4, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}});
    SessionOptions o = options(9);
    o.policy.name = policy;
    o.learner.model = LearnerModel::kBayes;
    o.learner.posterior.samples = 50;
    o.learner.posterior.beta = 0.8;
    o.learner.final_rule = policy == "minvertex" ? FinalRule::kMean : FinalRule::kArgmax;
    const fs::path full = dir.path / ("bayes_" + policy + ".jsonl");
    {
      auto user = make_user("noisy", problem, 8);
      RunOptions run;
      run.log_path = full.string();
      run_session(problem, o, *user, kContext, run);
    }
    const std::string expected = read_all(full);
    const auto ends = record_ends(expected);
    REQUIRE(ends.size() >= 4);
    // the header names the learner, the records carry the posterior
    const auto records = read_log(full.string(), false);
    CHECK(records.front()["learner"] == learner_json(o.learner));
    CHECK(records[1].contains("prediction"));
    CHECK(records[2]["posterior"].contains("ess"));
    CHECK(records.back()["posterior"]["final_rule"] == to_string(o.learner.final_rule));
    CHECK(records.back()["posterior"]["mean"].size() == static_cast<std::size_t>(problem.dim()));
    for (std::size_t cut = 0; cut < ends.size(); ++cut) {
      const fs::path part = dir.path / "part.jsonl";
      write_all(part, expected.substr(0, ends[cut]));
      auto user = make_user("noisy", problem, 8);
      RunOptions run;
      run.log_path = part.string();
      run.resume = true;
      INFO(policy << ", cut after record " << cut + 1);
      // the options as the log's header gives them back
      run_session(problem, options_from_header(read_log_header(part.string())), *user, kContext, run);
      CHECK(read_all(part) == expected);
    }
  }
}

TEST_CASE("session log: the default learner's header has no learner and the same bytes as before it existed") {
  EnumeratedProblem problem(4, 3, 2, 2, {{0, 11}});
  LinearUser user(hidden_weight(problem, 1));
  const auto header = session_header(problem, options(3), user, kContext);
  CHECK_FALSE(header.contains("learner"));
  CHECK_FALSE(header.contains("candidates"));
  CHECK_FALSE(header.contains("task_choice"));
  // the bayes learner and its settings read back; so does a candidate count that is not the default
  SessionOptions o = options(3);
  o.learner.model = LearnerModel::kBayes;
  o.learner.posterior.prior = Prior::kUniform;
  o.learner.posterior.samples = 77;
  o.learner.posterior.moves = 4;
  o.learner.final_rule = FinalRule::kMean;
  o.policy.name = "volume";
  o.policy.candidates = 5;
  const auto bayes = session_header(problem, o, user, kContext);
  CHECK(bayes["task_choice"] == "maxscore");
  CHECK(bayes["candidates"] == 5);
  const SessionOptions back = options_from_header(bayes);
  CHECK(back.learner.bayes());
  CHECK(back.learner.posterior == o.learner.posterior);
  CHECK(back.learner.final_rule == FinalRule::kMean);
  CHECK(back.policy.candidates == 5);
  REQUIRE(back.task_choice);
  CHECK(back.task_choice->name() == "maxscore");
  CHECK(session_header(problem, back, user, kContext) == bayes);
  auto broken = bayes;
  broken["learner"].erase("samples");
  CHECK_THROWS_WITH(options_from_header(broken), Catch::Contains("learner.samples"));
  broken = bayes;
  broken["learner"]["prior"] = "flat";
  CHECK_THROWS_WITH(options_from_header(broken), Catch::Contains("learner.prior") && Catch::Contains("uniform"));
}

TEST_CASE("session log: a log of another session is refused with the line and the difference") {
  TempDir dir;
  EnumeratedProblem problem(4, 3, 2, 2, {{0, 11}, {11, 0}});
  auto user = make_user("sim", problem, 3);
  RunOptions run;
  run.log_path = (dir.path / "a.jsonl").string();
  run_session(problem, options(5), *user, kContext, run);
  // starting again on it
  CHECK_THROWS_WITH(run_session(problem, options(5), *user, kContext, run), Catch::Contains("exists already"));
  // resuming it with another seed
  run.resume = true;
  CHECK_THROWS_WITH(run_session(problem, options(6), *user, kContext, run),
                    Catch::Contains("a.jsonl:1") && Catch::Contains("'seed' differs"));
}

TEST_CASE("session log: an edited answer is caught when a simulated user is re-asked") {
  TempDir dir;
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}});
  auto user = make_user("sim", problem, 3);
  RunOptions run;
  run.log_path = (dir.path / "a.jsonl").string();
  run_session(problem, options(5), *user, kContext, run);
  auto records = read_log(run.log_path, false);
  REQUIRE(records.size() >= 3);
  // flip the first answer and cut the log after it
  records[2]["choice"] = records[2]["choice"] == "best" ? "alternative" : "best";
  std::string text;
  for (std::size_t i = 0; i < 3; ++i) text += records[i].dump() + "\n";
  write_all(run.log_path, text);
  run.resume = true;
  CHECK_THROWS_WITH(run_session(problem, options(5), *user, kContext, run),
                    Catch::Contains("a.jsonl:3") && Catch::Contains("simulated user answers"));
}

TEST_CASE("session log: garbage in the middle of a log is an error naming the line") {
  TempDir dir;
  const fs::path p = dir.path / "bad.jsonl";
  write_all(p, "{\"type\":\"session\"}\nnot json\n{\"type\":\"query\"}\n");
  CHECK_THROWS_WITH(read_log(p.string(), false), Catch::Contains("bad.jsonl:2") && Catch::Contains("not a JSON object"));
  CHECK_THROWS_WITH(read_log_header(p.string()), Catch::Contains("bad.jsonl:2"));
  write_all(p, "{\"type\":\"query\"}\n");
  CHECK_THROWS_WITH(read_log_header(p.string()), Catch::Contains("not a session header"));
  CHECK_THROWS_WITH(read_log((dir.path / "missing.jsonl").string(), false), Catch::Contains("cannot be read"));
}

TEST_CASE("session log: the header gives back the session options") {
  EnumeratedProblem problem(4, 3, 2, 2, {{0, 11}});
  LinearUser user(hidden_weight(problem, 1));
  SessionOptions o = options(77);
  o.policy.name = "vertexsearch";
  o.policy.k = 2;
  o.policy.i_max = 13;
  const auto header = session_header(problem, o, user, kContext);
  const SessionOptions back = options_from_header(header);
  CHECK(back.policy.name == "vertexsearch");
  CHECK(back.policy.k == 2);
  CHECK(back.policy.i_max == 13);
  CHECK(back.iterations == o.iterations);
  CHECK(back.sample == o.sample);
  CHECK(back.seed == 77);
  auto broken = header;
  broken.erase("i_max");
  CHECK_THROWS_WITH(options_from_header(broken), Catch::Contains("i_max"));
  CHECK(back.task_choice == nullptr);
  auto unknown = header;
  unknown["policy"] = "greedy";
  CHECK_THROWS_WITH(options_from_header(unknown), Catch::Contains("'greedy'") && Catch::Contains(name_list(policy_names())));
}

// ---- reading a session back: SessionLog, its scenario and its final weights, on the tiny world

namespace {

planner::Scenario tiny_scenario() {
  planner::ScenarioOptions o;
  o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.rules_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml";
  return planner::Scenario::load(o);
}

// A log of a session on the tiny scenario over constraint `ids` with final weights `w` (the fields the
// reader needs; no records between the header and the final one).
std::string log_text(const planner::Scenario& s, const std::vector<std::string>& ids, const std::vector<double>& w,
                     bool with_final = true) {
  nlohmann::json constraints = nlohmann::json::array();
  for (const auto& id : ids) constraints.push_back({{"id", id}});
  const nlohmann::json header = {{"type", "session"}, {"format", kLogFormat}, {"policy", "minvertex"}, {"k", 1},
                                 {"i_max", 50}, {"iterations", 20}, {"sample", 5}, {"seed", 1},
                                 {"constraints", constraints}, {"tasks", nlohmann::json::array()},
                                 {"user", {{"kind", "terminal"}}},
                                 {"context", SessionContext::of(s, false).to_json()}};
  std::string text = header.dump() + "\n";
  if (with_final) {
    text += nlohmann::json({{"type", "final"}, {"w_final", w}, {"iterations", 7}, {"converged", true}}).dump() + "\n";
  }
  return text;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "-" + name)).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace

TEST_CASE("session log: w_final is matched to the scenario's constraints by id, not by position") {
  const planner::Scenario s = tiny_scenario();
  const planner::ConstraintSet& c = s.constraints();
  REQUIRE(c.size() >= 2);
  // the log lists the constraints in reverse order, each weight at its constraint's lower bound
  std::vector<std::string> ids;
  std::vector<double> w;
  for (int k = c.size() - 1; k >= 0; --k) {
    ids.push_back(c[k].id);
    w.push_back(c[k].lower);
  }
  const SessionLog log = read_session_log(write("reversed.jsonl", log_text(s, ids, w)));
  CHECK(log.constraint_ids == ids);
  CHECK(log.final_record() != nullptr);
  const planner::Weights mapped = final_weights(log, s);
  REQUIRE(mapped.size() == c.size());
  for (int k = 0; k < c.size(); ++k) CHECK(mapped[k] == c[k].lower);
}

TEST_CASE("session log: unfinished logs, other rules and weights outside the bounds are input errors") {
  const planner::Scenario s = tiny_scenario();
  const planner::ConstraintSet& c = s.constraints();
  std::vector<std::string> ids;
  std::vector<double> w;
  for (int k = 0; k < c.size(); ++k) {
    ids.push_back(c[k].id);
    w.push_back(0.0);
  }
  const SessionLog unfinished = read_session_log(write("u.jsonl", log_text(s, ids, {}, false)));
  CHECK_THROWS_WITH(final_weights(unfinished, s), Catch::Contains("has no final record") && Catch::Contains("--resume"));
  const SessionLog short_w = read_session_log(write("short.jsonl", log_text(s, ids, {1.0})));
  CHECK_THROWS_WITH(final_weights(short_w, s), Catch::Contains("one weight per constraint"));
  std::vector<std::string> renamed = ids;
  renamed[0] = "other_rule.penalty";
  const SessionLog other = read_session_log(write("o.jsonl", log_text(s, renamed, w)));
  CHECK_THROWS_WITH(final_weights(other, s), Catch::Contains(c[0].id) && Catch::Contains("use the rules of that session"));
  CHECK_THROWS_WITH(session_scenario(other), Catch::Contains("other constraints than the header lists"));
  const SessionLog fewer = read_session_log(write("f.jsonl", log_text(s, {ids[0]}, {0.0})));
  CHECK_THROWS_WITH(final_weights(fewer, s), Catch::Contains("learned on 1 constraints"));
  std::vector<double> far = w;
  far[0] = c[0].upper * 10 + 100;
  const SessionLog outside = read_session_log(write("far.jsonl", log_text(s, ids, far)));
  CHECK_THROWS_WITH(final_weights(outside, s), Catch::Contains("outside its bounds") && Catch::Contains(c[0].id));
  CHECK_THROWS_AS(read_session_log(write("not.jsonl", "{\"type\": \"query\"}\n")), InputError);
  CHECK_THROWS_AS(read_session_log("/nonexistent/aplnav.jsonl"), InputError);
}

TEST_CASE("session log: a second header or a record after the final one is refused naming its line") {
  const planner::Scenario s = tiny_scenario();
  std::vector<std::string> ids;
  std::vector<double> w;
  for (int k = 0; k < s.constraints().size(); ++k) {
    ids.push_back(s.constraints()[k].id);
    w.push_back(0.0);
  }
  const std::string one = log_text(s, ids, w);
  CHECK_NOTHROW(read_session_log(write("one.jsonl", one)));
  // two logs joined: which final record would count?
  CHECK_THROWS_WITH(read_session_log(write("two.jsonl", one + one)),
                    Catch::Contains("two.jsonl:3: a second session header"));
  // a record appended after the session ended
  CHECK_THROWS_WITH(read_session_log(write("after.jsonl", one + "{\"type\": \"query\"}\n")),
                    Catch::Contains("after.jsonl:3: a \"query\" record after the final record of line 2"));
}

TEST_CASE("session log: a world the header names that no longer loads is reported as the log's") {
  const planner::Scenario s = tiny_scenario();
  std::vector<std::string> ids;
  for (int k = 0; k < s.constraints().size(); ++k) ids.push_back(s.constraints()[k].id);
  std::string text = log_text(s, ids, std::vector<double>(ids.size(), 0.0));
  const std::string world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  for (auto at = text.find(world); at != std::string::npos; at = text.find(world, at + 1)) {
    text.replace(at, world.size(), "/nonexistent/aplnav/tiny");
  }
  const SessionLog log = read_session_log(write("moved.jsonl", text));
  CHECK_THROWS_WITH(session_scenario(log), Catch::Contains("moved.jsonl:1: rebuilding the session's world and rules: ") &&
                                               Catch::Contains("/nonexistent/aplnav/tiny"));
  CHECK_THROWS_WITH(read_session_log(APLNAV_SOURCE_DIR), Catch::Contains("is a folder"));
}

namespace {

// A choice between tasks other than the paper's: the alternative listed last.
class LastListed : public TaskChoice {
 public:
  std::string name() const override { return "lastlisted"; }
  std::optional<std::size_t> choose(const std::vector<TaskAlternative>& alternatives) const override {
    return alternatives.size() - 1;
  }
};

}  // namespace

TEST_CASE("session log: the header names the choice between tasks only when it is not the paper's rule") {
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}});
  LinearUser user(hidden_weight(problem, 1));
  SessionOptions o = options(5);
  const auto plain = session_header(problem, o, user, kContext);
  CHECK_FALSE(plain.contains("task_choice"));
  o.task_choice = std::make_shared<MaxTimeSaving>();
  CHECK(session_header(problem, o, user, kContext) == plain);

  // another rule is recorded, used by the session, and refused on reading if it is not registered
  o.task_choice = std::make_shared<LastListed>();
  const auto other = session_header(problem, o, user, kContext);
  CHECK(other["task_choice"] == "lastlisted");
  CHECK_THROWS_WITH(options_from_header(other), Catch::Contains("'lastlisted'") && Catch::Contains("maxtimesaving"));
  auto named = plain;
  named["task_choice"] = "maxtimesaving";
  const SessionOptions back = options_from_header(named);
  REQUIRE(back.task_choice);
  CHECK(back.task_choice->name() == "maxtimesaving");

  // the session asks what the replacement picks
  Session by_last(problem, o);
  Session by_time(problem, options(5));
  const auto q_last = by_last.next_query();
  const auto q_time = by_time.next_query();
  REQUIRE(q_last);
  REQUIRE(q_time);
  CHECK(q_last->evaluated == q_time->evaluated);
  // every task of L' has an alternative at the start: the last one is asked
  CHECK(q_last->task == q_last->evaluated.back());
}

TEST_CASE("session log: a study participant's log, written with known metrics, replays and refuses to go on") {
  TempDir dir;
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
  // the answers of a person: a simulated user's, given by a user of kind "participant"
  auto sim = make_user("sim", problem, 3);
  struct Answering : StudyParticipantUser {
    User* inner = nullptr;
    Choice choose(const Query& q, const Problem& p) override { return inner->choose(q, p); }
  } person;
  person.inner = sim.get();
  RunOptions measured;
  measured.log_path = (dir.path / "measured.jsonl").string();
  const SessionReport reference = run_session(problem, options(5), person, kContext, measured);

  // the same session with the metrics given instead of computed: the same bytes
  auto again = make_user("sim", problem, 3);
  person.inner = again.get();
  RunOptions known;
  known.log_path = (dir.path / "known.jsonl").string();
  known.known_metrics = KnownMetrics{reference.initial, reference.no_learning, reference.final_spec, reference.w_no_learning};
  run_session(problem, options(5), person, kContext, known);
  CHECK(read_all(known.log_path) == read_all(measured.log_path));
  const auto records = read_log(known.log_path, false);
  CHECK(records.front()["user"] == nlohmann::json{{"kind", "participant"}});
  CHECK_FALSE(records.back().contains("hidden"));

  // replayed by a participant user that cannot answer: every logged answer is applied, nothing asked
  StudyParticipantUser replaying;
  RunOptions resume;
  resume.log_path = known.log_path;
  resume.resume = true;
  const std::string before = read_all(known.log_path);
  const SessionReport replayed = run_session(problem, options(5), replaying, kContext, resume);
  CHECK(replayed.w_final == reference.w_final);
  CHECK(read_all(known.log_path) == before);

  // cut before its last answer: the session cannot go on outside the study interface
  const auto ends = record_ends(before);
  write_all(dir.path / "cut.jsonl", before.substr(0, ends[ends.size() - 3]));
  resume.log_path = (dir.path / "cut.jsonl").string();
  StudyParticipantUser named(resume.log_path);
  CHECK_THROWS_WITH(run_session(problem, options(5), named, kContext, resume),
                    Catch::Contains("cut.jsonl") && Catch::Contains("study participant") &&
                        Catch::Contains("aplnav serve"));
}
