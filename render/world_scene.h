// A world's MuJoCo model for pictures, built by the simulation's scene builder (floor, merged obstacle
// boxes, walls, props, the robot) without its area and rule geoms: the pictures draw their own rules,
// highlighted or faded as each picture needs.
#pragma once

#include <string>

#include "models/robot_model.h"
#include "sim/mujoco_handles.h"
#include "sim/scene_builder.h"
#include "worlds/world.h"

namespace aplnav::render {

struct WorldModel {
  models::DiffDriveRobot robot;
  sim::SceneInfo scene;  // scene.xml and meshes/ in the folder given
  sim::ModelPtr model;
};

// Builds the scene of `world` with the robot of `robot_urdf` ("" = the embedded diffdrive robot) into
// `scene_dir` and compiles it.
// @throws InputError for an unreadable robot or mesh, an unwritable folder, or MJCF that does not
//   compile.
WorldModel build_world_model(const World& world, const std::string& scene_dir, const std::string& robot_urdf = "");

// A temporary folder for scene files, removed with its contents on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace aplnav::render
