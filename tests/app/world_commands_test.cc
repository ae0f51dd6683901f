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

TEST_CASE("aplnav world init: a skeleton that world check accepts and plan uses, kept unless --force") {
  TempDir dir;
  const std::string map = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml";
  const std::string out = dir.file("world.yaml");
  const auto r = run(aplnav_binary() + " world init " + map + " -o " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("world skeleton for " + map + " written to " + out) &&
                           Catch::Contains("1 connected part of free space") &&
                           Catch::Contains("corridor_1 dock_1 storage_1 parking_1 work_1 break_1 line_1") &&
                           Catch::Contains("render map --world " + out + " --grid"));

  // as written: valid, seven areas, the twelve tasks of four endpoints, and a task plans
  const auto check = run(aplnav_binary() + " world check " + out);
  INFO(check.output);
  CHECK(check.exit_code == 0);
  CHECK_THAT(check.output, Catch::Contains("areas      7") && Catch::Contains("tasks      12 (between 4 endpoint areas)") &&
                               Catch::Contains("\nvalid"));
  const auto plan = run(aplnav_binary() + " plan --world " + out + " --rules none --from dock_1 --to storage_1");
  INFO(plan.output);
  CHECK(plan.exit_code == 0);

  // a second time: refused, the file named and kept; --force replaces it
  const std::string text = aplnav::test::read_file(out);
  dir.write("world.yaml", "edited\n");
  const auto again = run(aplnav_binary() + " world init " + map + " -o " + out);
  CHECK(again.exit_code == 2);
  CHECK_THAT(again.output, Catch::Contains("aplnav: error: " + out + " exists") && Catch::Contains("--force"));
  CHECK(aplnav::test::read_file(out) == "edited\n");
  const auto forced = run(aplnav_binary() + " world init " + map + " -o " + out + " --force");
  CHECK(forced.exit_code == 0);
  CHECK(aplnav::test::read_file(out) == text);

  // --unknown-free is written into the file
  const auto free = run(aplnav_binary() + " world init " + map + " -o " + dir.file("free.yaml") + " --unknown-free");
  CHECK(free.exit_code == 0);
  CHECK_THAT(aplnav::test::read_file(dir.file("free.yaml")), Catch::Contains("\nunknown_is_obstacle: false"));

  // bad input: no -o, a world.yaml for the map, a missing map, an output in a missing folder
  CHECK(run(aplnav_binary() + " world init " + map).exit_code != 0);
  const auto world = run(aplnav_binary() + " world init " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/world.yaml -o " +
                         dir.file("w2.yaml"));
  CHECK(world.exit_code == 2);
  CHECK_THAT(world.output, Catch::Contains("tiny/world.yaml is a world.yaml"));
  const auto missing = run(aplnav_binary() + " world init " + dir.file("none.yaml") + " -o " + dir.file("w3.yaml"));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, Catch::Contains("none.yaml' does not exist"));
  const auto folder = run(aplnav_binary() + " world init " + map + " -o " + dir.file("no/w.yaml"));
  CHECK(folder.exit_code == 2);
  CHECK_THAT(folder.output, Catch::Contains("no/w.yaml") && Catch::Contains("does not exist"));
}

TEST_CASE("aplnav world init: the public ROS maps' skeletons pass world check and every task plans") {
  const std::string data = aplnav::test::shared_data_dir();
  if (data.empty()) {
    WARN("../shared/data is absent: the public maps are not checked");
    return;
  }
  for (const char* map : {"maps/nav2_warehouse/warehouse.yaml", "maps/aws_small_warehouse/map.yaml"}) {
    INFO(map);
    TempDir dir;
    const std::string out = dir.file("world.yaml");
    REQUIRE(run(aplnav_binary() + " world init " + data + "/" + map + " -o " + out).exit_code == 0);
    CHECK(run(aplnav_binary() + " world check " + out).exit_code == 0);
    // metrics plans every task of the default lattice
    const auto m = run(aplnav_binary() + " metrics --world " + out + " --rules none --no-global");
    INFO(m.output);
    CHECK(m.exit_code == 0);
    CHECK_THAT(m.output, Catch::Contains("12 tasks") && Catch::Contains("time_ratio_task    1.000000"));
  }
}
