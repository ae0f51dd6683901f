// Tests of `aplnav learn` and `aplnav study` (app/learn_commands.cc), run as the real binary on the
// tiny world.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

namespace fs = std::filesystem;

namespace {

struct Run {
  int code = -1;
  std::string out;
};

// Runs the aplnav binary with arguments (and stdin from `input` if given), capturing stdout+stderr.
Run aplnav(const std::string& args, const std::string& input = "") {
  std::string cmd = std::string(APLNAV_BINARY) + " " + args + " 2>&1";
  fs::path in_file;
  if (!input.empty()) {
    in_file = fs::temp_directory_path() / ("aplnav_input_" + std::to_string(::getpid()));
    std::ofstream(in_file) << input;
    cmd += " < '" + in_file.string() + "'";
  } else {
    cmd += " < /dev/null";
  }
  Run r;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!in_file.empty()) fs::remove(in_file);
  return r;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("aplnav_learn_cmd_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

const std::string kTiny = std::string("--world ") + APLNAV_SOURCE_DIR + "/worlds/tiny";

}  // namespace

TEST_CASE("learn command: a simulated session, cut short and resumed, gives the same log") {
  TempDir dir;
  const fs::path log = dir.path / "s.jsonl";
  const Run full = aplnav("learn " + kTiny + " --user noisy --beta 0.5 --iterations 6 --sample 2 --seed 4 --log '" +
                          log.string() + "'");
  INFO(full.out);
  REQUIRE(full.code == 0);
  CHECK_THAT(full.out, Catch::Contains("iteration  1") && Catch::Contains("time ratio, task"));
  const std::string expected = read_all(log);

  // cut after the third record (header, query, answer) and in the middle of the fifth
  std::size_t third = 0;
  for (int i = 0; i < 3; ++i) third = expected.find('\n', third) + 1;
  std::size_t fifth = expected.find('\n', expected.find('\n', third) + 1) + 1;
  for (const std::size_t cut : {third, fifth + 10}) {
    std::ofstream(log, std::ios::trunc | std::ios::binary) << expected.substr(0, cut);
    const Run resumed = aplnav("learn --resume '" + log.string() + "'");
    INFO(resumed.out);
    CHECK(resumed.code == 0);
    CHECK_THAT(resumed.out, Catch::Contains("resuming"));
    CHECK(read_all(log) == expected);
  }
}

TEST_CASE("learn command: the log does not depend on --jobs") {
  TempDir dir;
  std::string logs[2];
  for (const int jobs : {1, 3}) {
    std::string name = "j";
    name += std::to_string(jobs) + ".jsonl";
    const fs::path log = dir.path / name;
    const Run r = aplnav("learn " + kTiny + " --user sim --iterations 5 --sample all --no-global --jobs " +
                         std::to_string(jobs) + " --log '" + log.string() + "'");
    INFO(r.out);
    REQUIRE(r.code == 0);
    logs[jobs == 1 ? 0 : 1] = read_all(log);
  }
  CHECK(logs[0] == logs[1]);
}

TEST_CASE("learn command: a person at the terminal answers 1 or 2") {
  TempDir dir;
  const fs::path log = dir.path / "t.jsonl";
  const Run r = aplnav("learn " + kTiny + " --user terminal --iterations 3 --sample all --no-global --log '" +
                           log.string() + "'",
                       "2\nwhat\n1\n2\n");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("1) current path") && Catch::Contains("2) alternative path") &&
                        Catch::Contains("Please type 1 or 2"));
  const std::string text = read_all(log);
  CHECK_THAT(text, Catch::Contains("\"choice\":\"alternative\"") && Catch::Contains("\"choice\":\"best\""));
  // input that ends before the budget: an error, the log kept for --resume
  const fs::path log2 = dir.path / "t2.jsonl";
  const Run cut = aplnav("learn " + kTiny + " --user terminal --iterations 3 --sample all --no-global --log '" +
                             log2.string() + "'",
                         "1\n");
  CHECK(cut.code == 2);
  CHECK_THAT(cut.out, Catch::Contains("input ended"));
  const Run more = aplnav("learn --resume '" + log2.string() + "'", "2\n2\n");
  INFO(more.out);
  CHECK(more.code == 0);
}

TEST_CASE("learn command: a session killed while waiting for an answer loses nothing and resumes") {
  TempDir dir;
  const fs::path log = dir.path / "k.jsonl";
  int in[2];
  REQUIRE(::pipe(in) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // the child: aplnav learn with a terminal user reading from the pipe
    ::dup2(in[0], 0);
    ::close(in[1]);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    const std::string world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
    const std::string log_arg = log.string();
    ::execl(APLNAV_BINARY, "aplnav", "learn", "--world", world.c_str(), "--user", "terminal", "--iterations", "3",
            "--sample", "all", "--no-global", "--log", log_arg.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(in[0]);
  // answer the first query, then wait until the second one is in the log
  REQUIRE(::write(in[1], "2\n", 2) == 2);
  auto records = [&] {
    const std::string text = read_all(log);
    return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  };
  for (int i = 0; i < 600 && records() < 4; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  REQUIRE(records() == 4);  // header, query 1, answer 1, query 2
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(in[1]);
  CHECK(WIFSIGNALED(status));

  // every record written before the kill is there, and the session goes on from query 2
  const std::string before = read_all(log);
  CHECK_THAT(before, Catch::Contains("\"choice\":\"alternative\""));
  const Run resumed = aplnav("learn --resume '" + log.string() + "'", "1\n1\n");
  INFO(resumed.out);
  CHECK(resumed.code == 0);
  const std::string after = read_all(log);
  CHECK(after.substr(0, before.size()) == before);
  CHECK_THAT(after, Catch::Contains("\"type\":\"final\""));
}

TEST_CASE("learn command: bad flags are errors that say what would be right") {
  TempDir dir;
  const std::string log = "--log '" + (dir.path / "x.jsonl").string() + "'";
  Run r = aplnav("learn " + kTiny + " --user sim --sample few " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--sample few") && Catch::Contains("'all'"));
  r = aplnav("learn " + kTiny + " --user robot " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("sim, noisy, rule") && Catch::Contains("or terminal"));
  r = aplnav("learn " + kTiny + " --user sim --policy greedy " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("'greedy'") && Catch::Contains("minvertex, vertexsearch, random") &&
                        Catch::Contains("maxregret"));
  r = aplnav("learn " + kTiny + " --user sim --jobs 0 " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("at least 1 thread"));
  r = aplnav("learn " + kTiny + " --user sim --iterations -3 " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--iterations must be >= 0"));
  r = aplnav("learn " + kTiny + " --user sim");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--log FILE is required"));
  r = aplnav("learn --resume '" + (dir.path / "none.jsonl").string() + "' --seed 3");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("drop --seed"));
  r = aplnav("learn --resume '" + (dir.path / "none.jsonl").string() + "'");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("cannot be read"));
}

TEST_CASE("learn command: a world without tasks is refused before a log is written") {
  TempDir dir;
  const fs::path tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  for (const char* f : {"map.yaml", "map.pgm", "rules.yaml"}) fs::copy_file(tiny / f, dir.path / f);
  // the tiny world with no endpoints: a session of zero questions logged the initial rules as learned
  std::string world = read_all(tiny / "world.yaml");
  for (auto at = world.find("    endpoint: true\n"); at != std::string::npos; at = world.find("    endpoint: true\n")) {
    world.erase(at, std::string("    endpoint: true\n").size());
  }
  std::ofstream((dir.path / "world.yaml").string()) << world;
  const fs::path log = dir.path / "x.jsonl";
  const Run r = aplnav("learn --world '" + dir.path.string() + "' --user sim --log '" + log.string() + "'");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("world 'tiny'") && Catch::Contains("has no tasks") && Catch::Contains("endpoint: true"));
  CHECK_FALSE(fs::exists(log));
}

TEST_CASE("learn command: the bayes learner with a posterior policy runs, names itself and resumes from its log") {
  TempDir dir;
  const fs::path log = dir.path / "b.jsonl";
  const Run full = aplnav("learn " + kTiny + " --user noisy --beta 0.5 --iterations 4 --sample 2 --seed 3 --no-global "
                          "--policy infogain --learner bayes --learner-beta 0.5 --learner-samples 40 --learner-final mean "
                          "--log '" + log.string() + "'");
  INFO(full.out);
  REQUIRE(full.code == 0);
  CHECK_THAT(full.out, Catch::Contains("learner bayes (beta 0.5") && Catch::Contains("posterior: spread"));
  const std::string expected = read_all(log);
  CHECK_THAT(expected, Catch::Contains("\"learner\":{") && Catch::Contains("\"final\":\"mean\""));
  // cut after the header and the first query and answer, resumed with every setting from the log
  std::size_t third = 0;
  for (int i = 0; i < 3; ++i) third = expected.find('\n', third) + 1;
  std::ofstream(log, std::ios::trunc | std::ios::binary) << expected.substr(0, third);
  const Run resumed = aplnav("learn --resume '" + log.string() + "'");
  INFO(resumed.out);
  CHECK(resumed.code == 0);
  CHECK(read_all(log) == expected);
  // the learner is the log's
  const Run again = aplnav("learn --resume '" + log.string() + "' --learner feasible");
  CHECK(again.code == 2);
  CHECK_THAT(again.out, Catch::Contains("drop --learner"));
}

TEST_CASE("learn command: learner flags that do not fit are errors that say what to change") {
  TempDir dir;
  const std::string log = "--log '" + (dir.path / "x.jsonl").string() + "'";
  Run r = aplnav("learn " + kTiny + " --user sim --policy volume " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("policy volume needs a posterior") && Catch::Contains("--learner bayes"));
  r = aplnav("learn " + kTiny + " --user sim --learner-beta 2 " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("add --learner bayes"));
  r = aplnav("learn " + kTiny + " --user sim --learner tabular " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--learner tabular") && Catch::Contains("feasible") && Catch::Contains("bayes"));
  r = aplnav("learn " + kTiny + " --user sim --learner bayes --learner-final median " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--learner-final median") && Catch::Contains("argmax"));
  r = aplnav("learn " + kTiny + " --user sim --learner bayes --learner-beta -1 " + log);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--learner-beta"));
  r = aplnav("study " + kTiny + " --participants 1 --policy infogain --out '" + (dir.path / "s").string() + "'");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--learner bayes"));
}

TEST_CASE("study command: prints the results table and writes the CSV") {
  TempDir dir;
  const Run r = aplnav("study " + kTiny + " --participants 3 --iterations 3 --sample 2 --no-plots --out '" +
                       dir.path.string() + "'");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("alpha_tasks") && Catch::Contains("paired one-sided t") &&
                        Catch::Contains("participants.csv"));
  CHECK(fs::exists(dir.path / "participants.csv"));
  CHECK(fs::exists(dir.path / "logs" / "p03.jsonl"));
  // a study log resumes as a learn session too
  const fs::path log = dir.path / "logs" / "p02.jsonl";
  const std::string expected = read_all(log);
  std::ofstream(log, std::ios::trunc | std::ios::binary) << expected.substr(0, expected.find('\n') + 1);
  const Run resumed = aplnav("learn --resume '" + log.string() + "'");
  INFO(resumed.out);
  CHECK(resumed.code == 0);
  CHECK(read_all(log) == expected);
}
