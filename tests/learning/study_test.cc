// Tests of the synthetic study (learning/study.h): small studies on the tiny world. The paper-sized
// study is in study_long_test.cc, labelled `long`.
#include "learning/study.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "learning/session_log.h"
#include "learning/report.h"
#include "learning/stats.h"

using namespace aplnav::learning;
namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

StudyOptions tiny_study(const fs::path& out, int jobs) {
  StudyOptions o;
  o.world_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.participants = 4;
  o.session.iterations = 4;
  o.session.sample = 3;
  o.session.seed = 11;
  o.jobs = jobs;
  o.out_dir = out.string();
  return o;
}

}  // namespace

TEST_CASE("study: a small study writes one CSV row per participant, the table, logs, rules and plots") {
  TempDir dir("aplnav_study_test");
  const StudyResult r = run_study(tiny_study(dir.path, 2));
  REQUIRE(r.rows.size() == 4);
  const std::string csv = read_all(dir.path / "participants.csv");
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  for (const char* col : {"n_rules", "alpha_all", "alpha_tasks", "time_ratio_task_initial", "time_ratio_task_final",
                          "time_ratio_global_initial", "time_ratio_global_final", "entropy_ratio_initial",
                          "entropy_ratio_final", "inconsistent_answers"})
    CHECK_THAT(header, Catch::Contains(col));
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  CHECK(rows == 4);
  for (int i = 1; i <= 4; ++i) {
    const std::string name = "p0" + std::to_string(i);
    CHECK(fs::exists(dir.path / "rules" / (name + ".yaml")));
    const auto records = read_log((dir.path / "logs" / (name + ".jsonl")).string(), false);
    REQUIRE(records.size() >= 2);
    CHECK(records.back()["type"] == "final");
  }
  for (const ParticipantRow& row : r.rows) {
    CHECK(row.n_rules >= 10);
    CHECK(row.iterations <= 4);
    CHECK(row.time_ratio_task_initial >= 1.0 - 1e-9);
    CHECK(row.time_ratio_global_initial > 0.0);
    CHECK(row.entropy_ratio_initial <= 1.0 + 1e-9);
    CHECK(row.w_star_in_final_space);  // deterministic users never contradict themselves
    CHECK(row.inconsistent_answers == 0);
    // sim users' weights are drawn inside the bounds, their reference paths are exact
    CHECK(row.w_star_outside_bounds == 0);
    CHECK(row.reference_exact);
  }
  CHECK_THAT(header, Catch::Contains("w_star_outside_bounds") && Catch::Contains("reference_exact"));
  CHECK_THAT(r.table, Catch::Contains("alpha_all") && Catch::Contains("time ratio, task") &&
                          Catch::Contains("time ratio, global") && Catch::Contains("entropy ratio") &&
                          Catch::Contains("F-test") && Catch::Contains("Pearson"));
  CHECK(read_all(dir.path / "results.txt") == r.table);
  CHECK(fs::exists(dir.path / "plots" / "fig7.gp"));
  CHECK(fs::exists(dir.path / "plots" / "fig8.gp"));
  if (r.plotted) {
    CHECK(fs::file_size(dir.path / "plots" / "fig7_time_ratio.png") > 1000);
    CHECK(fs::file_size(dir.path / "plots" / "fig8_time_entropy.png") > 1000);
  } else {
    WARN("plots not drawn: " << r.plot_note);
  }
}

TEST_CASE("study: the same seed gives the same CSV and logs whatever the number of threads") {
  TempDir a("aplnav_study_jobs1"), b("aplnav_study_jobs3");
  StudyOptions one = tiny_study(a.path, 1), three = tiny_study(b.path, 3);
  one.plots = three.plots = false;
  run_study(one);
  run_study(three);
  CHECK(read_all(a.path / "participants.csv") == read_all(b.path / "participants.csv"));
  CHECK(read_all(a.path / "results.txt") == read_all(b.path / "results.txt"));
  for (int i = 1; i <= 4; ++i) {
    const std::string log = "logs/p0" + std::to_string(i) + ".jsonl";
    CHECK(read_all(a.path / log) == read_all(b.path / log));
  }
}

TEST_CASE("study: noisy users and bad options") {
  TempDir dir("aplnav_study_noisy");
  StudyOptions o = tiny_study(dir.path, 2);
  o.user = "noisy";
  o.beta = 0.05;
  o.plots = false;
  const StudyResult r = run_study(o);
  CHECK(r.rows.size() == 4);
  StudyOptions bad = tiny_study(dir.path, 2);
  bad.user = "oracle";
  CHECK_THROWS_WITH(run_study(bad), Catch::Contains("sim, noisy, rule"));
  bad = tiny_study(dir.path, 2);
  bad.participants = 0;
  CHECK_THROWS_WITH(run_study(bad), Catch::Contains("--participants"));
}

TEST_CASE("study: participants who are not the learner, the same for any number of threads") {
  for (const char* user : {"rule", "threshold-noisy", "lexicographic"}) {
    INFO("user " << user);
    TempDir a(std::string("aplnav_study_") + user + "_1"), b(std::string("aplnav_study_") + user + "_3");
    StudyOptions one = tiny_study(a.path, 1), three = tiny_study(b.path, 3);
    one.user = three.user = user;
    one.beta = three.beta = 0.2;
    one.plots = three.plots = false;
    const StudyResult r = run_study(one);
    run_study(three);
    CHECK(read_all(a.path / "participants.csv") == read_all(b.path / "participants.csv"));
    for (int i = 1; i <= 4; ++i) {
      const std::string log = "logs/p0" + std::to_string(i) + ".jsonl";
      CHECK(read_all(a.path / log) == read_all(b.path / log));
      // the user's record and the evaluation against its own best paths
      const auto records = read_log((a.path / log).string(), false);
      CHECK(records.front()["user"]["kind"] == user);
      const auto& hidden = records.back()["hidden"];
      CHECK(hidden.contains("cost_excess_final"));
      CHECK(hidden.contains("w_star_outside_bounds"));
      CHECK_FALSE(hidden.contains("w_star_in_final_space"));
    }
    for (const ParticipantRow& row : r.rows) {
      CHECK_FALSE(row.reference_exact);
      // the initial paths are among the reference's candidates (the final ones need not be: a final
      // specification may beat the reference, an upper bound, which would show as a negative excess)
      CHECK(row.hidden_cost_excess_initial >= 0.0);
      CHECK(std::isfinite(row.hidden_cost_excess_final));
    }
  }
}

TEST_CASE("study: --diagnostics writes long.csv, one row per participant and iteration, starting from no learning") {
  TempDir dir("aplnav_study_diag_test");
  StudyOptions o = tiny_study(dir.path, 2);
  o.plots = false;
  o.session.diagnostics = 4;
  const StudyResult r = run_study(o);
  const std::string csv = read_all(dir.path / "long.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  CHECK(line == "participant,iteration,regret,time_ratio_task,alpha_all,width,distinct_paths");
  std::size_t expected = 0;
  for (const ParticipantRow& row : r.rows) expected += static_cast<std::size_t>(row.iterations) + 1;
  std::size_t n = 0;
  int last_participant = 0, last_iteration = -1;
  while (std::getline(lines, line)) {
    ++n;
    const int participant = std::stoi(line.substr(0, line.find(',')));
    const int iteration = std::stoi(line.substr(line.find(',') + 1));
    if (participant != last_participant) {
      // each participant starts at the no-learning specification, with its regret and ratio
      CHECK(iteration == 0);
      const ParticipantRow& row = r.rows[static_cast<std::size_t>(participant - 1)];
      CHECK_THAT(line, Catch::StartsWith(std::to_string(participant) + ",0," + csv_num(row.hidden_cost_excess_no_learning) +
                                         "," + csv_num(row.time_ratio_task_no_learning) + ","));
    } else {
      CHECK(iteration == last_iteration + 1);
    }
    last_participant = participant;
    last_iteration = iteration;
  }
  CHECK(n == expected);
  // and the logs carry the same records
  CHECK(read_all(dir.path / "logs" / "p01.jsonl").find("\"type\":\"diagnostics\"") != std::string::npos);

  // without the flag there is no long.csv
  TempDir plain("aplnav_study_nodiag_test");
  StudyOptions q = tiny_study(plain.path, 2);
  q.plots = false;
  run_study(q);
  CHECK_FALSE(fs::exists(plain.path / "long.csv"));
}
