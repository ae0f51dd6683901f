// The `aplnav world` commands, run as a user would run them.
#include <catch2/catch.hpp>

#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;

TEST_CASE("aplnav world check: the embedded facility by default, exit 0") {
  const auto r = run(aplnav_binary() + " world check");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("world facility") && Catch::Contains("80.00 x 50.00 m") &&
                           Catch::Contains("tasks      72") && Catch::Contains("components 1 connected part") &&
                           Catch::Contains("loading_dock") && Catch::Contains("valid"));
}

TEST_CASE("aplnav world check: an invalid world exits 2 with the error") {
  TempDir dir;
  dir.write("world.yaml", "map: map.yaml\nareas: [\n");
  const auto r = run(aplnav_binary() + " world check " + dir.path().string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("aplnav: error:") && Catch::Contains("world.yaml:") &&
                           Catch::Contains("YAML syntax error"));
}

TEST_CASE("aplnav world check: props are checked as the scene builder reads them, not left for sim") {
  TempDir dir;
  const std::string map = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml";
  dir.write("w/world.yaml", "name: p\nmap: " + map + "\nprops: 5\n");
  auto r = run(aplnav_binary() + " world check " + dir.file("w"));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("world.yaml:3:8: props must be a list") && !Catch::Contains("valid"));
  dir.write("w/world.yaml", "name: p\nmap: " + map + "\nprops:\n  - {id: a, mesh: nothing.obj, position: [1, 1]}\n");
  r = run(aplnav_binary() + " world check " + dir.file("w"));
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("nothing.obj"));
}

TEST_CASE("aplnav world check --grid writes the grid as loaded") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " world check " + APLNAV_SOURCE_DIR + "/worlds/tiny --grid " + dir.file("g.csv"));
  REQUIRE(r.exit_code == 0);
  const std::string csv = aplnav::test::read_file(dir.file("g.csv"));
  // 80 rows of 120 values; the bottom row (first line) is outer wall
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 80);
  const std::string first = csv.substr(0, csv.find('\n'));
  CHECK(std::count(first.begin(), first.end(), ',') == 119);
  CHECK(first.find("100,100,100") == 0);
}

TEST_CASE("aplnav --help lists the commands, and every command has help") {
  const auto r = run(aplnav_binary() + " --help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("world"));
  const auto c = run(aplnav_binary() + " world check --help");
  CHECK(c.exit_code == 0);
  CHECK_THAT(c.output, Catch::Contains("--grid"));
  const auto bad = run(aplnav_binary() + " world check --no-such-flag");
  CHECK(bad.exit_code != 0);
}

TEST_CASE("aplnav world rasterize regenerates the tiny map byte for byte") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " world rasterize " + APLNAV_SOURCE_DIR + "/worlds/tiny/layout.yaml -o " +
                     dir.file("map.pgm"));
  REQUIRE(r.exit_code == 0);
  CHECK(aplnav::test::read_file(dir.file("map.pgm")) ==
        aplnav::test::read_file(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.pgm"));
}
