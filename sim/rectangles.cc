// Greedy rectangle cover of occupied cells.
#include "sim/rectangles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "worlds/errors.h"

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
      // grow along x, then along y while the whole span is open; and the other way round (up, then
      // right while the whole column is open): the larger of the two
      CellRect r{ix, iy, ix, iy};
      while (r.ix1 + 1 < width && open(r.ix1 + 1, iy)) ++r.ix1;
      for (;;) {
        if (r.iy1 + 1 >= height) break;
        bool full = true;
        for (int x = r.ix0; x <= r.ix1 && full; ++x) full = open(x, r.iy1 + 1);
        if (!full) break;
        ++r.iy1;
      }
      CellRect c{ix, iy, ix, iy};
      while (c.iy1 + 1 < height && open(ix, c.iy1 + 1)) ++c.iy1;
      for (;;) {
        if (c.ix1 + 1 >= width) break;
        bool full = true;
        for (int y = c.iy0; y <= c.iy1 && full; ++y) full = open(c.ix1 + 1, y);
        if (!full) break;
        ++c.ix1;
      }
      if (c.cells() > r.cells()) r = c;
      // mark covered
      for (int y = r.iy0; y <= r.iy1; ++y) {
        for (int x = r.ix0; x <= r.ix1; ++x) todo[static_cast<std::size_t>(y) * width + x] = 0;
      }
      rects.push_back(r);
    }
  }
  return rects;
}

namespace {

// squared distance transform of one line (Felzenszwalb and Huttenlocher): d[i] = min_j (i - j)^2 + f[j]
void distance_1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == inf) continue;
    if (f[v[k]] == inf) {  // only infinite parabolas so far: this one replaces them
      v[k] = q;
      continue;
    }
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (k > 0 && s <= z[k]) {
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = double(q - v[k]);
    d[q] = f[v[k]] == inf ? inf : dq * dq + f[v[k]];
  }
}

// squared distance [cells^2] from each cell centre to the nearest source cell centre
std::vector<double> squared_distance(int w, int h, const std::vector<std::uint8_t>& source) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> grid(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = source[i] ? 0.0 : inf;
  const int n = std::max(w, h);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  // columns, then rows
  f.resize(h), d.resize(h);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = grid[static_cast<std::size_t>(y) * w + x];
    distance_1d(f, d, v, z);
    for (int y = 0; y < h; ++y) grid[static_cast<std::size_t>(y) * w + x] = d[y];
  }
  f.resize(w), d.resize(w);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) f[x] = grid[static_cast<std::size_t>(y) * w + x];
    distance_1d(f, d, v, z);
    for (int x = 0; x < w; ++x) grid[static_cast<std::size_t>(y) * w + x] = d[x];
  }
  return grid;
}

}  // namespace

std::vector<std::uint8_t> disc_reachable_cells(int width, int height, double resolution_m,
                                               const std::vector<std::uint8_t>& blocked, double radius_m) {
  APLNAV_DEMAND(blocked.size() == static_cast<std::size_t>(width) * height);
  APLNAV_DEMAND(resolution_m > 0 && radius_m >= 0);
  // radii in cells: a free disc's centre lies within half a diagonal of a cell centre that keeps
  // r - diag/2 from every blocked centre; the cells it touches lie within r + diag of that centre
  const double r = radius_m / resolution_m, half_diag = std::sqrt(0.5);
  const double keep = r - half_diag, touch = r + 2 * half_diag;
  // the grid padded with free cells, as far as a disc outside the map could reach in
  const int pad = static_cast<int>(std::ceil(touch)) + 2;
  const int w = width + 2 * pad, h = height + 2 * pad;
  std::vector<std::uint8_t> wall(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) wall[static_cast<std::size_t>(y + pad) * w + x + pad] = blocked[static_cast<std::size_t>(y) * width + x];
  }
  // centres a free disc may lie near, then the cells such discs can touch
  const std::vector<double> to_wall = squared_distance(w, h, wall);
  std::vector<std::uint8_t> centre(wall.size(), 0);
  for (std::size_t i = 0; i < wall.size(); ++i) centre[i] = !wall[i] && (keep <= 0 || to_wall[i] >= keep * keep);
  const std::vector<double> to_centre = squared_distance(w, h, centre);
  std::vector<std::uint8_t> out(blocked.size(), 0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y + pad) * w + x + pad;
      out[static_cast<std::size_t>(y) * width + x] = !wall[i] && to_centre[i] <= touch * touch;
    }
  }
  return out;
}

}  // namespace aplnav::sim
