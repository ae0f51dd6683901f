#include "deploy/nav2_masks.h"

#include "deploy/mask_import.h"

#include <filesystem>

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include "tests/deploy/deploy_test_util.h"
#include "tests/test_util.h"
#include "worlds/errors.h"
#include "worlds/image_io.h"

using namespace aplnav;
using namespace aplnav::deploy;

namespace {

// (the id stays empty: GCC 12 warns falsely (-Wrestrict) about copying a short literal into it here)
Rule zone(RuleType type, std::vector<Vec2> points, double factor = 0.5) {
  Rule r;
  r.type = type;
  r.polygon.points = std::move(points);
  r.speed_factor = factor;
  return r;
}

int count(const MaskCells& cells, int value) {
  int n = 0;
  for (const std::int8_t c : cells) n += c == value;
  return n;
}

// The cells of a mask image as Nav2's map_server reads a scale-mode PGM with free 0 and occupied 1.
MaskCells nav2_reading(const std::string& pgm) {
  const Image img = read_image(pgm);
  MaskCells cells(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const double occ = (255.0 - img.pixel(x, y)[0]) / 255.0;  // Nav2 map_io: 1 - shade
      cells[static_cast<std::size_t>(img.height - 1 - y) * img.width + x] = static_cast<std::int8_t>(std::rint(occ * 100));
    }
  }
  return cells;
}

}  // namespace

TEST_CASE("nav2 masks: a zone covers the cells whose centre lies inside or on it", "[deploy]") {
  const OccupancyGrid grid(40, 30, 0.1, Vec2(-1.0, 2.0), std::vector<std::int8_t>(1200, 0));
  // centres at -0.95, -0.85, ...: [-0.5, 0.5] x [2.5, 3.5] holds 10 x 10 of them
  const Rule square = zone(RuleType::kAvoid, {{-0.5, 2.5}, {0.5, 2.5}, {0.5, 3.5}, {-0.5, 3.5}});
  const MaskCells k = keepout_cells(grid, {&square});
  CHECK(count(k, 100) == 100);
  CHECK(k[static_cast<std::size_t>(5) * 40 + 5] == 100);    // centre (-0.45, 2.55)
  CHECK(k[static_cast<std::size_t>(4) * 40 + 5] == 0);      // centre (-0.45, 2.45)
  // a polygon through cell centres takes them (boundary included)
  const Rule edge = zone(RuleType::kAvoid, {{-0.95, 2.05}, {-0.75, 2.05}, {-0.75, 2.25}, {-0.95, 2.25}});
  CHECK(count(keepout_cells(grid, {&edge}), 100) == 9);
}

TEST_CASE("nav2 masks: overlapping speed zones keep the slowest percent", "[deploy]") {
  const OccupancyGrid grid(20, 10, 0.1, Vec2::Zero(), std::vector<std::int8_t>(200, 0));
  const Rule half = zone(RuleType::kSpeedLimit, {{0, 0}, {1.5, 0}, {1.5, 1}, {0, 1}}, 0.5);
  const Rule slow = zone(RuleType::kSpeedLimit, {{1, 0}, {2, 0}, {2, 1}, {1, 1}}, 0.3);
  const MaskCells s = speed_cells(grid, {&half, &slow});
  CHECK(count(s, 50) == 100);
  CHECK(count(s, 30) == 100);
  CHECK(count(s, 0) == 0);
  CHECK(speed_percent(0.001) == 1);
  CHECK(speed_percent(0.333) == 33);
  CHECK(speed_percent(0.999) == 100);
}

TEST_CASE("nav2 masks: every mask value 0..100 has a grey that Nav2's scale mode reads back exactly", "[deploy]") {
  for (int v = 0; v <= 100; ++v) {
    const std::uint8_t p = speed_pixel(v);
    const double occ = (255.0 - p) / 255.0;
    CHECK(static_cast<int>(std::rint((occ - 0.0) / (1.0 - 0.0) * 100.0)) == v);
  }
  CHECK(speed_pixel(0) == 255);
  CHECK(speed_pixel(100) == 0);
}

TEST_CASE("nav2 masks: the tiny world's initial specification as files that load back to its zones", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  test::TempDir dir;
  const Nav2Export e = export_nav2(s, s.constraints().initial_weights(), kDefaultEnforceThreshold,
                                   dir.file("out"), "weights initial");
  CHECK(e.masks.keepout_rules == std::vector<std::string>{"walkway_avoid"});
  CHECK(e.masks.speed_rules == std::vector<std::string>{"dock_slow"});
  CHECK(e.masks.left_out.empty());
  for (const char* f : {"keepout.yaml", "keepout.pgm", "speed.yaml", "speed.pgm", "nav2_params.yaml"}) {
    CHECK(std::filesystem::exists(dir.file(std::string("out/") + f)));
  }

  // keepout: trinary, through our own loader; walkway_avoid [7, 8] x [0.3, 2.0] holds 10 x 17 centres
  MapMetadata meta;
  const OccupancyGrid k = load_map(dir.file("out/keepout.yaml"), &meta);
  CHECK(meta.mode == MapMode::kTrinary);
  CHECK(k.width() == s.world().grid.width());
  CHECK(k.height() == s.world().grid.height());
  CHECK(k.resolution() == s.world().grid.resolution());
  CHECK(k.origin() == s.world().grid.origin());
  CHECK(k.data() == e.masks.keepout);
  // and the impassable area `line` [8.0, 8.6] x [0.2, 1.4], 6 x 12 centres
  CHECK(e.masks.impassable == std::vector<std::string>{"line"});
  CHECK(count(e.masks.keepout, 100) == 170 + 72);
  CHECK(count(e.masks.keepout, 0) == static_cast<int>(e.masks.keepout.size()) - 170 - 72);

  // speed: dock_slow [9.5, 11.5] x [0.5, 5.5] at factor 0.5 holds 20 x 50 centres of value 50
  const MapMetadata smeta = load_map_metadata(dir.file("out/speed.yaml"));
  CHECK(smeta.mode == MapMode::kScale);
  CHECK(smeta.free_thresh == 0.0);
  CHECK(smeta.occupied_thresh == 1.0);
  const MaskCells speed = nav2_reading(smeta.image_path);
  CHECK(speed == e.masks.speed);
  CHECK(load_nav2_mask(dir.file("out/speed.yaml")).data() == e.masks.speed);
  CHECK(count(speed, 50) == 1000);
  CHECK(count(speed, 0) == static_cast<int>(speed.size()) - 1000);
}

TEST_CASE("nav2 masks: the speed mask holds the factor the planner's slow edges run at, in zones of any factor", "[deploy]") {
  planner::ScenarioOptions o;
  o.world = testing::source_path("worlds/tiny");
  o.rules_path = "none";
  // at the east dock a 0.3 zone, overlapped to the north by a 0.7 zone that reaches further west
  const planner::Scenario s = planner::Scenario::load(o).with_rules(
      "rules:\n"
      "  - {id: slow, type: speed_limit, factor: 0.3, polygon: [[9.5, 0.5], [11.5, 0.5], [11.5, 3.5], [9.5, 3.5]]}\n"
      "  - {id: brisk, type: speed_limit, factor: 0.7, polygon: [[8.8, 2.5], [11.5, 2.5], [11.5, 5.5], [8.8, 5.5]]}\n",
      "zones");
  const Nav2Masks m = nav2_masks(s, enforcement(s, s.constraints().initial_weights(), kDefaultEnforceThreshold));
  REQUIRE(m.speed_rules == std::vector<std::string>{"slow", "brisk"});
  const OccupancyGrid& grid = s.world().grid;
  const planner::LatticeGraph& g = s.graph();
  const RuleSet& rules = s.rules();
  // every move whose midpoint's cell lies in exactly the zones the move touches: the cell's value is
  // the percent of v_max its slow edge runs at
  int checked_30 = 0, checked_70 = 0;
  for (int mv = 0; mv < g.num_moves(); ++mv) {
    const Vec2 a = g.position(g.edge(2 * mv).from), b = g.position(g.edge(2 * mv).to);
    int ix = 0, iy = 0;
    grid.cell_of(0.5 * (a + b), ix, iy);
    bool same = true, any = false;
    for (const Rule& r : rules.rules) {
      const bool covers = r.polygon.contains(grid.cell_center(ix, iy));
      same = same && covers == r.polygon.intersects_segment(a, b);
      any = any || covers;
    }
    if (!same || !any) continue;
    const int value = m.speed[static_cast<std::size_t>(iy) * grid.width() + ix];
    CHECK(value == speed_percent(g.edge(2 * mv + 1).speed_mps / g.options().v_max_mps));
    checked_30 += value == 30;
    checked_70 += value == 70;
  }
  CHECK(checked_30 > 0);
  CHECK(checked_70 > 0);
  // the overlap holds the slower zone's 30, as the moves touching both run their slow edges at 0.3
  CHECK(m.speed[static_cast<std::size_t>(30) * grid.width() + 105] == 30);  // centre (10.55, 3.05)
}

TEST_CASE("nav2 masks: base weights enforce nothing: only the impassable area is kept out", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  test::TempDir dir;
  const Nav2Export e = export_nav2(s, s.constraints().base_weights(), kDefaultEnforceThreshold, dir.path().string(), "base");
  CHECK(e.masks.keepout_rules.empty());
  CHECK(e.masks.speed_rules.empty());
  CHECK(e.masks.left_out.size() == 2);
  CHECK(count(load_map(dir.file("keepout.yaml")).data(), 100) == 72);  // the impassable area only
}

TEST_CASE("nav2 masks: the mask YAML carries the map's origin with its yaw", "[deploy]") {
  const OccupancyGrid grid(4, 3, 0.05, Vec2(2.0, -3.0), std::vector<std::int8_t>(12, 0));
  MapMetadata map;
  map.origin_m = Vec2(2.0, -3.0);
  map.origin_yaw_rad = 1.0;
  test::TempDir dir;
  write_keepout_mask(grid, map, MaskCells(12, 0), dir.file("k.yaml"), "test");
  const YAML::Node y = YAML::LoadFile(dir.file("k.yaml"));
  CHECK(y["image"].as<std::string>() == "k.pgm");
  CHECK(y["resolution"].as<double>() == 0.05);
  CHECK(y["origin"][0].as<double>() == 2.0);
  CHECK(y["origin"][1].as<double>() == -3.0);
  CHECK(y["origin"][2].as<double>() == 1.0);
  CHECK(y["mode"].as<std::string>() == "trinary");
}

TEST_CASE("nav2 masks: nav2_params.yaml holds both filters' servers and plugins", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  test::TempDir dir;
  export_nav2(s, s.constraints().initial_weights(), kDefaultEnforceThreshold, dir.path().string(), "initial");
  const YAML::Node y = YAML::LoadFile(dir.file("nav2_params.yaml"));
  for (const char* name : {"keepout", "speed"}) {
    const std::string n = name;
    const YAML::Node mask = y[n + "_filter_mask_server"]["ros__parameters"];
    const YAML::Node info = y[n + "_costmap_filter_info_server"]["ros__parameters"];
    REQUIRE(mask);
    REQUIRE(info);
    CHECK(std::filesystem::exists(mask["yaml_filename"].as<std::string>()));
    CHECK(mask["frame_id"].as<std::string>() == "map");
    CHECK(mask["topic_name"].as<std::string>() == info["mask_topic"].as<std::string>());
    CHECK(info["type"].as<int>() == (n == "keepout" ? 0 : 1));
    CHECK(info["base"].as<double>() == 0.0);
    CHECK(info["multiplier"].as<double>() == 1.0);
  }
  const YAML::Node g = y["global_costmap"]["global_costmap"]["ros__parameters"];
  CHECK(g["filters"].size() == 2);
  CHECK(g["keepout_filter"]["plugin"].as<std::string>() == "nav2_costmap_2d::KeepoutFilter");
  CHECK(g["speed_filter"]["plugin"].as<std::string>() == "nav2_costmap_2d::SpeedFilter");
  CHECK(g["keepout_filter"]["filter_info_topic"].as<std::string>() ==
        y["keepout_costmap_filter_info_server"]["ros__parameters"]["filter_info_topic"].as<std::string>());
  CHECK(g["speed_filter"]["filter_info_topic"].as<std::string>() ==
        y["speed_costmap_filter_info_server"]["ros__parameters"]["filter_info_topic"].as<std::string>());
  CHECK(g["speed_filter"]["speed_limit_topic"].as<std::string>() ==
        y["controller_server"]["ros__parameters"]["speed_limit_topic"].as<std::string>());
  CHECK(y["lifecycle_manager_costmap_filters"]["ros__parameters"]["node_names"].size() == 4);
}

TEST_CASE("nav2 masks: the picture colours keepout red and speed zones blue", "[deploy]") {
  const OccupancyGrid grid(3, 2, 0.1, Vec2::Zero(), {0, 100, 0, 0, 0, 0});
  const Image img = masks_picture(grid, {100, 0, 0, 0, 0, 0}, {0, 0, 50, 0, 0, 0});
  REQUIRE(img.channels == 3);
  // row 0 of the grid is the image's bottom row
  CHECK(img.pixel(0, 1)[0] == 220);  // keepout
  CHECK(img.pixel(0, 1)[1] == 40);
  CHECK(img.pixel(1, 1)[0] == 70);   // obstacle
  CHECK(img.pixel(2, 1)[2] == 235);  // speed
  CHECK(img.pixel(2, 1)[0] < 200);
  CHECK(img.pixel(0, 0)[0] == 255);  // free
}
