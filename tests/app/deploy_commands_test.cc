// The `aplnav export nav2|route|rmf` and `aplnav import nav2` commands, run as a user runs them
// (app/deploy_commands.cc).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "tests/test_util.h"
#include "worlds/occupancy_map.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

namespace {

std::string tiny() {
  std::string dir = APLNAV_SOURCE_DIR;
  dir.append("/worlds/tiny");
  return dir;
}

aplnav::test::RunResult run_aplnav(const std::string& args) { return run(aplnav_binary() + " " + args); }

}  // namespace

TEST_CASE("aplnav export nav2: masks, parameters and a picture, import nav2 takes the keepout zone back") {
  TempDir dir;
  auto r = run_aplnav("export nav2 --world " + tiny() + " -o " + dir.file("nav2") + " --picture " + dir.file("m.png"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("keepout   walkway_avoid; impassable areas: line"));
  CHECK_THAT(r.output, Contains("speed     dock_slow"));
  for (const char* f : {"nav2/keepout.yaml", "nav2/keepout.pgm", "nav2/speed.yaml", "nav2/speed.pgm",
                        "nav2/nav2_params.yaml", "m.png"}) {
    CHECK(std::filesystem::exists(dir.file(f)));
  }
  r = run_aplnav("import nav2 --tolerance 0 --keepout " + dir.file("nav2/keepout.yaml") + " -o " + dir.file("rules.yaml"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("1 avoid rules"));
  const YAML::Node rules = YAML::LoadFile(dir.file("rules.yaml"))["rules"];
  REQUIRE(rules.size() == 1);
  CHECK(rules[0]["type"].as<std::string>() == "avoid");
  // the imported rules are a rules file aplnav reads, and (traced without simplification) give the same mask
  r = run_aplnav("export nav2 --world " + tiny() + " --rules " + dir.file("rules.yaml") + " -o " + dir.file("again"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(aplnav::load_map(dir.file("again/keepout.yaml")).data() == aplnav::load_map(dir.file("nav2/keepout.yaml")).data());
}

TEST_CASE("aplnav export route and rmf: a GeoJSON graph and an RMF nav graph") {
  TempDir dir;
  auto r = run_aplnav("export route --world " + tiny() + " --weights base -o " + dir.file("graph.geojson"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream in(dir.file("graph.geojson"));
  const auto j = nlohmann::json::parse(in);
  CHECK(j["type"] == "FeatureCollection");
  CHECK(j["features"].size() > 100);
  r = run_aplnav("export rmf --world " + tiny() + " --level ground -o " + dir.file("nav_graph.yaml"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(YAML::LoadFile(dir.file("nav_graph.yaml"))["levels"]["ground"]["lanes"].size() > 100);
}

TEST_CASE("aplnav export and import: bad flags exit with code 2 naming the flag or file") {
  TempDir dir;
  auto r = run_aplnav("export nav2 --world " + tiny() + " --threshold 0 -o " + dir.file("x"));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--threshold"));
  r = run_aplnav("export rmf --world " + tiny() + " --weights nope.json -o " + dir.file("g.yaml"));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("nope.json"));
  r = run_aplnav("import nav2 --keepout " + dir.file("missing.yaml") + " -o " + dir.file("r.yaml"));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("missing.yaml"));
  r = run_aplnav("import nav2 -o " + dir.file("r.yaml"));
  CHECK(r.exit_code == 2);
}
