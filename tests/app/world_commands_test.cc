// The `aplnav world` commands, run as a user would run them.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;

TEST_CASE("aplnav world check: the embedded facility by default, ready for a study, exit 0") {
  const auto r = run(aplnav_binary() + " world check");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("world facility") && Catch::Contains("80.00 x 50.00 m") &&
                           Catch::Contains("tasks      72") && Catch::Contains("components 1 connected part") &&
                           Catch::Contains("loading_dock") && Catch::Contains("valid"));
  CHECK_THAT(r.output, Catch::Contains("  lattice    1 m, radius 0.3 m, 16-connected: 3173 vertices, built in ") &&
                           Catch::Contains("  snapping   9 endpoint areas within 2 m (two lattice steps); farthest 0.71 m") &&
                           Catch::Contains("  coarsest   --lattice 1 m: every task works (3173 vertices") &&
                           Catch::Contains("ready for a study: all 72 tasks have a path"));
  // checked at a finer lattice, the coarsest that works is still found
  const auto fine = run(aplnav_binary() + " world check --lattice 0.5 --radius 0.25");
  CHECK(fine.exit_code == 0);
  CHECK_THAT(fine.output, Catch::Contains("  lattice    0.5 m, radius 0.25 m") &&
                              Catch::Contains("  coarsest   --lattice 1 m: every task works") && Catch::Contains("tried 1 m"));
}

namespace {

// A 12 x 8 m hall at 0.1 m cells (outer wall, free inside) as a plain PGM with its map.yaml, and a
// world.yaml with endpoints a at (2, 2) and b at (10, 6) plus `areas`. With `shelf`, a 2 x 2 m shelf
// at x 5-7, y 3-5 drawn as a rim one cell thick, free inside, with a one-cell gap at the top (as SLAM
// maps leave them): its inside belongs to the hall's free space, but no robot fits through.
void write_hall(const TempDir& dir, bool shelf, const std::string& areas) {
  const int w = 120, h = 80;
  std::string pgm = "P2\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int row = 0; row < h; ++row) {
    const int iy = h - 1 - row;
    for (int ix = 0; ix < w; ++ix) {
      bool blocked = ix == 0 || iy == 0 || ix == w - 1 || iy == h - 1;
      const bool in_box = ix >= 50 && ix <= 69 && iy >= 30 && iy <= 49;
      const bool rim = in_box && (ix == 50 || ix == 69 || iy == 30 || iy == 49);
      if (shelf && rim && !(iy == 49 && ix == 60)) blocked = true;
      pgm += blocked ? "0 " : "254 ";
    }
    pgm += "\n";
  }
  dir.write("hall/map.pgm", pgm);
  dir.write("hall/map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                             "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  dir.write("hall/world.yaml",
            "name: hall\nmap: map.yaml\nareas:\n"
            "  - {id: a, kind: storage, polygon: [[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]], poi: [2.0, 2.0], endpoint: true}\n"
            "  - {id: b, kind: loading_dock, polygon: [[9.5, 5.5], [10.5, 5.5], [10.5, 6.5], [9.5, 6.5]], poi: [10.0, 6.0], endpoint: true}\n" +
                areas);
}

}  // namespace

TEST_CASE("aplnav world check: a point of interest inside a shelf, snapped behind its wall, is not usable for a study, exit 1") {
  TempDir dir;
  write_hall(dir, true,
             "  - {id: shelf, kind: storage, polygon: [[5.2, 3.2], [6.8, 3.2], [6.8, 4.8], [5.2, 4.8]], poi: [6.05, 4.0], endpoint: true}\n");
  const auto r = run(aplnav_binary() + " world check " + dir.file("hall"));
  CHECK(r.exit_code == 1);
  // today's summary first; the graph alone accepts the point: its nearest vertex lies 1.53 m away
  CHECK_THAT(r.output, Catch::Contains("tasks      6 (between 3 endpoint areas)") && Catch::Contains("valid\n"));
  CHECK_THAT(r.output, Catch::Contains("farthest 1.53 m (shelf)"));
  CHECK_THAT(r.output,
             Catch::Contains("world 'hall' is not usable for a study at --lattice 1 m, --radius 0.3 m, --connectivity 16, "
                             "snap tolerance 2 m (two lattice steps):") &&
                 Catch::Contains("  area 'shelf': its point of interest (6.05, 4.00): the straight way to the vertex it snaps "
                                 "to, (7.50, 3.50) 1.53 m away, is blocked at") &&
                 Catch::Contains("move the point of interest to the open side") &&
                 Catch::Contains("  task a->shelf: not usable: its goal 'shelf' is at fault (above)") &&
                 Catch::Contains("  task shelf->b: not usable: its start 'shelf' is at fault (above)") &&
                 Catch::Contains("no lattice of 1, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1 m makes every task work"));
  CHECK_THAT(r.output, !Catch::Contains("task a->b") && !Catch::Contains("ready for a study"));
  // moved to the open side of the shelf, the point works
  write_hall(dir, true,
             "  - {id: shelf, kind: storage, polygon: [[5.2, 5.1], [6.8, 5.1], [6.8, 5.9], [5.2, 5.9]], poi: [6.05, 5.5], endpoint: true}\n");
  const auto fixed = run(aplnav_binary() + " world check " + dir.file("hall"));
  CHECK(fixed.exit_code == 0);
  CHECK_THAT(fixed.output, Catch::Contains("ready for a study: all 6 tasks have a path"));
}

TEST_CASE("aplnav world check: a snap tolerance the lattice cannot keep names the areas and the coarsest lattice that works") {
  TempDir dir;
  write_hall(dir, false, "");
  const auto r = run(aplnav_binary() + " world check " + dir.file("hall") + " --snap-tolerance 0.1");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("snapping   2 endpoint areas within 0.1 m; farthest 0.71 m") &&
                           Catch::Contains("  area 'a': its point of interest (2.00, 2.00) lies 0.71 m from the nearest "
                                           "graph vertex (1.50, 1.50), farther than the snap tolerance 0.1 m") &&
                           Catch::Contains("  task a->b: not usable: both its start 'a' and its goal 'b' are at fault") &&
                           Catch::Contains("  every task works at --lattice 0.15 m, the coarsest of 1, 0.75, 0.5, 0.35, "
                                           "0.25, 0.2, 0.15 m ("));
  // the lattice it names works
  const auto ok = run(aplnav_binary() + " world check " + dir.file("hall") + " --snap-tolerance 0.1 --lattice 0.15");
  CHECK(ok.exit_code == 0);
  CHECK_THAT(ok.output, Catch::Contains("coarsest   --lattice 0.15 m: every task works"));
}

TEST_CASE("aplnav world check: a bare map has no tasks, so it is not usable for a study, exit 1") {
  const auto r = run(aplnav_binary() + " world check " + APLNAV_SOURCE_DIR + "/worlds/tiny/map.yaml");
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("valid\n") && Catch::Contains("  lattice    1 m, radius 0.3 m") &&
                           Catch::Contains("not usable for a study: world 'map' has no tasks (a bare map.yaml") &&
                           Catch::Contains("aplnav world init"));
}

TEST_CASE("aplnav world check: bad scenario flags are refused naming them, exit 2") {
  auto r = run(aplnav_binary() + " world check --snap-tolerance -1");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--snap-tolerance -1: give a distance >= 0 m (0: two lattice steps)"));
  r = run(aplnav_binary() + " world check --lattice 0");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("lattice spacing 0 m is invalid"));
  r = run(aplnav_binary() + " world check --eps 1.5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("eps 1.5 is outside (0, 1)"));
  r = run(aplnav_binary() + " world check " + APLNAV_SOURCE_DIR + "/worlds/tiny --world " + APLNAV_SOURCE_DIR +
          "/worlds/facility");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("two worlds given; name the world once, as the path or as --world"));
  // --world is the path's other spelling
  r = run(aplnav_binary() + " world check --world " + APLNAV_SOURCE_DIR + "/worlds/tiny");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("world tiny") && Catch::Contains("ready for a study: all 6 tasks"));
}

TEST_CASE("aplnav world check: public ROS maps with areas, one point of interest inside a shelf (skips without ../shared/data)") {
  const std::string maps = aplnav::test::shared_data_dir() + "/maps";
  if (aplnav::test::shared_data_dir().empty()) {
    WARN("../shared/data is absent: skipped");
    return;
  }
  TempDir dir;
  auto area = [](const std::string& id, double x, double y) {
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "  - {id: %s, kind: storage, polygon: [[%g, %g], [%g, %g], [%g, %g], [%g, %g]], poi: [%g, %g], "
                  "endpoint: true}\n",
                  id.c_str(), x - 0.1, y - 0.1, x + 0.1, y - 0.1, x + 0.1, y + 0.1, x - 0.1, y + 0.1, x, y);
    return std::string(buf);
  };
  // the Nav2 depot: points of interest in the aisles and the open floor
  dir.write("depot/world.yaml", "name: depot\nmap: " + maps + "/nav2_warehouse/warehouse.yaml\nareas:\n" +
                                    area("dock", -5.0, -23.5) + area("aisle", -11.0, -12.0) + area("office", 5.0, 22.0) +
                                    area("charger", 12.0, 0.0));
  const auto depot = run(aplnav_binary() + " world check " + dir.file("depot"));
  CHECK(depot.exit_code == 0);
  CHECK_THAT(depot.output, Catch::Contains("coarsest   --lattice 1 m") && Catch::Contains("ready for a study: all 12 tasks"));
  // the AWS bookstore, its shelves' unknown insides counted as free (as a map whose shelves were
  // scanned hollow): a point on a free strip inside a shelf's rim snaps 1.20 m away, outside the shelf
  dir.write("aws/world.yaml", "name: aws\nmap: " + maps + "/aws_small_warehouse/map.yaml\nunknown_is_obstacle: false\n"
                              "areas:\n" + area("entrance", -5.0, 0.0) + area("packing", 3.0, -2.0) +
                                  area("shelf_inside", -1.7, 3.075));
  const auto aws = run(aplnav_binary() + " world check " + dir.file("aws"));
  CHECK(aws.exit_code == 1);
  CHECK_THAT(aws.output, Catch::Contains("area 'shelf_inside': its point of interest (-1.70, 3.08): the straight way to "
                                         "the vertex it snaps to, (-0.50, 3.00) 1.20 m away, is blocked") &&
                             Catch::Contains("task entrance->shelf_inside: not usable"));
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
  CHECK_THAT(c.output, Catch::Contains("--grid") && Catch::Contains("--snap-tolerance") && Catch::Contains("--lattice"));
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
