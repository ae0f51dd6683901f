// The skeleton world.yaml of `aplnav world init` (worlds/world_init.h): it loads as written with one
// example area of each kind in free space, names its map relative to itself, describes the free space,
// refuses to overwrite, and names what is wrong with its input.
#include "worlds/world_init.h"

#include <filesystem>
#include <set>

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "tests/turned_world.h"
#include "worlds/errors.h"
#include "worlds/image_io.h"

namespace aplnav::test {
namespace {

using Catch::Contains;
namespace fs = std::filesystem;

const std::string kTinyMap = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml";

// Every cell whose centre lies in a non-impassable example is free, the examples do not overlap, and
// every point of interest lies in the part of free space the examples share.
void check_examples(const WorldSkeleton& s) {
  const World& w = s.map;
  const OccupancyGrid& g = w.grid;
  std::set<AreaKind> kinds;
  for (const Area& a : s.examples) kinds.insert(a.kind);
  CHECK(kinds.size() == all_area_kinds().size());
  const int part = w.component_of(s.examples.front().poi);
  REQUIRE(part >= 0);
  for (const Area& a : s.examples) {
    INFO(a.id);
    CHECK(w.component_of(a.poi) == part);
    CHECK(a.polygon.contains(a.poi));
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    g.cell_bounds(a.polygon.points, x0, y0, x1, y1);
    int inside = 0, blocked = 0;
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        if (!a.polygon.contains(g.cell_center(ix, iy))) continue;
        ++inside;
        blocked += !w.traversable(ix, iy);
      }
    }
    CHECK(inside > 0);
    CHECK(blocked == 0);
    for (const Area& b : s.examples) {
      if (&a == &b) continue;
      for (const Vec2& p : b.polygon.points) CHECK_FALSE(a.polygon.contains(p));
    }
  }
}

// The skeleton as `world check` loads it: the file written at `out`.
World load_written(const WorldSkeleton& s, const std::string& out) {
  REQUIRE(read_file(out) == s.text);
  return load_world(out);
}

TEST_CASE("world init: the tiny map's skeleton loads as written, one example of each kind in free space") {
  TempDir dir;
  const std::string out = dir.file("site/world.yaml");
  fs::create_directories(dir.file("site"));
  const WorldSkeleton s = write_world_skeleton(kTinyMap, out, false);
  const World w = load_written(s, out);
  REQUIRE(w.areas.size() == 7);
  check_examples(s);

  // the examples as written, with the flags of the study's facility
  for (std::size_t i = 0; i < w.areas.size(); ++i) {
    CHECK(w.areas[i].id == s.examples[i].id);
    CHECK(w.areas[i].kind == all_area_kinds()[i]);
    CHECK(w.areas[i].poi.isApprox(s.examples[i].poi));
  }
  CHECK(w.areas[w.find_area("dock_1")].endpoint);
  CHECK(w.areas[w.find_area("line_1")].impassable);
  CHECK_FALSE(w.areas[w.find_area("break_1")].endpoint);
  // four endpoints: every ordered pair is a task
  CHECK(w.tasks.size() == 12);
  // the impassable example splits no part of free space
  CHECK(w.component_count() == s.map.component_count());

  // the map by its absolute path when only the root joins it to the file, relative when a folder does
  CHECK_THAT(s.text, Contains("\nmap: " + fs::path(kTinyMap).lexically_normal().string() + " "));
  CHECK(w.map.yaml_path == fs::path(kTinyMap).lexically_normal().string());
  fs::create_directories(dir.file("maps"));
  fs::copy_file(kTinyMap, dir.file("maps/map.yaml"));
  fs::copy_file(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.pgm", dir.file("maps/map.pgm"));
  const WorldSkeleton beside = write_world_skeleton(dir.file("maps/map.yaml"), dir.file("site/w2.yaml"), false);
  CHECK_THAT(beside.text, Contains("\nmap: ../maps/map.yaml "));
  CHECK(load_world(dir.file("site/w2.yaml")).map.yaml_path == dir.file("maps/map.yaml"));
  // (a map called map.yaml names the world after its folder)
  CHECK_THAT(beside.text, Contains("\nname: maps\n"));
  CHECK(w.name == "tiny");
  CHECK_THAT(s.text, Contains("# The map: 12.00 x 8.00 m, 120 x 80 cells of 0.1 m; map frame x 0.00 .. 12.00, y 0.00 .. 8.00 m."));
  CHECK_THAT(s.text, Contains("1 connected part (cells"));
  CHECK_THAT(s.text, Contains("#   part 1: "));
  CHECK_THAT(s.text, Contains("(here 4 endpoint\n# areas: 12 tasks)"));
  CHECK_THAT(s.text, Contains("aplnav render map --world " + out + " --grid"));
  CHECK(s.parts.size() == 1);
  CHECK(s.parts.front().cells == static_cast<long long>(std::llround(s.map.free_fraction() * 120 * 80)));

  // the point inside each part lies in it, with the free space the comment gives
  const FreePart& p = s.parts.front();
  CHECK(s.map.component_of(p.inside) == p.component);
  CHECK(p.clearance_m > 0.5);
}

TEST_CASE("world init: the skeleton is the same for the same map and lists every part of free space") {
  // a 10 m x 10 m map cut in two by a wall at x = 5, plus a closed 1.6 m x 1.6 m room and a 0.4 m pocket
  TempDir dir;
  const int n = 100;
  std::vector<std::uint8_t> px(n * n, 254);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const double x = (col + 0.5) * 0.1, y = (n - row - 0.5) * 0.1;
      const bool wall = x > 4.9 && x < 5.1;
      const bool room_wall = x > 6 && x < 8 && y > 6 && y < 8 && !(x > 6.2 && x < 7.8 && y > 6.2 && y < 7.8);
      const bool pocket_wall = x > 1 && x < 1.8 && y > 1 && y < 1.8 && !(x > 1.2 && x < 1.6 && y > 1.2 && y < 1.6);
      if (wall || room_wall || pocket_wall) px[row * n + col] = 0;
    }
  }
  write_pgm(dir.file("map.pgm"), n, n, px);
  dir.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const WorldSkeleton s = world_skeleton(dir.file("map.yaml"), dir.file("world.yaml"));
  REQUIRE(s.parts.size() == 4);
  // the two halves (the west one less the pocket, the east one less the room), the room, the pocket
  CHECK(s.parts[0].cells == 49 * 100 - 8 * 8);
  CHECK(s.parts[1].cells == 49 * 100 - 20 * 20);
  CHECK(s.parts[2].cells == 16 * 16);
  CHECK(s.parts[3].cells == 4 * 4);
  CHECK_THAT(s.text, Contains("in 4 connected parts"));
  CHECK_THAT(s.text, Contains("#   part 3: 2.56 m^2, e.g. ["));
  CHECK_THAT(s.text, Contains("#   and 1 smaller part (0.16 m^2 in all)"));
  CHECK_THAT(s.text, Contains("open free space of part 1."));
  check_examples(s);
  CHECK(world_skeleton(dir.file("map.yaml"), dir.file("world.yaml")).text == s.text);

  // the map beside the file is named by its file name, and the folder gives the world's name
  CHECK_THAT(s.text, Contains("\nmap: map.yaml "));
  CHECK_THAT(s.text, Contains("\nname: " + fs::path(dir.path()).filename().string() + "\n"));

  // unknown cells as free space are written as such
  const WorldSkeleton u = world_skeleton(dir.file("map.yaml"), dir.file("world.yaml"), WorldInitOptions{false});
  CHECK_THAT(u.text, Contains("unknown_is_obstacle: false"));
  CHECK_FALSE(parse_world(u.text, dir.file("world.yaml")).unknown_is_obstacle);
}

TEST_CASE("world init: a turned map gets its examples in free space of the map frame") {
  TempDir dir;
  Turn t;
  t.origin = Vec2(3.5, -2.0);
  t.yaw_rad = 1.0;
  write_turned_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", dir.path(), t);
  const std::string out = dir.file("turned.yaml");
  const WorldSkeleton s = write_world_skeleton(dir.file("map.yaml"), out, false);
  check_examples(s);
  const World w = load_written(s, out);
  CHECK(w.grid.yaw() == 1.0);
  CHECK(w.areas.size() == 7);
  CHECK_THAT(s.text, Contains("turned by yaw 1 rad about its origin (3.50, -2.00)"));
}

TEST_CASE("world init: an existing file is kept unless forced, and bad input is named") {
  TempDir dir;
  const std::string out = dir.write("world.yaml", "keep me\n");
  REQUIRE_THROWS_WITH(write_world_skeleton(kTinyMap, out, false),
                      Contains(out + " exists") && Contains("--force"));
  CHECK(read_file(out) == "keep me\n");
  const WorldSkeleton s = write_world_skeleton(kTinyMap, out, true);
  CHECK(read_file(out) == s.text);

  // the output: the map itself, a folder, a folder that does not exist
  fs::copy_file(kTinyMap, dir.file("map.yaml"));
  fs::copy_file(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.pgm", dir.file("map.pgm"));
  REQUIRE_THROWS_WITH(write_world_skeleton(dir.file("map.yaml"), dir.file("map.yaml"), true),
                      Contains(dir.file("map.yaml") + " is the map's own map.yaml"));
  REQUIRE_THROWS_WITH(write_world_skeleton(dir.file("map.yaml"), dir.file("map.pgm"), true),
                      Contains(dir.file("map.pgm") + " is the map's own image"));
  CHECK(read_file(dir.file("map.yaml")) == read_file(kTinyMap));
  REQUIRE_THROWS_WITH(write_world_skeleton(kTinyMap, dir.path().string(), true),
                      Contains("world.yaml '" + dir.path().string() + "' is a folder"));
  REQUIRE_THROWS_WITH(write_world_skeleton(kTinyMap, dir.file("no/such/w.yaml"), false),
                      Contains("w.yaml") && Contains("does not exist"));

  // the map: missing, a folder, a world.yaml, a broken map.yaml
  REQUIRE_THROWS_WITH(world_skeleton(dir.file("nothing.yaml"), out), Contains("nothing.yaml' does not exist"));
  REQUIRE_THROWS_WITH(world_skeleton(dir.path().string(), out), Contains("is a folder"));
  const std::string tiny_world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/world.yaml";
  REQUIRE_THROWS_WITH(world_skeleton(tiny_world, out),
                      Contains(tiny_world + " is a world.yaml (it has 'map')") && Contains("ROS map.yaml"));
  const std::string broken = dir.write("broken.yaml", "image: none.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  REQUIRE_THROWS_WITH(world_skeleton(broken, out), Contains("broken.yaml"));
}

TEST_CASE("world init: a map without room for a robot is refused, naming the map and what it lacks") {
  TempDir dir;
  const auto map = [&](int n, std::uint8_t grey, int corridor_cells) {
    std::vector<std::uint8_t> px(n * n, grey);
    // a corridor across the middle, corridor_cells wide
    for (int row = n / 2; row < n / 2 + corridor_cells; ++row) {
      for (int col = 0; col < n; ++col) px[row * n + col] = 254;
    }
    write_pgm(dir.file("m.pgm"), n, n, px);
    return dir.write("m.yaml", "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                               "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  };
  REQUIRE_THROWS_WITH(world_skeleton(map(20, 0, 0), dir.file("w.yaml")),
                      Contains("m.yaml: the map has no free cells"));
  // unknown grey only: no free cells unless unknown counts as free
  REQUIRE_THROWS_WITH(world_skeleton(map(20, 128, 0), dir.file("w.yaml")), Contains("--unknown-free"));
  // a corridor 0.5 m wide is too narrow for a robot of radius 0.3 m
  REQUIRE_THROWS_WITH(world_skeleton(map(40, 0, 5), dir.file("w.yaml")),
                      Contains("m.yaml: no free space of the map is 0.70 m wide") && Contains("radius 0.3 m"));
  // a wide enough corridor takes the examples
  check_examples(world_skeleton(map(80, 0, 12), dir.file("w.yaml")));
}

TEST_CASE("world init: the public ROS maps get skeletons that load as written") {
  const std::string data = shared_data_dir();
  if (data.empty()) {
    WARN("../shared/data is absent: the public maps are not checked");
    return;
  }
  for (const char* map : {"maps/nav2_warehouse/warehouse.yaml", "maps/aws_small_warehouse/map.yaml",
                          "maps/aws_small_warehouse_slam/map.yaml"}) {
    INFO(map);
    TempDir dir;
    const std::string out = dir.file("world.yaml");
    const WorldSkeleton s = write_world_skeleton(data + "/" + map, out, false);
    check_examples(s);
    const World w = load_written(s, out);
    CHECK(w.areas.size() == 7);
    CHECK(w.tasks.size() == 12);
    CHECK(w.component_count() == s.map.component_count());
    // the examples lie in the largest part of free space
    CHECK(w.component_of(w.areas.front().poi) == s.parts.front().component);
  }
}

}  // namespace
}  // namespace aplnav::test
