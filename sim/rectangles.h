// Obstacle cells of an occupancy grid merged into few axis-aligned rectangles, one MuJoCo box each:
// MuJoCo 2.2.2 pays for every static geom on every step (NOTES-measured.md), so fewer is faster.
#pragma once

#include <functional>
#include <vector>

namespace aplnav::sim {

// Cells [ix0, ix1] x [iy0, iy1], inclusive.
struct CellRect {
  int ix0 = 0, iy0 = 0, ix1 = 0, iy1 = 0;
  int cells() const { return (ix1 - ix0 + 1) * (iy1 - iy0 + 1); }
  bool operator==(const CellRect&) const = default;
};

// Covers exactly the cells where `occupied(ix, iy)` holds with disjoint rectangles: scanning rows from
// the bottom, each uncovered occupied cell starts a rectangle grown first along x as far as cells are
// occupied and uncovered, then along y while whole rows of that span are. Deterministic.
std::vector<CellRect> merge_cells(int width, int height, const std::function<bool(int, int)>& occupied);

}  // namespace aplnav::sim
