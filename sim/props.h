// Props: meshes placed in a world (shelves, pallet jacks, clutter), listed under `props` in world.yaml.
//
//   props:
//     - id: shelf_1                      # optional, default prop_<index>
//       mesh: ../meshes/shelf.dae        # relative to the world folder, absolute, or package://
//       position: [12.0, 8.5]            # [x, y] or [x, y, z] in the map frame [m]
//       yaw_deg: 90                      # optional, rotation about +z, default 0
//       scale: 1.0                       # optional, a number or [sx, sy, sz], after the file's units
//       collide: false                   # optional: true adds the mesh's bounding box as an obstacle
//       rgba: [0.7, 0.7, 0.7, 1]         # optional colour, default light grey
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/package_path.h"
#include "worlds/world.h"

namespace aplnav::sim {

struct Prop {
  std::string id;
  std::string mesh_path;  // resolved
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m]
  double yaw_rad = 0.0;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool collide = false;
  std::array<double, 4> rgba{0.72, 0.72, 0.70, 1.0};
};

// Reads the `props` list of a world's world.yaml (none for a bare map or a world without the key).
// @throws InputError with world.yaml:line for a malformed entry, an unknown key, a duplicate id, or a mesh
//   file that does not exist.
std::vector<Prop> load_props(const World& world, const models::PackagePath& packages);

}  // namespace aplnav::sim
