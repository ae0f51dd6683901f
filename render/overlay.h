// Drawing primitives on map coordinates: polylines, filled and outlined polygons, arrows, markers and
// text labels, expressed on plain types (Vec2 points [m], RGBA colours) and turned into MuJoCo abstract
// geoms (mjvGeom) that the renderer appends to the scene after mjv_updateScene. All shapes are flat
// slabs lying in a horizontal plane at a given height, so that a top-down view shows them undistorted.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "worlds/geometry.h"

namespace aplnav::render {

struct Rgba {
  float r = 0.0f;
  float g = 0.0f;
  float b = 0.0f;
  float a = 1.0f;

  // The same colour mixed towards `other` by t in [0, 1] (alpha included).
  Rgba mixed(const Rgba& other, float t) const {
    return {r + (other.r - r) * t, g + (other.g - g) * t, b + (other.b - b) * t, a + (other.a - a) * t};
  }
  Rgba with_alpha(float alpha) const { return {r, g, b, alpha}; }
};

// MuJoCo's three fonts.
enum class Font { kNormal, kShadow, kBig };

// How a label sits on its anchor point.
enum class Anchor { kCenter, kLeft, kAbove };

// Text at a world point, drawn after the scene, with an optional background box.
struct WorldLabel {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m]
  std::string text;
  Rgba color{0, 0, 0, 1};
  Rgba background{1, 1, 1, 0};  // alpha 0: no box
  Font font = Font::kNormal;
  Anchor anchor = Anchor::kCenter;
};

class Overlay {
 public:
  // Thickness of every slab [m]: thin enough to look flat, thick enough for the depth buffer.
  static constexpr double kSlab = 0.002;

  // Shapes lie with their top at height z [m]; draw later layers a little higher, not later in order.
  // A straight band from a to b, `width` wide [m], with square ends at a and b.
  void segment(const Vec2& a, const Vec2& b, double width, const Rgba& color, double z);
  // Bands between consecutive points joined by round discs (and round ends), or a closed ring.
  // Consecutive collinear points are merged so that long lattice paths stay few geoms.
  void polyline(const std::vector<Vec2>& points, double width, const Rgba& color, double z, bool closed = false);
  // The polygon's area, as horizontal strips: exact for edges parallel to the axes, within
  // `resolution` [m] along slanted edges. Strips never overlap, so translucent fills blend once.
  void fill_polygon(const Polygon& polygon, const Rgba& color, double z, double resolution);
  // The polygon's boundary as a closed band of `width` [m] centred on the boundary.
  void outline_polygon(const Polygon& polygon, double width, const Rgba& color, double z);
  // An arrow from `from` to `to`: a shaft `width` wide and a chevron head of `head` length [m].
  void arrow(const Vec2& from, const Vec2& to, double width, double head, const Rgba& color, double z);
  // A filled disc (marker) of radius [m].
  void disc(const Vec2& center, double radius, const Rgba& color, double z);
  // An axis-aligned or rotated rectangle: centre, half sizes [m] and yaw [rad].
  void rectangle(const Vec2& center, const Vec2& half_size, double yaw, const Rgba& color, double z);
  // Text at a map point at height z [m].
  void label(const Vec2& p, std::string text, const Rgba& color, double z, const Rgba& background = {1, 1, 1, 0},
             Font font = Font::kNormal, Anchor anchor = Anchor::kCenter);
  // Appends every geom and label of `other`.
  void append(const Overlay& other);

  const std::vector<mjvGeom>& geoms() const { return geoms_; }
  const std::vector<WorldLabel>& labels() const { return labels_; }
  bool empty() const { return geoms_.empty() && labels_.empty(); }
  void clear() {
    geoms_.clear();
    labels_.clear();
  }
  // The shapes alone, without the labels.
  Overlay shapes() const {
    Overlay out;
    out.geoms_ = geoms_;
    return out;
  }

 private:
  void add(int type, const Eigen::Vector3d& size, const Eigen::Vector3d& pos, double yaw, const Rgba& color);

  std::vector<mjvGeom> geoms_;
  std::vector<WorldLabel> labels_;
};

// The horizontal strips fill_polygon draws: each a rectangle [x0, x1] x [y0, y1] [m].
struct Strip {
  double x0, x1, y0, y1;
};
std::vector<Strip> polygon_strips(const Polygon& polygon, double resolution);

}  // namespace aplnav::render
