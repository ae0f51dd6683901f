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

// The rectangle a map covers, in the map frame: a ROS map's grid starts at `origin` (the outer corner
// of its lower-left cell) and is turned by `yaw` counter-clockwise about it (map.yaml's
// `origin: [x, y, yaw]`, which Nav2's map_server puts into the OccupancyGrid's origin pose). "Grid
// coordinates" are metres along the grid's own axes, measured from the origin: the grid's cell (ix, iy)
// covers [ix, ix+1) x [iy, iy+1) times the resolution there. With yaw 0 the grid coordinates are the
// map coordinates minus the origin, computed exactly so.
struct MapRect {
  Vec2 origin = Vec2::Zero();  // [m], map frame
  double yaw_rad = 0.0;        // [rad], counter-clockwise
  Vec2 size = Vec2::Zero();    // [m] along the grid's axes

  // Map point -> grid coordinates [m].
  Vec2 to_grid(const Vec2& p_map) const;
  // Grid coordinates [m] -> map point.
  Vec2 to_map(const Vec2& p_grid) const;
  // A direction (not a point) from grid to map axes.
  Vec2 rotate_to_map(const Vec2& d_grid) const;
  // True if p lies in the rectangle, or within `tolerance_m` of it.
  bool contains(const Vec2& p_map, double tolerance_m = 0.0) const;
  // The four corners in the map frame, counter-clockwise from the origin.
  std::vector<Vec2> corners() const;
  // Axis-aligned bounds of the corners in the map frame.
  Vec2 bounds_min() const;
  Vec2 bounds_max() const;
  // For messages: "x 0..40, y 0..30 m" when unturned, else the rectangle's size, origin and yaw.
  std::string describe() const;
};

// The most points a polygon read from a file may have: checking that it is simple takes time quadratic
// in its points (10000 points: about half a second), and a drawn area or rule needs a few dozen.
inline constexpr std::size_t kMaxPolygonPoints = 10000;

// Why a polygon is not a valid simple polygon, or nullopt when it is: fewer than 3 points, zero area,
// repeated consecutive points, or two non-adjacent edges that cross.
std::optional<std::string> polygon_defect(const Polygon& polygon);

}  // namespace aplnav
