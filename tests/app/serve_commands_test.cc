// `aplnav serve` and `aplnav study export`, run as a researcher runs them.
#include <catch2/catch.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "study/db.h"
#include "study/design.h"
#include "tests/test_tls.h"
#include "tests/app/serving.h"
#include "tests/test_util.h"

// after Eigen: glibc's <resolv.h>, which httplib includes, defines a macro `_res` that Eigen uses
#include <httplib.h>

using aplnav::test::aplnav_binary;
using aplnav::test::read_file;
using aplnav::test::run;
using aplnav::test::Serving;
using aplnav::test::TempDir;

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
  // a design says itself whether participants see their SUS score
  const auto sus = run(base + " --design " + dir.file("good.yaml") + " --show-sus-score");
  CHECK(sus.exit_code == 2);
  CHECK_THAT(sus.output, Catch::Contains("--design") && Catch::Contains("--show-sus-score"));
  CHECK(run(base + " --design " + dir.file("missing.yaml")).exit_code == 2);
}

TEST_CASE("aplnav serve: a design's conditions on two lattices of one world, kept with the study, a change refused") {
  TempDir dir;
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  {
    std::ofstream(dir.file("design.yaml")) << "conditions:\n"
                                              "  - name: coarse\n"
                                              "  - name: fine\n"
                                              "    lattice: 0.5\n"
                                              "assignment: latin_square\n";
  }
  const std::string args = "--world " + tiny + " --db " + dir.file("s.db") + " --port 0 --no-images";
  {
    Serving serve(args + " --design " + dir.file("design.yaml"), dir.file("serve.log"));
    REQUIRE_THAT(serve.output, Catch::Contains("listening on"));
    CHECK_THAT(serve.output, Catch::Contains("condition coarse on world tiny, lattice 1 m, radius 0.3 m, v_max 1 m/s, "
                                             "16-connected, eps 0.01 (") &&
                                 Catch::Contains("condition fine on world tiny, lattice 0.5 m"));
    // the second participant is in "fine" (latin square: coarse, fine)
    httplib::Client client("127.0.0.1", std::stoi(serve.port()));
    for (const char* id : {"P1", "P2"}) {
      const auto r = client.Post("/api/participants", std::string("{\"participant_id\":\"") + id + "\",\"consent\":true}",
                                 "application/json");
      REQUIRE(r);
      CHECK(r->status == 201);
    }
    serve.stop();
  }
  {
    aplnav::study::StudyDb db(dir.file("s.db"));
    REQUIRE(db.participant_by_code("P2")->condition == "fine");
    CHECK_THAT(*db.condition_scenario("fine"), Catch::Contains("\"lattice\":0.5"));
    CHECK_THAT(*db.condition_scenario("coarse"), Catch::Contains("\"lattice\":1.0"));
  }

  // a restart with another lattice for a condition with participants: refused naming it and both values
  {
    std::ofstream(dir.file("changed.yaml")) << "conditions:\n"
                                               "  - name: coarse\n"
                                               "  - name: fine\n"
                                               "    lattice: 0.25\n"
                                               "assignment: latin_square\n";
  }
  const auto changed = run(aplnav_binary() + " serve " + args + " --design " + dir.file("changed.yaml"));
  CHECK(changed.exit_code == 2);
  CHECK_THAT(changed.output, Catch::Contains("condition 'fine' has 1 participant(s) who ran on lattice 0.5 (stored) "
                                             "and 0.25 (given)") &&
                                 Catch::Contains("changed.yaml:4:14"));
  // so is a flag that changes a condition the design leaves to it
  const auto flag = run(aplnav_binary() + " serve " + args + " --design " + dir.file("design.yaml") + " --lattice 0.8");
  CHECK(flag.exit_code == 2);
  CHECK_THAT(flag.output, Catch::Contains("condition 'coarse'") && Catch::Contains("lattice 1 (stored) and 0.8 (given)") &&
                              Catch::Contains("(--lattice, the server's flags)"));

  // the export reads the stored scenarios: no --world needed, and one given is not used
  const auto exported = run(aplnav_binary() + " study export --db " + dir.file("s.db") + " --out " + dir.file("out"));
  CHECK(exported.exit_code == 0);
  CHECK_THAT(read_file(dir.file("out/results.txt")), Catch::Contains("participant(s) on tiny"));
  CHECK_THAT(read_file(dir.file("out/conditions/fine/results.txt")), Catch::Contains("participant(s) on tiny"));
  const auto with_world = run(aplnav_binary() + " study export --db " + dir.file("s.db") + " --out " +
                              dir.file("out2") + " --world " + tiny);
  CHECK(with_world.exit_code == 0);
  CHECK_THAT(with_world.output, Catch::Contains("--world " + tiny + " is not used"));
}

TEST_CASE("aplnav serve: a database from before scenarios were kept takes the flags' scenario and keeps it") {
  TempDir dir;
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  {
    aplnav::study::StudyDb db(dir.file("s.db"));
    db.define_condition("default", aplnav::study::StudyCondition{}.settings_json());
    REQUIRE(db.create_participant("P01", "t", "tiny", 1, "trust", "", "default"));
  }
  // its export needs --world, as before
  const auto before = run(aplnav_binary() + " study export --db " + dir.file("s.db") + " --out " + dir.file("o1") +
                          " --world " + tiny);
  CHECK(before.exit_code == 0);
  CHECK_THAT(read_file(dir.file("o1/results.txt")), Catch::Contains("participant(s) on tiny"));
  {
    Serving serve("--world " + tiny + " --lattice 0.5 --db " + dir.file("s.db") + " --port 0 --no-images",
                  dir.file("serve.log"));
    REQUIRE_THAT(serve.output, Catch::Contains("condition default on world tiny, lattice 0.5 m"));
    serve.stop();
  }
  aplnav::study::StudyDb db(dir.file("s.db"));
  CHECK_THAT(*db.condition_scenario("default"), Catch::Contains("\"lattice\":0.5") && Catch::Contains("worlds/tiny"));
}

TEST_CASE("aplnav serve: bad scenario flags and design fields are refused naming them, exit 2") {
  TempDir dir;
  const std::string base = aplnav_binary() + " serve --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --db " +
                           dir.file("s.db") + " --port 0 --no-images";
  const auto lattice = run(base + " --lattice -1");
  CHECK(lattice.exit_code == 2);
  CHECK_THAT(lattice.output, Catch::Contains("--lattice is -1; give a positive lattice step"));
  const auto connectivity = run(base + " --connectivity 12");
  CHECK(connectivity.exit_code == 2);
  CHECK_THAT(connectivity.output, Catch::Contains("--connectivity is 12; give 8 or 16"));
  const auto v_max = run(base + " --v-max 0");
  CHECK(v_max.exit_code == 2);
  CHECK_THAT(v_max.output, Catch::Contains("--v-max is 0"));
  const auto robot = run(base + " --robot " + dir.file("none.urdf"));
  CHECK(robot.exit_code == 2);
  CHECK_THAT(robot.output, Catch::Contains("--robot") && Catch::Contains("none.urdf"));
  CHECK(run(base + " --rules none").exit_code != 0);    // each participant draws theirs
  CHECK(run(base + " --session s.jsonl").exit_code != 0);
  {
    std::ofstream(dir.file("bad.yaml")) << "conditions:\n  - name: a\n    lattice: coarse\n";
  }
  const auto field = run(base + " --design " + dir.file("bad.yaml"));
  CHECK(field.exit_code == 2);
  CHECK_THAT(field.output, Catch::Contains("bad.yaml:3:") && Catch::Contains("lattice"));
  {
    std::ofstream(dir.file("fine.yaml")) << "conditions:\n  - name: a\n    lattice: 0.001\n";
  }
  const auto too_fine = run(base + " --design " + dir.file("fine.yaml"));
  CHECK(too_fine.exit_code == 2);
  CHECK_THAT(too_fine.output, Catch::Contains("fine.yaml:2: condition 'a':"));
}

TEST_CASE("aplnav serve: a world not ready for a study is refused before it listens, naming each area at fault") {
  TempDir dir;
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  // the tiny world's points of interest lie 0.58 to 0.64 m from their vertices at the default lattice
  const auto strict = run(aplnav_binary() + " serve --world " + tiny + " --db " + dir.file("s.db") +
                          " --port 0 --no-images --snap-tolerance 0.1");
  CHECK(strict.exit_code == 2);
  CHECK_THAT(strict.output, Catch::Contains("the server's flags: condition 'default': world 'tiny' is not usable for "
                                            "a study") &&
                                Catch::Contains("area 'west'") && Catch::Contains("area 'north'") &&
                                Catch::Contains("task north->east"));
  CHECK_FALSE(aplnav::study::StudyDb(dir.file("s.db")).condition_scenario("default"));  // nothing kept
  // a design's snap_tolerance is a scenario field: refused when too strict, kept with the study when not
  {
    std::ofstream(dir.file("strict.yaml")) << "conditions:\n  - name: a\n    snap_tolerance: 0.1\n";
    std::ofstream(dir.file("loose.yaml")) << "conditions:\n  - name: a\n    snap_tolerance: 0.9\n";
    std::ofstream(dir.file("bad.yaml")) << "conditions:\n  - name: a\n    snap_tolerance: -1\n";
  }
  const std::string args = "--world " + tiny + " --db " + dir.file("d.db") + " --port 0 --no-images --design ";
  const auto refused = run(aplnav_binary() + " serve " + args + dir.file("strict.yaml"));
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.output, Catch::Contains("strict.yaml:2: condition 'a': world 'tiny' is not usable for a study"));
  const auto bad = run(aplnav_binary() + " serve " + args + dir.file("bad.yaml"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("bad.yaml:3:") && Catch::Contains("snap_tolerance is -1"));
  {
    Serving serve(args + dir.file("loose.yaml"), dir.file("serve.log"));
    REQUIRE_THAT(serve.output, Catch::Contains("listening on"));
    serve.stop();
  }
  aplnav::study::StudyDb db(dir.file("d.db"));
  CHECK_THAT(*db.condition_scenario("a"), Catch::Contains("\"snap_tolerance\":0.9"));
}

TEST_CASE("aplnav serve: --robot gives the clearance and the speed unless --radius or --v-max do") {
  TempDir dir;
  const std::string urdf = std::string(APLNAV_SOURCE_DIR) + "/models/diffdrive/urdf/diffdrive.urdf";
  Serving serve("--world " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny --db " + dir.file("s.db") +
                    " --port 0 --no-images --robot " + urdf + " --v-max 0.5",
                dir.file("serve.log"));
  REQUIRE_THAT(serve.output, Catch::Contains("listening on"));
  CHECK_THAT(serve.output, Catch::Contains("v_max 0.5 m/s") && !Catch::Contains("radius 0.3 m"));
  serve.stop();
}

TEST_CASE("aplnav serve: a condition on another world gives its participants that world's page") {
  TempDir dir;
  {
    std::ofstream(dir.file("design.yaml")) << "conditions:\n"
                                              "  - name: small\n"
                                              "  - name: large\n"
                                              "    world: " << APLNAV_SOURCE_DIR << "/worlds/facility\n"
                                              "assignment: latin_square\n";
  }
  Serving serve("--world " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny --db " + dir.file("s.db") +
                    " --port 0 --no-images --design " + dir.file("design.yaml"),
                dir.file("serve.log"));
  REQUIRE_THAT(serve.output, Catch::Contains("listening on"));
  CHECK_THAT(serve.output, Catch::Contains("world tiny, facility, database") &&
                               Catch::Contains("condition large on world facility, lattice 1 m"));
  httplib::Client client("127.0.0.1", std::stoi(serve.port()));
  std::string token;
  for (const char* id : {"P1", "P2"}) {
    const auto r = client.Post("/api/participants", std::string("{\"participant_id\":\"") + id + "\",\"consent\":true}",
                               "application/json");
    REQUIRE(r);
    REQUIRE(r->status == 201);
    token = r->body.substr(r->body.find("\"token\":\"") + 9, 32);
  }
  // before registering the first condition's world; P2 (in "large") gets the facility and its map
  const auto anyone = client.Get("/api/world");
  REQUIRE(anyone);
  CHECK_THAT(anyone->body, Catch::Contains("\"name\":\"tiny\"") && Catch::Contains("\"map_url\":\"/api/world/0/map.png\""));
  const auto p2 = client.Get("/api/world", {{"Authorization", "Bearer " + token}});
  REQUIRE(p2);
  CHECK_THAT(p2->body, Catch::Contains("\"name\":\"facility\"") && Catch::Contains("\"map_url\":\"/api/world/1/map.png\""));
  const auto map = client.Get("/api/world/1/map.png");
  REQUIRE(map);
  CHECK(map->status == 200);
  CHECK(map->get_header_value("Content-Type") == "image/png");
  serve.stop();
  aplnav::study::StudyDb db(dir.file("s.db"));
  CHECK(db.participant_by_code("P2")->world == "facility");
}
