// Merging occupied cells into rectangles: exact cover, disjoint, few boxes for real maps.
#include "sim/rectangles.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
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

TEST_CASE("rectangles: cells left out of a disc's reach are touched by no disc that touches no blocked cell") {
  // random grids of 0.05 m cells, discs of 0.12 m; every free disc centre on a fine grid (a quarter
  // cell), and each free disc's cells must all be reported reachable
  std::mt19937_64 rng(7);
  const double res = 0.05, r = 0.12;
  int total_left_out = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 15), h = 20 + static_cast<int>(rng() % 15);
    std::vector<std::uint8_t> blocked(w * h);
    for (auto& c : blocked) c = (rng() % 7) == 0;
    const auto reach = disc_reachable_cells(w, h, res, blocked, r);
    int left_out = 0;
    for (int i = 0; i < w * h; ++i) {
      if (blocked[i]) REQUIRE(reach[i] == 0);
      left_out += !blocked[i] && !reach[i];
    }
    auto dist_to_cell = [&](double px, double py, int ix, int iy) {
      const double dx = std::max({ix * res - px, 0.0, px - (ix + 1) * res});
      const double dy = std::max({iy * res - py, 0.0, py - (iy + 1) * res});
      return std::hypot(dx, dy);
    };
    for (double py = -0.2; py < h * res + 0.2; py += 0.25 * res) {
      for (double px = -0.2; px < w * res + 0.2; px += 0.25 * res) {
        // a free disc: touches no blocked cell (the outside of the grid is free)
        const int x0 = std::max(0, static_cast<int>(std::floor((px - r) / res)));
        const int x1 = std::min(w - 1, static_cast<int>(std::floor((px + r) / res)));
        const int y0 = std::max(0, static_cast<int>(std::floor((py - r) / res)));
        const int y1 = std::min(h - 1, static_cast<int>(std::floor((py + r) / res)));
        bool free = true;
        for (int iy = y0; iy <= y1 && free; ++iy) {
          for (int ix = x0; ix <= x1 && free; ++ix) free = !blocked[iy * w + ix] || dist_to_cell(px, py, ix, iy) >= r;
        }
        if (!free) continue;
        for (int iy = y0; iy <= y1; ++iy) {
          for (int ix = x0; ix <= x1; ++ix) {
            if (dist_to_cell(px, py, ix, iy) < r && !reach[iy * w + ix]) FAIL("cell " << ix << "," << iy << " touched from " << px << "," << py);
          }
        }
      }
    }
    total_left_out += left_out;
  }
  CHECK(total_left_out > 0);  // 1 cell in 7 blocked leaves gaps too narrow for the disc
  // a one-cell gap between two walls three cells thick is left out; the open side of a wall is not
  const int w = 30, h = 20;
  std::vector<std::uint8_t> walls(w * h, 0);
  for (int y = 5; y < 15; ++y) {
    for (int x : {8, 9, 10, 12, 13, 14}) walls[y * w + x] = 1;
  }
  const auto reach = disc_reachable_cells(w, h, res, walls, r);
  CHECK(reach[10 * w + 11] == 0);
  CHECK(reach[10 * w + 7] == 1);
  CHECK(reach[10 * w + 15] == 1);
}

TEST_CASE("rectangles: filling what the chassis cannot touch leaves the facility as it is and a SLAM map with fewer boxes") {
  const World world = load_world(default_world_dir());
  CHECK(obstacle_rectangles(world, 0.28).size() <= obstacle_rectangles(world).size());
  const std::string map = std::string(APLNAV_SHARED_DATA_DIR) + "/maps/nav2_warehouse/warehouse.yaml";
  if (!std::filesystem::exists(map)) {
    WARN("shared data absent: " << map);
    return;
  }
  const World slam = load_world(map);
  int filled = 0;
  const auto raw = obstacle_rectangles(slam), closed = obstacle_rectangles(slam, 0.124, &filled);
  INFO(raw.size() << " boxes, " << closed.size() << " with " << filled << " cells filled");
  CHECK(filled > 0);
  CHECK(closed.size() < 0.8 * raw.size());
}
