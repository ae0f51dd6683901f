// World models through sim's builder.
#include "render/world_scene.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

namespace aplnav::render {

WorldModel build_world_model(const World& world, const std::string& scene_dir, const std::string& robot_urdf) {
  WorldModel out;
  out.robot = models::load_diffdrive_urdf(robot_urdf.empty() ? models::default_robot_urdf() : robot_urdf);

  // the robot waits at the first endpoint area, if any (pictures of runs move it)
  sim::SceneOptions options;
  options.area_geoms = false;
  for (const Area& a : world.areas) {
    if (a.endpoint) {
      options.robot_start = Eigen::Vector3d(a.poi.x(), a.poi.y(), 0.0);
      break;
    }
  }
  out.scene = sim::write_scene(world, out.robot, options, scene_dir);
  out.model = sim::load_mjcf(out.scene.xml_path);
  return out;
}

ScratchDir::ScratchDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder for " + prefix);
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace aplnav::render
