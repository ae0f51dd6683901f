// Merging occupied cells into rectangles: exact cover, disjoint, few boxes for real maps.
#include "sim/rectangles.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <random>

#include "sim/scene_builder.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::sim;

namespace {
// every occupied cell covered exactly once, no free cell covered
void check_exact_cover(int w, int h, const std::vector<std::uint8_t>& occ, const std::vector<CellRect>& rects) {
  std::vector<int> count(occ.size(), 0);
  for (const auto& r : rects) {
    for (int y = r.iy0; y <= r.iy1; ++y) {
      for (int x = r.ix0; x <= r.ix1; ++x) ++count[y * w + x];
    }
  }
  for (int i = 0; i < w * h; ++i) REQUIRE(count[i] == (occ[i] ? 1 : 0));
}
}  // namespace

TEST_CASE("rectangles: a solid block and an L shape merge into one and two rectangles") {
  // 6 x 4 grid: block x 1..3, y 1..2
  std::vector<std::uint8_t> occ(24, 0);
  for (int y = 1; y <= 2; ++y) {
    for (int x = 1; x <= 3; ++x) occ[y * 6 + x] = 1;
  }
  auto rects = merge_cells(6, 4, [&](int x, int y) { return occ[y * 6 + x] != 0; });
  REQUIRE(rects.size() == 1);
  CHECK(rects[0] == CellRect{1, 1, 3, 2});
  // add a column at x 5 rows 0..3: an L is not one rectangle
  for (int y = 0; y < 4; ++y) occ[y * 6 + 5] = 1;
  rects = merge_cells(6, 4, [&](int x, int y) { return occ[y * 6 + x] != 0; });
  CHECK(rects.size() == 2);
  check_exact_cover(6, 4, occ, rects);
}

TEST_CASE("rectangles: random grids are covered exactly by disjoint rectangles") {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 30), h = 5 + static_cast<int>(rng() % 30);
    std::vector<std::uint8_t> occ(w * h);
    for (auto& c : occ) c = (rng() % 3) == 0;
    const auto rects = merge_cells(w, h, [&](int x, int y) { return occ[y * w + x] != 0; });
    check_exact_cover(w, h, occ, rects);
  }
}

TEST_CASE("rectangles: the facility's obstacles become at most about 2000 boxes (here: 49)") {
  const World world = load_world(default_world_dir());
  const auto rects = obstacle_rectangles(world);
  CHECK(rects.size() <= 2000);
  CHECK(rects.size() == 49);
  int cells = 0;
  for (const auto& r : rects) cells += r.cells();
  int obstacles = 0;
  for (int y = 0; y < world.grid.height(); ++y) {
    for (int x = 0; x < world.grid.width(); ++x) obstacles += world.obstacle(x, y);
  }
  CHECK(cells == obstacles);
}

TEST_CASE("rectangles: a real SLAM map stays within the geom budget") {
  const std::string map = std::string(APLNAV_SHARED_DATA_DIR) + "/maps/aws_small_warehouse/map.yaml";
  if (!std::filesystem::exists(map)) {
    WARN("shared data absent: " << map);
    return;
  }
  const World world = load_world(map);
  const auto rects = obstacle_rectangles(world);
  INFO(rects.size() << " rectangles");
  CHECK(rects.size() <= 2000);
}
