// Building the lattice multigraph of a world: clearance tests on the occupancy grid, 8/16-connected
// moves with a full-speed and a slow edge each, the largest strongly connected component, snapping;
// the slow edges re-timed for speed zones.
#include "planner/lattice_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "worlds/errors.h"

namespace aplnav::planner {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

// "two lattice steps (2 m)" or "the snap tolerance (1.5 m)", for the messages.
std::string snap_limit_text(const LatticeOptions& options) {
  return options.snap_tolerance_m > 0.0 ? "the snap tolerance (" + fmt(options.snap_tolerance_m) + " m)"
                                        : "two lattice steps (" + fmt(2.0 * options.spacing_m) + " m)";
}

// Blocked cells of a world with an integral image, so that "is any cell in this box blocked" is O(1).
class ClearanceMap {
 public:
  explicit ClearanceMap(const World& world) : grid_(world.grid) {
    w_ = grid_.width();
    h_ = grid_.height();
    blocked_.assign(static_cast<std::size_t>(w_) * h_, 0);
    integral_.assign(static_cast<std::size_t>(w_ + 1) * (h_ + 1), 0);
    for (int iy = 0; iy < h_; ++iy) {
      for (int ix = 0; ix < w_; ++ix) blocked_[idx(ix, iy)] = world.traversable(ix, iy) ? 0 : 1;
    }
    for (int iy = 0; iy < h_; ++iy) {
      int row = 0;
      for (int ix = 0; ix < w_; ++ix) {
        row += blocked_[idx(ix, iy)];
        integral_[iidx(ix + 1, iy + 1)] = integral_[iidx(ix + 1, iy)] + row;
      }
    }
  }

  // True if a disc of radius r [m] around p (grid coordinates: metres along the grid's axes from its
  // origin, so that the lattice does not depend on where the map lies in the map frame) lies inside the
  // map and touches no blocked cell.
  bool disc_clear(const Vec2& p, double r) const {
    const double res = grid_.resolution();
    const Vec2 lo = p.array() - r;
    const Vec2 hi = p.array() + r;
    if (lo.x() < 0.0 || lo.y() < 0.0 || hi.x() > w_ * res || hi.y() > h_ * res) return false;
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x() / res)));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo.y() / res)));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::floor(hi.x() / res)));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::floor(hi.y() / res)));
    // quick accept: nothing blocked in the bounding box
    if (box_count(x0, y0, x1, y1) == 0) return true;
    // exact test: distance from p to each blocked cell square
    const double r2 = r * r;
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        if (!blocked_[idx(ix, iy)]) continue;
        const double cx0 = ix * res, cy0 = iy * res;
        const double dx = std::max({cx0 - p.x(), 0.0, p.x() - (cx0 + res)});
        const double dy = std::max({cy0 - p.y(), 0.0, p.y() - (cy0 + res)});
        if (dx * dx + dy * dy < r2) return false;
      }
    }
    return true;
  }

  // True if the disc stays clear along the segment a-b (grid coordinates), sampled every half cell.
  bool segment_clear(const Vec2& a, const Vec2& b, double r) const {
    const double step = 0.5 * grid_.resolution();
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int i = 0; i <= n; ++i) {
      if (!disc_clear(a + (b - a) * (static_cast<double>(i) / n), r)) return false;
    }
    return true;
  }

 private:
  std::size_t idx(int ix, int iy) const { return static_cast<std::size_t>(iy) * w_ + ix; }
  std::size_t iidx(int ix, int iy) const { return static_cast<std::size_t>(iy) * (w_ + 1) + ix; }
  int box_count(int x0, int y0, int x1, int y1) const {
    return integral_[iidx(x1 + 1, y1 + 1)] - integral_[iidx(x0, y1 + 1)] - integral_[iidx(x1 + 1, y0)] +
           integral_[iidx(x0, y0)];
  }

  const OccupancyGrid& grid_;
  int w_ = 0, h_ = 0;
  std::vector<std::uint8_t> blocked_;
  std::vector<int> integral_;
};

struct Offset {
  int dx, dy;
};

// Lattice moves sorted by heading, counter-clockwise from +x.
std::vector<Offset> lattice_moves(int connectivity) {
  std::vector<Offset> moves = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  if (connectivity == 16) {
    for (const Offset o : std::vector<Offset>{{2, 1}, {1, 2}, {-1, 2}, {-2, 1}, {-2, -1}, {-1, -2}, {1, -2}, {2, -1}}) {
      moves.push_back(o);
    }
  }
  auto angle = [](const Offset& o) {
    const double a = std::atan2(static_cast<double>(o.dy), static_cast<double>(o.dx));
    return a < 0 ? a + 2 * M_PI : a;
  };
  std::sort(moves.begin(), moves.end(), [&](const Offset& a, const Offset& b) { return angle(a) < angle(b); });
  return moves;
}

// Fills move offsets and targets, totals, from edges already in CSR move order.
void index_edges(std::vector<Edge>& edges, int num_vertices, std::vector<int>& move_offset,
                 std::vector<int>& move_target, std::vector<double>& edge_time, double& total, double& min_time) {
  edge_time.resize(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) edge_time[e] = edges[e].time_s;
  move_offset.assign(static_cast<std::size_t>(num_vertices) + 1, 0);
  move_target.resize(edges.size() / 2);
  total = 0.0;
  min_time = edges.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < edges.size() / 2; ++m) {
    ++move_offset[static_cast<std::size_t>(edges[2 * m].from) + 1];
    move_target[m] = edges[2 * m].to;
  }
  for (int v = 0; v < num_vertices; ++v) move_offset[v + 1] += move_offset[v];
  for (const Edge& e : edges) {
    total += e.time_s;
    min_time = std::min(min_time, e.time_s);
  }
}

}  // namespace

double snap_limit_m(const LatticeOptions& options) {
  return options.snap_tolerance_m > 0.0 ? options.snap_tolerance_m : 2.0 * options.spacing_m;
}

int LatticeGraph::find_area(const std::string& id) const {
  for (std::size_t i = 0; i < area_ids_.size(); ++i) {
    if (area_ids_[i] == id) return static_cast<int>(i);
  }
  return -1;
}

int LatticeGraph::nearest_vertex(const Vec2& p) const {
  // distances within 1 nm count as a tie (to the lower id), so that a point midway between two vertices
  // snaps to the same one in any map frame, whatever the rounding of its coordinates
  constexpr double kTieM = 1e-9;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int v = 0; v < num_vertices(); ++v) {
    const double d = (positions_[static_cast<std::size_t>(v)] - p).norm();
    if (d < best_d - kTieM) {
      best_d = d;
      best = v;
    }
  }
  return best;
}

std::size_t LatticeGraph::memory_bytes() const {
  std::size_t bytes = sizeof(*this);
  bytes += positions_.capacity() * sizeof(Vec2) + edges_.capacity() * sizeof(Edge) + edge_time_.capacity() * sizeof(double);
  bytes += (move_offset_.capacity() + move_target_.capacity() + area_vertex_.capacity()) * sizeof(int);
  bytes += tasks_.capacity() * sizeof(GraphTask);
  for (const auto& s : area_ids_) bytes += sizeof(s) + s.capacity();
  return bytes;
}

LatticeGraph build_lattice_graph(const World& world, const LatticeOptions& options) {
  // options
  if (!(options.spacing_m > 0.0) || !std::isfinite(options.spacing_m)) {
    throw InputError("lattice spacing " + fmt(options.spacing_m) + " m is invalid; give a positive step, e.g. 1.0");
  }
  if (!(options.robot_radius_m >= 0.0) || !std::isfinite(options.robot_radius_m)) {
    throw InputError("robot radius " + fmt(options.robot_radius_m) + " m is invalid; give a radius >= 0, e.g. 0.3");
  }
  if (!(options.v_max_mps > 0.0) || !std::isfinite(options.v_max_mps)) {
    throw InputError("maximum speed " + fmt(options.v_max_mps) + " m/s is invalid; give a positive speed, e.g. 1.0");
  }
  // edge times are length / speed: far above any ground robot they underflow next to the edge weights
  if (options.v_max_mps > kMaxSpeedMps) {
    throw InputError("maximum speed " + fmt(options.v_max_mps) + " m/s is above " + fmt(kMaxSpeedMps) +
                     " m/s; the speed is in metres per second (e.g. 1.0)");
  }
  if (options.connectivity != 8 && options.connectivity != 16) {
    throw InputError("lattice connectivity " + std::to_string(options.connectivity) + " is invalid; use 8 or 16");
  }
  if (!(options.snap_tolerance_m >= 0.0)) {
    throw InputError("snap tolerance " + fmt(options.snap_tolerance_m) +
                     " m is invalid; give a distance >= 0 m (0: two lattice steps)");
  }
  const OccupancyGrid& grid = world.grid;
  const double s = options.spacing_m;
  // the size first, in doubles: a tiny spacing on a large map must be refused, not overflow or exhaust
  // memory (the build holds about 20 bytes per lattice point and move)
  const double nx_d = std::floor(grid.width_m() / s + 1e-9), ny_d = std::floor(grid.height_m() / s + 1e-9);
  if (nx_d * ny_d > static_cast<double>(kMaxLatticePoints)) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "lattice spacing %g m on the %g x %g m map of world '%s' gives %.0f x %.0f = %.3g lattice points "
                  "(up to %.3g edges), more than the %lld a graph may have; use --lattice %.2g or more",
                  s, grid.width_m(), grid.height_m(), world.name.c_str(), nx_d, ny_d, nx_d * ny_d,
                  nx_d * ny_d * 2.0 * options.connectivity, static_cast<long long>(kMaxLatticePoints),
                  std::sqrt(grid.width_m() * grid.height_m() / static_cast<double>(kMaxLatticePoints)) * 1.01);
    throw InputError(buf);
  }
  const int nx = static_cast<int>(nx_d);
  const int ny = static_cast<int>(ny_d);
  if (nx <= 0 || ny <= 0) {
    throw InputError("lattice spacing " + fmt(s) + " m exceeds the map (" + fmt(grid.width_m()) + " x " +
                     fmt(grid.height_m()) + " m) of world '" + world.name + "'; use a smaller --lattice");
  }
  const ClearanceMap clearance(world);
  std::vector<const Polygon*> impassable;
  for (const Area& a : world.areas) {
    if (a.impassable) impassable.push_back(&a.polygon);
  }
  // lattice points in grid coordinates (clearance is tested there) and in the map frame (the graph's
  // positions, and the impassable areas' frame)
  const MapRect rect = grid.rect();
  auto grid_point = [&](int ix, int iy) { return Vec2((ix + 0.5) * s, (iy + 0.5) * s); };
  auto lattice_point = [&](int ix, int iy) { return rect.to_map(grid_point(ix, iy)); };

  // lattice points with clearance
  const std::size_t n_lattice = static_cast<std::size_t>(nx) * ny;
  std::vector<std::uint8_t> free(n_lattice, 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Vec2 p = lattice_point(ix, iy);
      bool ok = clearance.disc_clear(grid_point(ix, iy), options.robot_radius_m);
      for (const Polygon* poly : impassable) ok = ok && !poly->contains(p);
      free[static_cast<std::size_t>(iy) * nx + ix] = ok;
    }
  }

  // moves whose segment keeps clearance; tested once per unordered pair
  const std::vector<Offset> offsets = lattice_moves(options.connectivity);
  const int n_off = static_cast<int>(offsets.size());
  auto reverse_of = [&](int k) {
    for (int j = 0; j < n_off; ++j) {
      if (offsets[j].dx == -offsets[k].dx && offsets[j].dy == -offsets[k].dy) return j;
    }
    return -1;
  };
  std::vector<int> reverse(n_off);
  for (int k = 0; k < n_off; ++k) reverse[k] = reverse_of(k);
  std::vector<std::uint8_t> move_ok(n_lattice * n_off, 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t a = static_cast<std::size_t>(iy) * nx + ix;
      if (!free[a]) continue;
      for (int k = 0; k < n_off; ++k) {
        const int jx = ix + offsets[k].dx, jy = iy + offsets[k].dy;
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::size_t b = static_cast<std::size_t>(jy) * nx + jx;
        if (!free[b] || b < a) continue;  // the pair was decided from b
        const Vec2 pa = lattice_point(ix, iy), pb = lattice_point(jx, jy);
        bool ok = clearance.segment_clear(grid_point(ix, iy), grid_point(jx, jy), options.robot_radius_m);
        for (const Polygon* poly : impassable) ok = ok && !poly->intersects_segment(pa, pb);
        if (ok) {
          move_ok[a * n_off + k] = 1;
          move_ok[b * n_off + reverse[k]] = 1;
        }
      }
    }
  }

  // largest connected component (moves are symmetric, so it is strongly connected)
  std::vector<int> label(n_lattice, -1);
  std::vector<int> sizes;
  std::vector<std::size_t> queue;
  for (std::size_t start = 0; start < n_lattice; ++start) {
    if (!free[start] || label[start] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    queue.assign(1, start);
    label[start] = id;
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const std::size_t a = queue[qi];
      ++sizes[static_cast<std::size_t>(id)];
      const int ix = static_cast<int>(a % nx), iy = static_cast<int>(a / nx);
      for (int k = 0; k < n_off; ++k) {
        if (!move_ok[a * n_off + k]) continue;
        const std::size_t b = static_cast<std::size_t>(iy + offsets[k].dy) * nx + (ix + offsets[k].dx);
        if (label[b] < 0) {
          label[b] = id;
          queue.push_back(b);
        }
      }
    }
  }
  if (sizes.empty()) {
    throw InputError("world '" + world.name + "' has no lattice point with " + fmt(options.robot_radius_m) +
                     " m clearance at spacing " + fmt(s) + " m; use a smaller --lattice or robot radius");
  }
  const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());

  // number the kept vertices row-major and emit the edges in CSR move order
  LatticeGraph g;
  g.options_ = options;
  g.map_rect_ = rect;
  g.map_min_ = rect.bounds_min();
  g.map_max_ = rect.bounds_max();
  std::vector<int> vertex_of(n_lattice, -1);
  for (std::size_t a = 0; a < n_lattice; ++a) {
    if (label[a] != keep) continue;
    vertex_of[a] = static_cast<int>(g.positions_.size());
    g.positions_.push_back(lattice_point(static_cast<int>(a % nx), static_cast<int>(a / nx)));
  }
  const double v_full = options.v_max_mps, v_slow = kSlowFactor * options.v_max_mps;
  for (std::size_t a = 0; a < n_lattice; ++a) {
    if (vertex_of[a] < 0) continue;
    const int ix = static_cast<int>(a % nx), iy = static_cast<int>(a / nx);
    for (int k = 0; k < n_off; ++k) {
      if (!move_ok[a * n_off + k]) continue;
      const std::size_t b = static_cast<std::size_t>(iy + offsets[k].dy) * nx + (ix + offsets[k].dx);
      const double len = s * std::hypot(offsets[k].dx, offsets[k].dy);
      g.edges_.push_back({vertex_of[a], vertex_of[b], len, v_full, len / v_full, Speed::kFull});
      g.edges_.push_back({vertex_of[a], vertex_of[b], len, v_slow, len / v_slow, Speed::kSlow});
    }
  }
  index_edges(g.edges_, g.num_vertices(), g.move_offset_, g.move_target_, g.edge_time_, g.total_time_s_, g.min_time_s_);
  int free_total = 0;
  for (const int sz : sizes) free_total += sz;
  g.dropped_vertices_ = free_total - sizes[static_cast<std::size_t>(keep)];
  if (g.dropped_vertices_ > 0) {
    g.warnings_.push_back("lattice graph keeps its largest strongly connected component (" +
                          std::to_string(g.num_vertices()) + " vertices) and drops " +
                          std::to_string(g.dropped_vertices_) + " vertices in " + std::to_string(sizes.size() - 1) +
                          " smaller part" + (sizes.size() == 2 ? "" : "s"));
  }

  // snap the areas' points of interest
  const double snap_limit = snap_limit_m(options) + 1e-9;
  for (const Area& area : world.areas) {
    g.area_ids_.push_back(area.id);
    const int v = g.nearest_vertex(area.poi);
    const bool close = v >= 0 && (g.position(v) - area.poi).norm() <= snap_limit;
    if (!close && area.endpoint) {
      throw InputError("world '" + world.name + "': the point of interest (" + fmt(area.poi.x()) + ", " +
                       fmt(area.poi.y()) + ") of endpoint area '" + area.id + "' lies farther than " + snap_limit_text(options) +
                       " from every graph vertex with " + fmt(options.robot_radius_m) +
                       " m clearance; move it into open space, use a finer --lattice or raise --snap-tolerance "
                       "(aplnav world check with the same flags names every such area and the coarsest lattice "
                       "that works)");
    }
    g.area_vertex_.push_back(close && !area.impassable ? v : -1);
  }
  for (const Task& task : world.tasks) {
    GraphTask t;
    t.name = world.task_name(task);
    t.from_area = task.from;
    t.to_area = task.to;
    t.source = g.area_vertex_[static_cast<std::size_t>(task.from)];
    t.target = g.area_vertex_[static_cast<std::size_t>(task.to)];
    APLNAV_DEMAND(t.source >= 0 && t.target >= 0);
    g.tasks_.push_back(std::move(t));
  }
  return g;
}

LatticeGraph make_graph(std::vector<Vec2> positions, const std::vector<Edge>& edges) {
  const int n = static_cast<int>(positions.size());
  // pair the edges by (from, to)
  std::map<std::pair<int, int>, std::pair<int, int>> pairs;  // -> (full index, slow index)
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const Edge& e = edges[i];
    if (e.from < 0 || e.to < 0 || e.from >= n || e.to >= n || e.from == e.to) {
      APLNAV_FAIL("make_graph: edge " + std::to_string(i) + " names a missing vertex or a loop");
    }
    if (!(e.time_s > 0.0)) APLNAV_FAIL("make_graph: edge " + std::to_string(i) + " has time <= 0");
    auto [it, inserted] = pairs.try_emplace({e.from, e.to}, -1, -1);
    int& slot = e.speed == Speed::kFull ? it->second.first : it->second.second;
    if (slot >= 0) {
      APLNAV_FAIL("make_graph: two edges of the same speed between " + std::to_string(e.from) +
                                  " and " + std::to_string(e.to));
    }
    slot = static_cast<int>(i);
  }
  LatticeGraph g;
  g.positions_ = std::move(positions);
  for (const auto& [key, idx] : pairs) {
    if (idx.first < 0 || idx.second < 0) {
      APLNAV_FAIL("make_graph: the move " + std::to_string(key.first) + "->" +
                                  std::to_string(key.second) + " needs one full-speed and one slow edge");
    }
    g.edges_.push_back(edges[static_cast<std::size_t>(idx.first)]);
    g.edges_.push_back(edges[static_cast<std::size_t>(idx.second)]);
  }
  if (!g.positions_.empty()) {
    g.map_min_ = g.map_max_ = g.positions_.front();
    for (const Vec2& p : g.positions_) {
      g.map_min_ = g.map_min_.cwiseMin(p);
      g.map_max_ = g.map_max_.cwiseMax(p);
    }
    g.map_rect_ = MapRect{g.map_min_, 0.0, g.map_max_ - g.map_min_};
  }
  index_edges(g.edges_, n, g.move_offset_, g.move_target_, g.edge_time_, g.total_time_s_, g.min_time_s_);
  return g;
}

LatticeGraph with_slow_factors(const LatticeGraph& graph, std::span<const double> factors) {
  if (factors.size() != static_cast<std::size_t>(graph.num_moves())) {
    APLNAV_FAIL("with_slow_factors: " + std::to_string(factors.size()) + " factors for " +
                std::to_string(graph.num_moves()) + " moves");
  }
  LatticeGraph g = graph;
  const double v_max = graph.options_.v_max_mps;
  for (std::size_t m = 0; m < factors.size(); ++m) {
    const double f = factors[m];
    if (!(f > 0.0 && f <= 1.0)) {
      APLNAV_FAIL("with_slow_factors: factor " + std::to_string(f) + " of move " + std::to_string(m) + " is not in (0, 1]");
    }
    // the same expressions as build_lattice_graph, so that kSlowFactor gives the identical edge
    Edge& slow = g.edges_[2 * m + 1];
    slow.speed_mps = f * v_max;
    slow.time_s = slow.length_m / slow.speed_mps;
  }
  index_edges(g.edges_, g.num_vertices(), g.move_offset_, g.move_target_, g.edge_time_, g.total_time_s_, g.min_time_s_);
  return g;
}

bool segment_clear(const World& world, const Vec2& a, const Vec2& b, double radius_m) {
  const ClearanceMap clearance(world);
  const MapRect rect = world.grid.rect();
  return clearance.segment_clear(rect.to_grid(a), rect.to_grid(b), radius_m);
}

int resolve_endpoint(const LatticeGraph& graph, const std::string& spec, const std::string& flag,
                     const std::string& world_name) {
  // a point x,y: the nearest vertex, if it is near
  if (const auto comma = spec.find(','); comma != std::string::npos) {
    Vec2 p;
    try {
      p = Vec2(std::stod(spec.substr(0, comma)), std::stod(spec.substr(comma + 1)));
    } catch (const std::exception&) {
      throw InputError(flag + " " + spec + ": expected an area id or a point x,y in metres");
    }
    const int v = graph.nearest_vertex(p);
    if (v < 0 || (graph.position(v) - p).norm() > snap_limit_m(graph.options()) + 1e-9) {
      throw InputError(flag + " " + spec + ": the point lies farther than " + snap_limit_text(graph.options()) +
                       " from every graph vertex (in an obstacle or outside the map)");
    }
    return v;
  }
  // an area id: its snapped point of interest
  const int a = graph.find_area(spec);
  if (a < 0) {
    std::string ids;
    for (const auto& id : graph.area_ids()) ids += (ids.empty() ? "" : ", ") + id;
    throw InputError(flag + " " + spec + ": world '" + world_name + "' has no area '" + spec + "'; areas: " + ids +
                     " (or give a point x,y)");
  }
  const int v = graph.area_vertex(a);
  if (v < 0) {
    throw InputError(flag + " " + spec + ": the point of interest of area '" + spec + "' has no graph vertex within " +
                     snap_limit_text(graph.options()) + " (impassable or blocked area)");
  }
  return v;
}

}  // namespace aplnav::planner
