// Overlay shapes as mjvGeoms: bands are thin boxes, discs thin cylinders, polygon fills strips of boxes.
#include "render/overlay.h"

#include <algorithm>
#include <cmath>

namespace aplnav::render {
namespace {

constexpr double kEps = 1e-9;

// the 2D cross product
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// points with repeated and collinear interior points removed
std::vector<Vec2> simplify(const std::vector<Vec2>& points, bool closed) {
  std::vector<Vec2> unique;
  for (const Vec2& p : points) {
    if (unique.empty() || (p - unique.back()).norm() > kEps) unique.push_back(p);
  }
  if (closed && unique.size() > 1 && (unique.front() - unique.back()).norm() <= kEps) unique.pop_back();
  if (unique.size() < 3) return unique;

  // drop a point when it lies on the straight line from its predecessor to its successor, heading on
  std::vector<Vec2> out;
  const std::size_t n = unique.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool interior = closed || (i > 0 && i + 1 < n);
    if (interior) {
      const Vec2& prev = out.empty() ? unique[(i + n - 1) % n] : out.back();
      const Vec2& next = unique[(i + 1) % n];
      const Vec2 d1 = unique[i] - prev;
      const Vec2 d2 = next - unique[i];
      if (std::abs(cross(d1, d2)) <= 1e-9 * d1.norm() * d2.norm() && d1.dot(d2) > 0) continue;
    }
    out.push_back(unique[i]);
  }
  return out;
}

}  // namespace

void Overlay::add(int type, const Eigen::Vector3d& size, const Eigen::Vector3d& pos, double yaw, const Rgba& color) {
  // rotation about +z, row-major as mjvGeom stores it
  const double c = std::cos(yaw), s = std::sin(yaw);
  const mjtNum mat[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
  const mjtNum sz[3] = {size.x(), size.y(), size.z()};
  const mjtNum ps[3] = {pos.x(), pos.y(), pos.z()};
  const float rgba[4] = {color.r, color.g, color.b, color.a};
  mjvGeom g;
  mjv_initGeom(&g, type, sz, ps, mat, rgba);
  g.category = mjCAT_DECOR;
  g.objtype = mjOBJ_UNKNOWN;
  g.objid = -1;
  g.specular = 0.0f;
  g.shininess = 0.0f;
  g.reflectance = 0.0f;
  geoms_.push_back(g);
}

void Overlay::segment(const Vec2& a, const Vec2& b, double width, const Rgba& color, double z) {
  const Vec2 d = b - a;
  const double length = d.norm();
  if (length <= kEps) return;
  const Vec2 mid = 0.5 * (a + b);
  add(mjGEOM_BOX, Eigen::Vector3d(0.5 * length, 0.5 * width, 0.5 * kSlab), Eigen::Vector3d(mid.x(), mid.y(), z - 0.5 * kSlab),
      std::atan2(d.y(), d.x()), color);
}

void Overlay::polyline(const std::vector<Vec2>& points, double width, const Rgba& color, double z, bool closed) {
  const std::vector<Vec2> p = simplify(points, closed);
  if (p.empty()) return;
  if (p.size() == 1) {
    disc(p[0], 0.5 * width, color, z);
    return;
  }
  const std::size_t segments = closed && p.size() > 2 ? p.size() : p.size() - 1;
  for (std::size_t i = 0; i < segments; ++i) segment(p[i], p[(i + 1) % p.size()], width, color, z);
  // round joins and ends
  for (const Vec2& q : p) disc(q, 0.5 * width, color, z);
}

std::vector<Strip> polygon_strips(const Polygon& polygon, double resolution) {
  std::vector<Strip> out;
  const auto& pts = polygon.points;
  const std::size_t n = pts.size();
  if (n < 3 || !(resolution > 0)) return out;

  // slabs between consecutive vertex heights: inside one, the crossing edges do not change
  std::vector<double> ys;
  for (const Vec2& p : pts) ys.push_back(p.y());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end(), [](double a, double b) { return std::abs(a - b) <= kEps; }), ys.end());

  std::vector<Strip> open;  // strips of the previous band, extended while the next band matches them
  auto flush = [&] {
    out.insert(out.end(), open.begin(), open.end());
    open.clear();
  };
  for (std::size_t s = 0; s + 1 < ys.size(); ++s) {
    const double ya = ys[s], yb = ys[s + 1];
    // the edges spanning this slab, and whether all of them are vertical
    std::vector<std::pair<Vec2, Vec2>> edges;
    bool all_vertical = true;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& p = pts[i];
      const Vec2& q = pts[(i + 1) % n];
      if (std::min(p.y(), q.y()) <= ya + kEps && std::max(p.y(), q.y()) >= yb - kEps && std::abs(p.y() - q.y()) > kEps) {
        edges.emplace_back(p, q);
        all_vertical = all_vertical && std::abs(p.x() - q.x()) <= kEps;
      }
    }
    if (edges.size() < 2) continue;

    // one band per slab for vertical edges, bands no taller than the resolution otherwise
    const int bands = all_vertical ? 1 : std::max(1, static_cast<int>(std::ceil((yb - ya) / resolution - 1e-9)));
    for (int k = 0; k < bands; ++k) {
      const double y0 = ya + (yb - ya) * k / bands;
      const double y1 = ya + (yb - ya) * (k + 1) / bands;
      const double ym = 0.5 * (y0 + y1);
      std::vector<double> xs;
      for (const auto& [p, q] : edges) xs.push_back(p.x() + (ym - p.y()) * (q.x() - p.x()) / (q.y() - p.y()));
      std::sort(xs.begin(), xs.end());

      // inside between the 1st and 2nd crossing, the 3rd and 4th, ... (even-odd rule)
      std::vector<Strip> band;
      for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
        if (xs[i + 1] - xs[i] > kEps) band.push_back({xs[i], xs[i + 1], y0, y1});
      }

      // extend the open strips when this band continues them exactly
      bool same = band.size() == open.size() && !open.empty();
      for (std::size_t i = 0; same && i < band.size(); ++i) {
        same = std::abs(band[i].x0 - open[i].x0) <= kEps && std::abs(band[i].x1 - open[i].x1) <= kEps &&
               std::abs(open[i].y1 - y0) <= kEps;
      }
      if (same) {
        for (Strip& o : open) o.y1 = y1;
      } else {
        flush();
        open = band;
      }
    }
  }
  flush();
  return out;
}

void Overlay::fill_polygon(const Polygon& polygon, const Rgba& color, double z, double resolution) {
  for (const Strip& s : polygon_strips(polygon, resolution)) {
    rectangle(Vec2(0.5 * (s.x0 + s.x1), 0.5 * (s.y0 + s.y1)), Vec2(0.5 * (s.x1 - s.x0), 0.5 * (s.y1 - s.y0)), 0.0,
              color, z);
  }
}

void Overlay::outline_polygon(const Polygon& polygon, double width, const Rgba& color, double z) {
  polyline(polygon.points, width, color, z, true);
}

void Overlay::arrow(const Vec2& from, const Vec2& to, double width, double head, const Rgba& color, double z) {
  const Vec2 d = to - from;
  const double length = d.norm();
  if (length <= kEps) return;
  const Vec2 u = d / length;
  segment(from, to, width, color, z);

  // the chevron: two arms from the tip, 30 degrees off the shaft
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const Vec2 back(-u.x(), -u.y());
  const Vec2 left(back.x() * c - back.y() * s, back.x() * s + back.y() * c);
  const Vec2 right(back.x() * c + back.y() * s, -back.x() * s + back.y() * c);
  segment(to, to + head * left, width, color, z);
  segment(to, to + head * right, width, color, z);
  disc(to, 0.5 * width, color, z);
}

void Overlay::disc(const Vec2& center, double radius, const Rgba& color, double z) {
  if (radius <= kEps) return;
  // mjv_initGeom takes model-style sizes: (radius, half height) for cylinders
  add(mjGEOM_CYLINDER, Eigen::Vector3d(radius, 0.5 * kSlab, 0.0), Eigen::Vector3d(center.x(), center.y(), z - 0.5 * kSlab),
      0.0, color);
}

void Overlay::rectangle(const Vec2& center, const Vec2& half_size, double yaw, const Rgba& color, double z) {
  if (half_size.x() <= kEps || half_size.y() <= kEps) return;
  add(mjGEOM_BOX, Eigen::Vector3d(half_size.x(), half_size.y(), 0.5 * kSlab),
      Eigen::Vector3d(center.x(), center.y(), z - 0.5 * kSlab), yaw, color);
}

void Overlay::label(const Vec2& p, std::string text, const Rgba& color, double z, const Rgba& background, Font font,
                    Anchor anchor) {
  labels_.push_back({Eigen::Vector3d(p.x(), p.y(), z), std::move(text), color, background, font, anchor});
}

void Overlay::append(const Overlay& other) {
  geoms_.insert(geoms_.end(), other.geoms_.begin(), other.geoms_.end());
  labels_.insert(labels_.end(), other.labels_.begin(), other.labels_.end());
}

}  // namespace aplnav::render
