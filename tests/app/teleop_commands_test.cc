// `aplnav teleop`, `teleop replay` and `teleop analyze` end to end on the tiny world, run as a user runs
// them (app/teleop_commands.cc), including a trial killed with SIGKILL in the middle.
#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <nlohmann/json.hpp>
#include <sstream>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>

#include "sim/teleop_trial.h"
#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

extern char** environ;

namespace {

nlohmann::json json_of(const std::string& output) {
  const auto brace = output.find('{');
  REQUIRE(brace != std::string::npos);
  return nlohmann::json::parse(output.substr(brace));
}

const std::string kTiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";

// east along the south of the central block: down the west area, then east through the road
const char* kScript =
    "0 twist 0.6 0\n"
    "0.2 twist 0.3 -0.9\n"
    "1.9 twist 0.8 0\n"
    "4.0 press up\n"
    "4.5 release up\n"
    "5.0 twist 0.8 0.1\n"
    "8.0 end\n";

std::string teleop(const TempDir& dir, const std::string& script, const std::string& extra = "") {
  return aplnav_binary() + " teleop --world " + kTiny + " --from west --to east --participant p03 --script " + script +
         " --record " + dir.file("trial.jsonl") + " " + extra;
}

}  // namespace

TEST_CASE("aplnav teleop: a scripted trial is recorded, replays within 1 cm and is analysed beside the planner") {
  TempDir dir;
  const auto script = dir.write("drive.txt", kScript);
  const auto r = run(teleop(dir, script, "--json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = json_of(r.output);
  CHECK(j["participant"] == "p03");
  CHECK(j["steps"].get<long>() > 0);
  CHECK(j["driven_m"].get<double>() > 3.0);

  // the log: header with the study's fields, then the records
  const auto log = aplnav::sim::read_trial(dir.file("trial.jsonl"));
  CHECK(log.header["participant"] == "p03");
  CHECK(log.header["world"] == "tiny");
  CHECK(log.header["task"]["from"] == "west");
  CHECK(log.header["task"]["to"] == "east");
  CHECK(log.header["rules"].get<std::string>().find("worlds/tiny/rules.yaml") != std::string::npos);
  CHECK(log.header.contains("start_time"));
  REQUIRE(log.outcome.has_value());
  CHECK(log.states.size() >= static_cast<std::size_t>(20 * log.states.back().t_s));

  // replay
  const auto rp = run(aplnav_binary() + " teleop replay --json " + dir.file("trial.jsonl"));
  INFO(rp.output);
  REQUIRE(rp.exit_code == 0);
  const auto rj = json_of(rp.output);
  CHECK(rj["within_1cm"] == true);
  CHECK(rj["position_error_m"].get<double>() < 0.01);
  CHECK(rj["complete"] == true);

  // analysis: the driven path and the planner's, per rule
  const auto an = run(aplnav_binary() + " teleop analyze --json " + dir.file("trial.jsonl"));
  INFO(an.output);
  REQUIRE(an.exit_code == 0);
  const auto aj = json_of(an.output);
  for (const char* col : {"driven", "initial", "base"}) {
    REQUIRE(aj.contains(col));
    CHECK(aj[col]["path_length_m"].get<double>() > 0);
    CHECK(aj[col]["zones"].contains("south_road"));
    CHECK(aj[col]["zones"].contains("walkway_avoid"));
    CHECK(aj[col]["zones"]["dock_slow"].contains("time_over_limit_s"));
    CHECK(aj[col]["zones"]["north_road"].contains("distance_against_m"));
  }
  CHECK(aj["driven"]["path_length_m"].get<double>() == Approx(j["driven_m"].get<double>()).epsilon(0.02));
  // the initial specification follows every rule; the base path cuts through the avoid zone
  CHECK(aj["initial"]["zones"]["walkway_avoid"]["time_inside_s"].get<double>() == 0);
  CHECK(aj["initial"]["zones"]["dock_slow"]["time_over_limit_s"].get<double>() == 0);
  CHECK(aj["initial"]["reached"] == true);
  CHECK(aj["final"].is_null());  // no --final session given

  // the table
  const auto table = run(aplnav_binary() + " teleop analyze " + dir.file("trial.jsonl"));
  CHECK(table.exit_code == 0);
  CHECK_THAT(table.output, Contains("walkway_avoid: time inside [s]") && Contains("driven") && Contains("initial"));

  // other rules to judge against
  const auto rules = dir.write("rules.yaml",
                               "rules:\n  - id: everywhere\n    type: avoid\n    polygon: [[0.5, 0.5], [11.5, 0.5], "
                               "[11.5, 7.5], [0.5, 7.5]]\n");
  const auto other = run(aplnav_binary() + " teleop analyze --json --rules " + rules + " " + dir.file("trial.jsonl"));
  INFO(other.output);
  REQUIRE(other.exit_code == 0);
  const auto oj = json_of(other.output);
  CHECK(oj["driven"]["zones"].size() == 1);
  CHECK(oj["driven"]["zones"]["everywhere"]["time_inside_s"].get<double>() > 5.0);
}

TEST_CASE("aplnav teleop: a trial on a bare map of any name records its files, replays and is analysed") {
  // a bare map whose YAML is not map.yaml, beside its image, and rules kept elsewhere
  TempDir dir;
  const std::string image = aplnav::test::read_file(kTiny + "/map.pgm");
  dir.write("scan.pgm", image);
  dir.write("site_scan.yaml",
            "image: scan.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
            "free_thresh: 0.196\n");
  const auto script = dir.write("drive.txt", kScript);
  const auto r = run(aplnav_binary() + " teleop --world " + dir.file("site_scan.yaml") + " --rules " + kTiny +
                     "/rules.yaml --from 1.2,4.0 --to 10.8,3.0 --participant p07 --script " + script + " --record " +
                     dir.file("trial.jsonl"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);

  // the header names the exact files
  const auto log = aplnav::sim::read_trial(dir.file("trial.jsonl"));
  CHECK(log.header["world_file"] == dir.file("site_scan.yaml"));
  CHECK(log.header["map_file"] == dir.file("site_scan.yaml"));
  CHECK(log.header["map_image"] == dir.file("scan.pgm"));

  // replay and analysis rebuild the world from them, from another working directory
  const auto rp = run("cd / && " + aplnav_binary() + " teleop replay --json " + dir.file("trial.jsonl"));
  INFO(rp.output);
  REQUIRE(rp.exit_code == 0);
  CHECK(json_of(rp.output)["within_1cm"] == true);
  const auto an = run("cd / && " + aplnav_binary() + " teleop analyze --json " + dir.file("trial.jsonl"));
  INFO(an.output);
  REQUIRE(an.exit_code == 0);
  const auto aj = json_of(an.output);
  CHECK(aj["driven"]["path_length_m"].get<double>() > 3.0);
  CHECK(aj["initial"]["zones"].contains("walkway_avoid"));
}

TEST_CASE("aplnav teleop: a log of an older aplnav, which names only the world's folder, still replays and analyses") {
  TempDir dir;
  const auto script = dir.write("drive.txt", kScript);
  const auto r = run(teleop(dir, script));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // the header as older aplnav wrote it: no world_file, map_file, map_image
  std::istringstream in(aplnav::test::read_file(dir.file("trial.jsonl")));
  std::string line, old;
  std::getline(in, line);
  auto header = nlohmann::ordered_json::parse(line);
  REQUIRE(header.contains("world_file"));
  for (const char* key : {"world_file", "map_file", "map_image"}) header.erase(key);
  REQUIRE(header["world_dir"] == kTiny);
  old = header.dump() + "\n";
  while (std::getline(in, line)) old += line + "\n";
  const auto log = dir.write("old.jsonl", old);
  const auto rp = run(aplnav_binary() + " teleop replay --json " + log);
  INFO(rp.output);
  REQUIRE(rp.exit_code == 0);
  CHECK(json_of(rp.output)["within_1cm"] == true);
  const auto an = run(aplnav_binary() + " teleop analyze --json " + log);
  INFO(an.output);
  CHECK(an.exit_code == 0);
}

TEST_CASE("aplnav teleop: a trial killed with SIGKILL leaves a readable log that replays") {
  TempDir dir;
  const auto script = dir.write("long.txt", "0 twist 0.4 0\n1 twist 0.3 -0.5\n2 twist 0.5 0\n30 end\n");
  const std::string log_path = dir.file("trial.jsonl");
  const std::string cmd = "exec " + teleop(dir, script, "--real-time") + " > /dev/null 2>&1";
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) == 0);

  // wait until the trial has run for 1.5 s of simulated time, then kill it
  double seen = -1;
  for (int i = 0; i < 400 && seen < 1.5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      const auto logs = aplnav::sim::read_trial_log(log_path);
      if (!logs.empty() && !logs.back().states.empty()) seen = logs.back().states.back().t_s;
    } catch (const std::exception&) {
      // not yet written
    }
  }
  REQUIRE(::kill(pid, SIGKILL) == 0);
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  CHECK(WIFSIGNALED(status));
  REQUIRE(seen >= 1.5);

  // readable, without an outcome, states up to at least what was seen before the kill
  const auto log = aplnav::sim::read_trial(log_path);
  CHECK_FALSE(log.outcome.has_value());
  CHECK(log.participant() == "p03");
  CHECK(log.states.back().t_s >= seen);
  CHECK(log.states.back().t_s < 30);
  CHECK(log.states.size() >= static_cast<std::size_t>(20 * log.states.back().t_s));
  const auto rp = run(aplnav_binary() + " teleop replay --json " + log_path);
  INFO(rp.output);
  CHECK(rp.exit_code == 0);
  CHECK(json_of(rp.output)["complete"] == false);
  const auto an = run(aplnav_binary() + " teleop analyze --json " + log_path);
  CHECK(an.exit_code == 0);
}

TEST_CASE("aplnav teleop: bad scripts are errors with the line, and what was recorded before stays intact") {
  TempDir dir;
  const auto good = dir.write("good.txt", "0 twist 0.5 0\n1 end\n");
  REQUIRE(run(teleop(dir, good)).exit_code == 0);
  const std::string before = aplnav::test::read_file(dir.file("trial.jsonl"));
  REQUIRE(!before.empty());

  const std::pair<const char*, const char*> cases[] = {
      {"0 twist 0.5 0\n2 press up\n1 release up\n", "bad.txt:3"},
      {"0 twist 0.5 0\n1 press enter\n", "unknown key 'enter'"},
      {"0 twist 0.5 0\n1 twist 0.5\n", "bad.txt:2"},
      {"0 twist 0.5 0\nhello\n", "bad.txt:2"},
  };
  for (const auto& [text, expected] : cases) {
    const auto bad = dir.write("bad.txt", text);
    const auto r = run(teleop(dir, bad));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("aplnav: error:") && Contains(expected));
    CHECK(aplnav::test::read_file(dir.file("trial.jsonl")) == before);
  }

  // the keyboard needs a display; without one the command says what to do instead
  const auto headless = run("env -u DISPLAY -u WAYLAND_DISPLAY " + aplnav_binary() + " teleop --world " + kTiny +
                            " --from west --to east --participant p --keyboard --record " + dir.file("trial.jsonl"));
  CHECK(headless.exit_code == 2);
  CHECK_THAT(headless.output, Contains("needs a display") && Contains("--script"));
  CHECK(aplnav::test::read_file(dir.file("trial.jsonl")) == before);

  // a file that is not a trial log is not appended to
  const auto other = dir.write("notes.txt", "my notes\n");
  const auto n = run(aplnav_binary() + " teleop --world " + kTiny + " --from west --to east --participant p --script " +
                     good + " --record " + other);
  CHECK(n.exit_code == 2);
  CHECK_THAT(n.output, Contains("is not a trial log"));
  CHECK(aplnav::test::read_file(other) == "my notes\n");

  // bad flags and logs
  CHECK_THAT(run(aplnav_binary() + " teleop --world " + kTiny + " --from west --to east --participant p").output,
             Contains("exactly one of --keyboard and --script"));
  CHECK_THAT(run(aplnav_binary() + " teleop --world " + kTiny + " --from west --to nowhere --participant p --script " +
                 good).output,
             Contains("has no area 'nowhere'"));
  const auto junk = dir.write("junk.jsonl", "{\"type\":\"header\",\"format\":\"something-else\"}\n");
  const auto rj = run(aplnav_binary() + " teleop replay " + junk);
  CHECK(rj.exit_code == 2);
  CHECK_THAT(rj.output, Contains("junk.jsonl:1"));
  const auto fin = run(aplnav_binary() + " teleop analyze --final " + dir.file("none.jsonl") + " " + dir.file("trial.jsonl"));
  CHECK(fin.exit_code == 2);
  CHECK_THAT(fin.output, Contains("none.jsonl"));
}

TEST_CASE("aplnav teleop: a folder as --record, a trial without states and a world moved away are named") {
  TempDir dir;
  const std::string script = dir.write("s.txt", "0 twist 0.5 0\n0.5 end\n");
  const std::string teleop = aplnav_binary() + " teleop --world " + kTiny + " --rules none --from west --to east --script " +
                             script + " --participant p";
  // a folder as the log: a bare filesystem error before
  auto r = run(teleop + " --record " + dir.path().string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("aplnav: error: --record '" + dir.path().string() + "' is a folder"));
  const std::string log = dir.file("t.jsonl");
  r = run(teleop + " --record " + log);
  REQUIRE(r.exit_code == 0);
  const std::string text = aplnav::test::read_file(log);
  // the header alone: analysed as a trial of no length before
  const std::string header_only = dir.write("h.jsonl", text.substr(0, text.find('\n') + 1));
  for (const char* command : {"replay", "analyze"}) {
    r = run(aplnav_binary() + " teleop " + command + " " + header_only);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(header_only + ":1: the trial recorded no state"));
  }
  // the world the header names has gone: the error says which log named it
  std::string moved = text;
  for (auto at = moved.find(kTiny); at != std::string::npos; at = moved.find(kTiny, at + 1)) {
    moved.replace(at, kTiny.size(), dir.file("gone"));
  }
  const std::string gone = dir.write("gone.jsonl", moved);
  r = run(aplnav_binary() + " teleop analyze " + gone);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("rebuilding the trial of " + gone + ":1: ") && Contains(dir.file("gone")));
}

TEST_CASE("aplnav teleop analyze --final: the final specification's path of a learning session stands beside the trial") {
  TempDir dir;
  const auto script = dir.write("drive.txt", kScript);
  REQUIRE(run(teleop(dir, script)).exit_code == 0);
  const auto learn = run(aplnav_binary() + " learn --world " + kTiny + " --user sim --iterations 4 --seed 5 --log " +
                         dir.file("s.jsonl"));
  INFO(learn.output);
  REQUIRE(learn.exit_code == 0);

  // the final column is the lattice path `aplnav plan --session LOG` gives for the same task (the
  // one `sim run` drives, there with legs to the requested points added)
  const auto an = run(aplnav_binary() + " teleop analyze --json --final " + dir.file("s.jsonl") + " " +
                      dir.file("trial.jsonl"));
  INFO(an.output);
  REQUIRE(an.exit_code == 0);
  const auto j = json_of(an.output);
  REQUIRE(j.contains("final"));
  CHECK(j["final"]["reached"] == true);
  CHECK(j["final_session"]["iterations"].get<int>() >= 1);
  const auto plan = run(aplnav_binary() + " plan --json --from west --to east --session " + dir.file("s.jsonl"));
  INFO(plan.output);
  REQUIRE(plan.exit_code == 0);
  const auto pj = json_of(plan.output);
  CHECK(j["final"]["time_to_goal_s"].get<double>() == Approx(pj["time_s"].get<double>()).epsilon(1e-9));
  CHECK(j["final"]["path_length_m"].get<double>() == Approx(pj["length_m"].get<double>()).epsilon(1e-9));
  const auto sim = run(aplnav_binary() + " sim run --json --from west --to east --weights final:" + dir.file("s.jsonl"));
  INFO(sim.output);
  REQUIRE(sim.exit_code == 0);
  const auto sj = json_of(sim.output);
  CHECK(sj["lattice_planned_time_s"].get<double>() == Approx(pj["time_s"].get<double>()).epsilon(1e-9));
  const auto table = run(aplnav_binary() + " teleop analyze --final " + dir.file("s.jsonl") + " " + dir.file("trial.jsonl"));
  CHECK(table.exit_code == 0);
  CHECK_THAT(table.output, Contains("final"));

  // an interrupted session has no final specification yet
  const std::string text = aplnav::test::read_file(dir.file("s.jsonl"));
  dir.write("cut.jsonl", text.substr(0, text.find('\n') + 1));
  const auto cut = run(aplnav_binary() + " teleop analyze --final " + dir.file("cut.jsonl") + " " + dir.file("trial.jsonl"));
  CHECK(cut.exit_code == 2);
  CHECK_THAT(cut.output, Contains("cut.jsonl"));
}
