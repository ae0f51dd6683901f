#include "worlds/world.h"

#include <set>

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/image_io.h"
#include "worlds/occupancy_map.h"
#include "worlds/errors.h"

using aplnav::AreaKind;
using aplnav::InputError;
using aplnav::load_world;
using aplnav::test::TempDir;

namespace {

// A 10 m x 10 m map at 0.1 m with an obstacle block x 4..6, y 4..6 and, when `split`, a wall across
// x = 5 that cuts the free space in two.
void write_map(const TempDir& dir, bool split = false) {
  const int n = 100;
  std::vector<std::uint8_t> px(n * n, 254);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const double x = (col + 0.5) * 0.1;
      const double y = (n - row - 0.5) * 0.1;
      const bool block = x > 4 && x < 6 && y > 4 && y < 6;
      const bool wall = split && x > 4.9 && x < 5.1;
      if (block || wall) px[row * n + col] = 0;
    }
  }
  aplnav::write_pgm(dir.file("map.pgm"), n, n, px);
  dir.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

const char* kAreas = R"(name: test
map: map.yaml
areas:
  - id: a
    kind: storage
    polygon: [[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]]
    poi: [1.5, 1.5]
    endpoint: true
  - id: b
    kind: loading_dock
    polygon: [[7, 7], [9.5, 7], [9.5, 9.5], [7, 9.5]]
    poi: [8, 8]
    endpoint: true
  - id: c
    kind: human_work_area
    polygon: [[7, 0.5], [9.5, 0.5], [9.5, 3], [7, 3]]
    poi: [8, 1.5]
    endpoint: true
  - id: line
    kind: assembly_line
    polygon: [[0.5, 7], [3, 7], [3, 8], [0.5, 8]]
    poi: [1, 7.5]
    impassable: true
)";

// Writes the standard test world with `yaml_text` as world.yaml and returns the folder.
std::string world_dir(const TempDir& dir, const std::string& yaml_text, bool split = false) {
  write_map(dir, split);
  dir.write("world.yaml", yaml_text);
  return dir.path().string();
}

// kAreas with the first occurrence of `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kAreas;
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("world: the embedded facility matches the study's description") {
  const auto world = load_world(aplnav::default_world_dir());
  CHECK(world.name == "facility");
  CHECK(world.grid.width_m() == Approx(80.0));
  CHECK(world.grid.height_m() == Approx(50.0));
  std::set<AreaKind> kinds;
  int endpoints = 0;
  for (const auto& a : world.areas) {
    kinds.insert(a.kind);
    endpoints += a.endpoint;
    if (a.kind == AreaKind::kHumanBreakArea) CHECK_FALSE(a.endpoint);
  }
  CHECK(kinds.size() == aplnav::all_area_kinds().size());
  CHECK(endpoints >= 7);
  CHECK(world.tasks.size() == static_cast<std::size_t>(endpoints * (endpoints - 1)));
  CHECK(world.tasks.size() >= 30);
  // the assembly line is impassable and long, and the robots must go around its ends
  const int line = world.find_area("assembly_line");
  REQUIRE(line >= 0);
  CHECK(world.areas[line].impassable);
  CHECK_FALSE(world.traversable(aplnav::Vec2(30.0, 24.0)));
  CHECK(world.areas[line].polygon.max_corner().x() - world.areas[line].polygon.min_corner().x() > 40.0);
  // every endpoint's point of interest is reachable from every other
  const int comp = world.component_of(world.areas[world.tasks[0].from].poi);
  for (const auto& t : world.tasks) {
    CHECK(world.component_of(world.areas[t.from].poi) == comp);
    CHECK(world.component_of(world.areas[t.to].poi) == comp);
  }
}

TEST_CASE("world: the tiny world loads with six tasks") {
  const auto world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  CHECK(world.tasks.size() == 6);
  CHECK(world.component_count() == 1);
}

TEST_CASE("world: tasks default to every ordered pair of endpoints, or are given") {
  TempDir dir;
  const auto world = load_world(world_dir(dir, kAreas));
  REQUIRE(world.tasks.size() == 6);
  CHECK(world.task_name(world.tasks[0]) == "a->b");
  CHECK(world.task_name(world.tasks[5]) == "c->b");
  TempDir dir2;
  const auto given = load_world(world_dir(dir2, std::string(kAreas) + "tasks:\n  - [a, c]\n  - [c, b]\n"));
  REQUIRE(given.tasks.size() == 2);
  CHECK(given.task_name(given.tasks[1]) == "c->b");
}

TEST_CASE("world: areas have display names for participants, their ids where none is given") {
  TempDir dir;
  const auto world = load_world(world_dir(dir, edited("    kind: loading_dock", "    name: South dock\n    kind: loading_dock")));
  CHECK(world.areas[0].name.empty());
  CHECK(world.areas[0].display_name() == "a");
  CHECK(world.areas[1].id == "b");
  CHECK(world.areas[1].name == "South dock");
  CHECK(world.areas[1].display_name() == "South dock");
  CHECK(world.task_name(world.tasks[0]) == "a->b");
  CHECK(world.task_display_name(world.tasks[0]) == "a -> South dock");
  // a name of exactly the longest length, and one with letters beyond ASCII
  TempDir dir2;
  const auto longest = load_world(world_dir(dir2, edited("    kind: storage", "    name: " + std::string(60, 'x') + "\n    kind: storage")));
  CHECK(longest.areas[0].name.size() == 60);
  TempDir dir3;
  CHECK(load_world(world_dir(dir3, edited("    kind: storage", "    name: \"Lager Süd\"\n    kind: storage"))).areas[0].name ==
        "Lager Süd");
  // 60 characters of two bytes each are 60 characters, not 120
  std::string umlauts;
  for (int i = 0; i < 60; ++i) umlauts += "ü";
  TempDir dir4;
  CHECK(load_world(world_dir(dir4, edited("    kind: storage", "    name: " + umlauts + "\n    kind: storage"))).areas[0].name ==
        umlauts);
}

TEST_CASE("world: the embedded worlds name every area, and the names are their own") {
  for (const std::string& dir : {aplnav::default_world_dir(), std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny"}) {
    const auto world = load_world(dir);
    std::set<std::string> names;
    for (const auto& a : world.areas) {
      CHECK_FALSE(a.name.empty());
      CHECK(names.insert(a.name).second);
    }
  }
  const auto facility = load_world(aplnav::default_world_dir());
  const auto& dock = facility.areas[static_cast<std::size_t>(facility.find_area("dock_1"))];
  CHECK(dock.name == "Loading dock 1");
  const aplnav::Task task{facility.find_area("dock_1"), facility.find_area("storage_b")};
  CHECK(facility.task_display_name(task) == "Loading dock 1 -> Storage B");
}

TEST_CASE("world: impassable areas are not traversable, free cells are") {
  TempDir dir;
  const auto world = load_world(world_dir(dir, kAreas));
  CHECK_FALSE(world.traversable(aplnav::Vec2(1.5, 7.5)));  // assembly line
  CHECK(world.traversable(aplnav::Vec2(1.5, 6.5)));
  CHECK_FALSE(world.traversable(aplnav::Vec2(5.0, 5.0)));  // obstacle block
  CHECK_FALSE(world.traversable(aplnav::Vec2(-1.0, 5.0)));  // off the map
}

TEST_CASE("world: a bare ROS map.yaml is a world without areas") {
  TempDir dir;
  write_map(dir);
  const auto world = load_world(dir.file("map.yaml"));
  CHECK(world.areas.empty());
  CHECK(world.tasks.empty());
  CHECK(world.component_count() == 1);
  // a folder with only map.yaml works too
  CHECK(load_world(dir.path().string()).areas.empty());
}

TEST_CASE("world: a map that is a device or a folder is refused, not read until memory runs out") {
  TempDir dir;
  REQUIRE_THROWS_WITH(aplnav::parse_world("map: /dev/zero\n", dir.file("world.yaml")),
                      Catch::Contains("/dev/zero: is not a regular file"));
  std::filesystem::create_directories(dir.file("maps"));
  REQUIRE_THROWS_WITH(aplnav::parse_world("map: maps\n", dir.file("world.yaml")), Catch::Contains("is not a regular file"));
}

TEST_CASE("world: a map image that is a folder is named as one, not read as an empty image") {
  TempDir dir;
  write_map(dir);
  std::filesystem::create_directories(dir.file("pictures"));
  dir.write("map.yaml", "image: pictures\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  REQUIRE_THROWS_WITH(load_world(dir.file("map.yaml")),
                      Catch::Contains(dir.file("map.yaml") + ": image '" + dir.file("pictures") + "' is a folder"));
}

TEST_CASE("world: a field given twice in world.yaml or map.yaml is refused, not read as its first value") {
  TempDir dir;
  // the world's own fields and an area's
  REQUIRE_THROWS_WITH(load_world(world_dir(dir, std::string(kAreas) + "name: other\n")),
                      Catch::Contains("world.yaml:") && Catch::Contains("field 'name' is given twice"));
  REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("    kind: storage\n", "    kind: storage\n    kind: assembly_line\n"))),
                      Catch::Contains("field 'kind' is given twice") && Catch::Contains("first at line 5"));
  // the map's: a second resolution would have been ignored
  TempDir dir2;
  write_map(dir2);
  dir2.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                         "occupied_thresh: 0.65\nfree_thresh: 0.196\nresolution: 0.05\n");
  REQUIRE_THROWS_WITH(load_world(dir2.file("map.yaml")),
                      Catch::Contains("map.yaml:7:1: field 'resolution' is given twice (first at line 2)"));
}

TEST_CASE("world: a misspelt map.yaml field is refused naming the one meant, another tool's field is ignored with a warning") {
  TempDir dir;
  write_map(dir);
  // `mdoe: scale` would have given a trinary grid without a word
  dir.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmdoe: scale\n");
  REQUIRE_THROWS_WITH(load_world(dir.file("map.yaml")),
                      Catch::Contains("map.yaml:7:1: the map has unknown field 'mdoe'") &&
                          Catch::Contains("did you mean 'mode'"));
  dir.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nNegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  REQUIRE_THROWS_WITH(load_world(dir.file("map.yaml")), Catch::Contains("did you mean 'negate'"));
  // a field of another tool (real maps carry them) is ignored as map_server does, with a warning
  dir.write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\nsaved_by: slam_toolbox\n");
  const aplnav::World w = load_world(dir.file("map.yaml"));
  REQUIRE(w.map.warnings.size() == 1);
  CHECK_THAT(w.map.warnings[0], Catch::Contains("map.yaml:7:1: field 'saved_by'") && Catch::Contains("ignored"));
}

TEST_CASE("world: a task listed twice is refused naming both, since it would count twice in every mean") {
  TempDir dir;
  REQUIRE_THROWS_WITH(load_world(world_dir(dir, std::string(kAreas) + "tasks:\n  - [a, c]\n  - [c, b]\n  - [a, c]\n")),
                      Catch::Contains("task 3 a->c repeats task 1") && Catch::Contains("list each task once"));
  // the reverse task is another task
  CHECK(load_world(world_dir(dir, std::string(kAreas) + "tasks:\n  - [a, c]\n  - [c, a]\n")).tasks.size() == 2);
}

TEST_CASE("world: a map or image name too long for the file system is an input error (found by fuzzing)") {
  TempDir dir;
  const std::string name(300, 'm');
  REQUIRE_THROWS_WITH(aplnav::parse_world("map: " + name + "\n", dir.file("world.yaml")),
                      Catch::Contains("does not exist (File name too long)"));
  dir.write("map.yaml", "image: " + name + ".pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  REQUIRE_THROWS_WITH(aplnav::load_map(dir.file("map.yaml")), Catch::Contains("does not exist (File name too long)"));
  REQUIRE_THROWS_AS(load_world(dir.file(name)), InputError);
}

TEST_CASE("world: validation errors name the file, line and what is wrong") {
  TempDir dir;
  SECTION("missing folder or files") {
    REQUIRE_THROWS_WITH(load_world(dir.file("nowhere")), Catch::Contains("no such file or folder"));
    REQUIRE_THROWS_WITH(load_world(dir.path().string()), Catch::Contains("neither world.yaml nor map.yaml"));
    dir.write("world.yaml", "map: elsewhere.yaml\n");
    REQUIRE_THROWS_WITH(load_world(dir.path().string()), Catch::Contains("world.yaml:1:") &&
                                                            Catch::Contains("elsewhere.yaml' does not exist"));
  }
  SECTION("yaml syntax error") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, "map: map.yaml\nareas:\n  - id: [a\n")),
                        Catch::Contains("world.yaml:") && Catch::Contains("YAML syntax error"));
  }
  SECTION("polygon with fewer than 3 points") {
    const auto d = world_dir(dir, edited("[[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]]", "[[0.5, 0.5], [3, 0.5]]"));
    REQUIRE_THROWS_WITH(load_world(d), Catch::Contains("world.yaml:6:") && Catch::Contains("area 'a' polygon has 2 points"));
  }
  SECTION("self-intersecting polygon") {
    const auto d = world_dir(dir, edited("[[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]]", "[[0.5, 0.5], [3, 3], [3, 0.5], [0.5, 3]]"));
    REQUIRE_THROWS_WITH(load_world(d), Catch::Contains("area 'a' polygon is self-intersecting"));
  }
  SECTION("polygon outside the map") {
    const auto d = world_dir(dir, edited("[9.5, 9.5]", "[12, 9.5]"));
    REQUIRE_THROWS_WITH(load_world(d), Catch::Contains("area 'b' polygon point 3 (12, 9.5) lies outside the map"));
  }
  SECTION("point of interest in an obstacle") {
    // enlarge c to cover the block and put its poi there
    auto text = edited("[[7, 0.5], [9.5, 0.5], [9.5, 3], [7, 3]]", "[[3.5, 0.5], [9.5, 0.5], [9.5, 6.5], [3.5, 6.5]]");
    text.replace(text.find("[8, 1.5]"), 8, "[5, 5]");
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, text)), Catch::Contains("world.yaml:17:") &&
                                                             Catch::Contains("area 'c' point of interest (5, 5) lies in an obstacle"));
  }
  SECTION("point of interest outside its area") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("[1.5, 1.5]", "[5, 1.5]"))),
                        Catch::Contains("area 'a' point of interest (5, 1.5) lies outside its polygon"));
  }
  SECTION("area name too long, with a control character, blank or not text") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("    kind: storage", "    name: " + std::string(61, 'x') + "\n    kind: storage"))),
                        Catch::Contains("world.yaml:5:") && Catch::Contains("area 'a' name has 61 characters") &&
                            Catch::Contains("at most 60"));
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("    kind: storage", "    name: \"South\\tdock\"\n    kind: storage"))),
                        Catch::Contains("world.yaml:5:") && Catch::Contains("area 'a' name holds a control character"));
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("    kind: storage", "    name: \"   \"\n    kind: storage"))),
                        Catch::Contains("world.yaml:5:") && Catch::Contains("area 'a' name is empty"));
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("    kind: storage", "    name: [South, dock]\n    kind: storage"))),
                        Catch::Contains("world.yaml:5:") && Catch::Contains("area 'a' name must be a non-empty string"));
  }
  SECTION("unknown area kind") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("kind: storage", "kind: warehouse"))),
                        Catch::Contains("world.yaml:5:") && Catch::Contains("unknown kind 'warehouse'") &&
                            Catch::Contains("loading_dock"));
  }
  SECTION("duplicate ids") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("id: b", "id: a"))),
                        Catch::Contains("duplicate area id 'a' (first defined at line 4)"));
  }
  SECTION("tasks naming unknown or impassable areas") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, std::string(kAreas) + "tasks:\n  - [a, dock_9]\n")),
                        Catch::Contains("task 1 names unknown area 'dock_9'"));
    TempDir other;
    REQUIRE_THROWS_WITH(load_world(world_dir(other, std::string(kAreas) + "tasks:\n  - [line, a]\n")),
                        Catch::Contains("task 1 names impassable area 'line'"));
  }
  SECTION("endpoints that cannot reach each other") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, kAreas, /*split=*/true)),
                        Catch::Contains("task a->b") && Catch::Contains("cannot reach each other"));
  }
  SECTION("unknown field and contradictory flags") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("polygon:", "polgon:"))),
                        Catch::Contains("unknown field 'polgon'"));
    TempDir other;
    REQUIRE_THROWS_WITH(load_world(world_dir(other, edited("impassable: true", "impassable: true\n    endpoint: true"))),
                        Catch::Contains("area 'line' is both an endpoint and impassable"));
  }
  SECTION("point of interest inside an impassable area") {
    auto text = edited("[[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]]", "[[0.5, 0.5], [3, 0.5], [3, 8.5], [0.5, 8.5]]");
    text.replace(text.find("[1.5, 1.5]"), 10, "[1.5, 7.5]");
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, text)), Catch::Contains("area 'a' point of interest lies in impassable area 'line'"));
  }
  SECTION("non-numeric coordinates") {
    REQUIRE_THROWS_WITH(load_world(world_dir(dir, edited("[8, 8]", "[8, north]"))),
                        Catch::Contains("area 'b' poi y must be a finite number, found 'north'"));
  }
}

TEST_CASE("world: the real ROS maps load as worlds", "[shared-data]") {
  const std::string data = aplnav::test::shared_data_dir();
  if (data.empty()) {
    WARN("../shared/data is absent: skipping the real maps");
    return;
  }
  for (const char* m : {"/maps/aws_small_warehouse/map.yaml", "/maps/aws_small_warehouse_slam/map.yaml",
                        "/maps/nav2_warehouse/warehouse.yaml"}) {
    const auto world = load_world(data + m);
    CHECK(world.areas.empty());
    CHECK(world.component_count() >= 1);
    CHECK(world.free_fraction() > 0.1);
  }
}
