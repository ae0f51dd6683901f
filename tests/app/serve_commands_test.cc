// `aplnav serve` and `aplnav study export`, run as a researcher runs them.
#include <catch2/catch.hpp>

#include <csignal>
#include <cstdio>
#include <fstream>

#include "study/db.h"
#include "tests/test_tls.h"
#include "tests/test_util.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses
#include <httplib.h>

using aplnav::test::aplnav_binary;
using aplnav::test::read_file;
using aplnav::test::run;
using aplnav::test::TempDir;

namespace {

// `aplnav serve` with `args` running in the background, its output in `log`; stopped with SIGTERM.
class Serving {
 public:
  Serving(const std::string& args, const std::string& log) : log_(log) {
    // start it, note its pid, wait for the line saying where it listens
    const auto start = run(aplnav_binary() + " serve " + args + " > " + log + " 2>&1 & echo $!");
    REQUIRE(start.exit_code == 0);
    pid_ = std::stoi(start.output);
    for (int i = 0; i < 200 && output.find("listening on") == std::string::npos; ++i) {
      run("sleep 0.05");
      output = read_file(log);
    }
  }
  // The port of the "listening on" line.
  std::string port() const {
    const std::size_t at = output.find("127.0.0.1:") + 10;
    return output.substr(at, output.find('/', at) - at);
  }
  // Stops it; its whole output.
  std::string stop() {
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100 && read_file(log_).find("stopped") == std::string::npos; ++i) run("sleep 0.05");
    return read_file(log_);
  }
  std::string output;  // up to the "listening on" line

 private:
  std::string log_;
  int pid_ = 0;
};

}  // namespace

TEST_CASE("aplnav serve: starts on a free loopback port, answers, and stops on SIGTERM") {
  TempDir dir;
  Serving serve("--world " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny --db " + dir.file("s.db") + " --port 0",
                dir.file("serve.log"));
  REQUIRE_THAT(serve.output, Catch::Contains("listening on http://127.0.0.1:") && Catch::Contains("world tiny"));
  // the experimenter's view and its token, and the one condition made from the flags
  CHECK_THAT(serve.output,
             Catch::Matches("(.|\\n)*experimenter's view http://127\\.0\\.0\\.1:[0-9]+/admin#token=[0-9a-f]{32} (.|\\n)*"));
  CHECK_THAT(serve.output, Catch::Contains("1 condition(s) default (minvertex, feasible, 20 iterations), assignment balanced"));
  httplib::Client client("127.0.0.1", std::stoi(serve.port()));
  const auto world = client.Get("/api/world");
  REQUIRE(world);
  CHECK(world->status == 200);
  CHECK_THAT(world->body, Catch::Contains("\"name\":\"tiny\""));
  CHECK_THAT(serve.stop(), Catch::Contains("aplnav serve: stopped"));
}

TEST_CASE("aplnav serve: --tls-cert and --tls-key serve HTTPS only, and one without the other is an error, exit 2") {
  TempDir dir;
  const std::string cert = dir.file("cert.pem");
  const std::string key = dir.file("key.pem");
  aplnav::test::write_certificate(aplnav::test::new_key_pem(), cert, key);
  const std::string args = "--world " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny --db " + dir.file("s.db") +
                           " --port 0";
  const std::string base = aplnav_binary() + " serve " + args;
  const auto no_key = run(base + " --tls-cert " + cert);
  CHECK(no_key.exit_code == 2);
  CHECK_THAT(no_key.output, Catch::Contains("aplnav: error:") && Catch::Contains("needs --tls-key"));
  const auto no_cert = run(base + " --tls-key " + key);
  CHECK(no_cert.exit_code == 2);
  CHECK_THAT(no_cert.output, Catch::Contains("needs --tls-cert"));
  const auto swapped = run(base + " --tls-cert " + key + " --tls-key " + cert);
  CHECK(swapped.exit_code == 2);
  CHECK_THAT(swapped.output, Catch::Contains("--tls-cert " + key + ": not a certificate chain"));

  // started with both: the https address, served over TLS with this certificate
  Serving serve(args + " --tls-cert " + cert + " --tls-key " + key, dir.file("serve.log"));
  REQUIRE_THAT(serve.output, Catch::Contains("listening on https://127.0.0.1:") &&
                                 Catch::Contains("experimenter's view https://127.0.0.1:"));
  httplib::Client client("https://127.0.0.1:" + serve.port());
  client.set_ca_cert_path(cert);
  client.enable_server_certificate_verification(true);
  const auto world = client.Get("/api/world");
  REQUIRE(world);
  CHECK(world->status == 200);
  CHECK_THAT(serve.stop(), Catch::Contains("aplnav serve: stopped"));
}

TEST_CASE("aplnav serve: a database that cannot be opened is an error naming it, exit 2") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " serve --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --db " +
                     dir.file("no/such/dir/s.db") + " --port 0");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("aplnav: error:") && Catch::Contains("no/such/dir/s.db"));
  const auto bad_iterations = run(aplnav_binary() + " serve --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --db " +
                                  dir.file("s.db") + " --port 0 --iterations 21");
  CHECK(bad_iterations.exit_code == 2);
  CHECK_THAT(bad_iterations.output, Catch::Contains("1 to 20"));
}

TEST_CASE("aplnav study export: writes the files of a database and lists them") {
  TempDir dir;
  {
    aplnav::study::StudyDb db(dir.file("s.db"));
    db.create_participant("P01", "t", "tiny", 1, "trust");
  }
  const auto r = run(aplnav_binary() + " study export --db " + dir.file("s.db") + " --out " + dir.file("out"));
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("exported 1 participant(s), 0 answer(s)") && Catch::Contains("responses.csv"));
  CHECK_THAT(read_file(dir.file("out/responses.csv")), Catch::Contains("\n\"P01\",\"default\",\"tiny\",\"1\",\"trust\","));
  const auto missing = run(aplnav_binary() + " study export --db " + dir.file("none.db") + " --out " + dir.file("o"));
  CHECK(missing.exit_code != 0);
}

TEST_CASE("aplnav serve: --learner is checked with the policy before the server starts") {
  TempDir dir;
  const std::string base = aplnav_binary() + " serve --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --db " +
                           dir.file("s.db") + " --port 0";
  const auto unknown = run(base + " --learner psychic");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.output, Catch::Contains("aplnav: error:") && Catch::Contains("psychic"));
  // volume needs a posterior, which only the bayes learner keeps
  const auto volume = run(base + " --policy volume");
  CHECK(volume.exit_code == 2);
  CHECK_THAT(volume.output, Catch::Contains("volume") && Catch::Contains("bayes"));
}

TEST_CASE("aplnav serve: --design is read before the server starts and excludes the one-condition flags") {
  TempDir dir;
  const std::string base = aplnav_binary() + " serve --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --db " +
                           dir.file("s.db") + " --port 0";
  {
    std::ofstream(dir.file("bad.yaml")) << "conditions:\n  - name: a\n    policy: psychic\n";
  }
  const auto bad = run(base + " --design " + dir.file("bad.yaml"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("aplnav: error:") && Catch::Contains("bad.yaml:3:") &&
                             Catch::Contains("psychic"));
  {
    std::ofstream(dir.file("good.yaml")) << "conditions:\n  - name: a\n  - name: b\n    policy: random\n";
  }
  const auto both = run(base + " --design " + dir.file("good.yaml") + " --policy random");
  CHECK(both.exit_code == 2);
  CHECK_THAT(both.output, Catch::Contains("--design") && Catch::Contains("--policy"));
  CHECK(run(base + " --design " + dir.file("missing.yaml")).exit_code == 2);
}
