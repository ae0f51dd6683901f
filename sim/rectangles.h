// Obstacle cells of an occupancy grid merged into few axis-aligned rectangles, one MuJoCo box each:
// MuJoCo 2.2.2 pays for every static geom on every step (NOTES-measured.md), so fewer is faster. Before
// merging, the free cells that no disc of the robot's radius can touch without touching an obstacle
// (crevices, the gaps between speckle and walls, the ragged edges of scanned walls) may be added to
// the obstacles: that changes no place where the robot's chassis fits, and leaves far fewer boxes.
#pragma once

#include <cstdint>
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
// occupied and uncovered, then along y while whole rows of that span are, or first along y and then
// along x, whichever covers more cells (ties: x first). Deterministic.
std::vector<CellRect> merge_cells(int width, int height, const std::function<bool(int, int)>& occupied);

// The cells (row-major, 1 = can be touched) that a disc of `radius_m` can touch while it touches no
// blocked cell, on a grid of `width` x `height` cells of `resolution_m` [m] whose outside is free.
// Conservative: a cell is left out only when no such disc, wherever it lies, touches it (computed on
// cell centres with two exact Euclidean distance transforms, giving away 1.5 cells of slack), so the
// blocked cells plus the cells left out are the blocked cells closed by the disc, or less. Every
// blocked cell is left out.
// @pre blocked.size() == width * height, resolution_m > 0, radius_m >= 0.
std::vector<std::uint8_t> disc_reachable_cells(int width, int height, double resolution_m,
                                               const std::vector<std::uint8_t>& blocked, double radius_m);

}  // namespace aplnav::sim
