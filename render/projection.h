// Where world points land in an image: the pinhole model of MuJoCo's OpenGL camera (mjvGLCamera),
// evaluated for one viewport of an image. MuJoCo 2.2.2 has no orthographic camera, so top-down views
// use a high, narrow free camera: points at different heights project to slightly different places and
// this mapping accounts for it exactly.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "worlds/geometry.h"

namespace aplnav::render {

// A rectangle of an image in pixels, origin at the top-left corner, rows growing downwards.
struct PixelRect {
  int left = 0;
  int top = 0;
  int width = 0;
  int height = 0;

  bool contains(double x, double y) const { return x >= left && y >= top && x < left + width && y < top + height; }
};

// The camera of one rendered view, as mjr_render uses it.
struct CameraModel {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();                  // [m]
  Eigen::Vector3d forward = Eigen::Vector3d(0, 0, -1);            // unit
  Eigen::Vector3d up = Eigen::Vector3d(0, 1, 0);                  // unit, orthogonal to forward
  double frustum_center = 0.0;  // horizontal centre of the near plane [m]
  double frustum_bottom = -1.0; // [m] at the near plane
  double frustum_top = 1.0;     // [m] at the near plane
  double frustum_near = 1.0;    // [m]
  double frustum_far = 100.0;   // [m]
};

class Projection {
 public:
  Projection() = default;
  // `viewport`: where the view was rendered in an image of `image_height` rows.
  Projection(const CameraModel& camera, const PixelRect& viewport);

  // Pixel position (x right, y down, the pixel (i, j) covering [i, i+1) x [j, j+1)) of world point p_W
  // [m], or nullopt when the point lies behind the camera or outside the near/far range.
  std::optional<Eigen::Vector2d> to_pixel(const Eigen::Vector3d& p_W) const;
  // The same for a map point at height z [m].
  std::optional<Eigen::Vector2d> to_pixel(const Vec2& p_W, double z_m = 0.0) const {
    return to_pixel(Eigen::Vector3d(p_W.x(), p_W.y(), z_m));
  }
  // Size of one pixel [m] on a horizontal plane at height z (top-down views), from the image centre.
  double metres_per_pixel(double z_m = 0.0) const;

  const CameraModel& camera() const { return camera_; }
  const PixelRect& viewport() const { return viewport_; }

 private:
  CameraModel camera_;
  PixelRect viewport_;
};

}  // namespace aplnav::render
