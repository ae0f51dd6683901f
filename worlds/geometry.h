// Planar geometry on map coordinates [m]: polygons of areas and rules, segment tests.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace aplnav {

using Vec2 = Eigen::Vector2d;

// A simple polygon given by its vertices in order (either orientation, not closed: the last vertex
// connects back to the first).
struct Polygon {
  std::vector<Vec2> points;  // [m]

  // True if p lies inside or on the boundary.
  bool contains(const Vec2& p) const;
  // Signed area [m^2]: positive for counter-clockwise vertices.
  double signed_area() const;
  double area() const;
  Vec2 centroid() const;
  // Axis-aligned bounds.
  Vec2 min_corner() const;
  Vec2 max_corner() const;
  // True if the straight segment a-b crosses or touches the polygon (inside or boundary).
  bool intersects_segment(const Vec2& a, const Vec2& b) const;
};

// True if segments p1-p2 and q1-q2 share a point (collinear overlaps included).
bool segments_intersect(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2);

// Why a polygon is not a valid simple polygon, or nullopt when it is: fewer than 3 points, zero area,
// repeated consecutive points, or two non-adjacent edges that cross.
std::optional<std::string> polygon_defect(const Polygon& polygon);

}  // namespace aplnav
