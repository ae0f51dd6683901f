// Greedy rectangle cover of occupied cells.
#include "sim/rectangles.h"

#include <cstdint>

namespace aplnav::sim {

std::vector<CellRect> merge_cells(int width, int height, const std::function<bool(int, int)>& occupied) {
  // occupancy snapshot, so the predicate runs once per cell
  std::vector<std::uint8_t> todo(static_cast<std::size_t>(width) * height, 0);
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) todo[static_cast<std::size_t>(iy) * width + ix] = occupied(ix, iy) ? 1 : 0;
  }
  auto open = [&](int ix, int iy) { return todo[static_cast<std::size_t>(iy) * width + ix] != 0; };

  std::vector<CellRect> rects;
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) {
      if (!open(ix, iy)) continue;
      // grow along x, then along y while the whole span is open
      CellRect r{ix, iy, ix, iy};
      while (r.ix1 + 1 < width && open(r.ix1 + 1, iy)) ++r.ix1;
      for (;;) {
        if (r.iy1 + 1 >= height) break;
        bool full = true;
        for (int x = r.ix0; x <= r.ix1 && full; ++x) full = open(x, r.iy1 + 1);
        if (!full) break;
        ++r.iy1;
      }
      // mark covered
      for (int y = r.iy0; y <= r.iy1; ++y) {
        for (int x = r.ix0; x <= r.ix1; ++x) todo[static_cast<std::size_t>(y) * width + x] = 0;
      }
      rects.push_back(r);
    }
  }
  return rects;
}

}  // namespace aplnav::sim
