// The pinhole mapping of mjr_render: glFrustum(center -+ halfwidth, bottom, top, near, far) with the
// half width matched to the viewport's aspect ratio.
#include "render/projection.h"

#include <cmath>

namespace aplnav::render {

Projection::Projection(const CameraModel& camera, const PixelRect& viewport) : camera_(camera), viewport_(viewport) {}

std::optional<Eigen::Vector2d> Projection::to_pixel(const Eigen::Vector3d& p_W) const {
  // camera frame: right = forward x up, as OpenGL's look-at
  const Eigen::Vector3d right = camera_.forward.cross(camera_.up);
  const Eigen::Vector3d v = p_W - camera_.pos;
  const double depth = v.dot(camera_.forward);
  if (depth < camera_.frustum_near || depth > camera_.frustum_far) return std::nullopt;

  // onto the near plane, then to normalised device coordinates
  const double xn = v.dot(right) * camera_.frustum_near / depth;
  const double yn = v.dot(camera_.up) * camera_.frustum_near / depth;
  const double half_height = 0.5 * (camera_.frustum_top - camera_.frustum_bottom);
  const double half_width = half_height * viewport_.width / static_cast<double>(viewport_.height);
  const double ndc_x = (xn - camera_.frustum_center) / half_width;
  const double ndc_y = (yn - 0.5 * (camera_.frustum_top + camera_.frustum_bottom)) / half_height;

  // to pixels, rows counted from the top
  return Eigen::Vector2d(viewport_.left + 0.5 * (ndc_x + 1.0) * viewport_.width,
                         viewport_.top + 0.5 * (1.0 - ndc_y) * viewport_.height);
}

double Projection::metres_per_pixel(double z_m) const {
  // depth of the plane along the optical axis from the camera
  const double depth = std::abs((camera_.pos.z() - z_m) / camera_.forward.z());
  const double half_height = 0.5 * (camera_.frustum_top - camera_.frustum_bottom);
  return 2.0 * half_height * depth / camera_.frustum_near / viewport_.height;
}

}  // namespace aplnav::render
