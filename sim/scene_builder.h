// A world and a robot as one MJCF scene: floor, obstacles merged into boxes (or, on speckled scans, one
// height field), walls with height, areas
// and rule overlays as visual-only geoms, props through assimp, and the differential-drive robot with
// hinge wheels, velocity actuators and its casters. The scene is written to a folder (scene.xml plus
// meshes/) that MuJoCo's own tools open, e.g. `mujoco-simulate scene.xml`. Lines made from the robot's
// URDF or a world's prop end with a comment naming that element (kSourceMarker), so that load_mjcf
// reports a MuJoCo error as the URDF's.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "models/mesh_import.h"
#include "models/robot_model.h"
#include "sim/props.h"
#include "sim/rectangles.h"
#include "worlds/world.h"

namespace aplnav::sim {

// A coloured polygon drawn flat on the floor (a traffic rule, a highlighted zone). Visual only.
struct Overlay {
  std::string name;
  Polygon polygon;
  std::array<double, 4> rgba{0.2, 0.8, 0.2, 0.4};
  double z_m = 0.004;  // height of its top above the floor [m]
  // Roads: the direction of travel (unit vector; zero for zones), drawn as an arrow at the centroid;
  // a two-way road gets two opposite arrows side by side.
  Vec2 direction = Vec2::Zero();
  bool two_way = false;
};

// The outline of an arrow of `length` [m] centred at `centre`, pointing along the unit vector `dir`.
Polygon arrow_outline(const Vec2& centre, const Vec2& dir, double length);

// Collision classes (contype/conaffinity bits): the wheels and caster touch only the floor, the chassis
// only obstacles, so a chassis contact is a collision with an obstacle.
inline constexpr int kFloorBit = 1;
inline constexpr int kObstacleBit = 2;

// How the grid's obstacles become collision geometry.
enum class ObstacleGeometry {
  // boxes while the merged rectangles number at most SceneOptions::max_obstacle_boxes, else a height
  // field: clean drawn maps keep their few exact boxes, SLAM scans with speckle get one geom
  kAuto,
  kBoxes,        // one box per merged cell rectangle
  // one MuJoCo height field over the whole grid. Its vertices sit on the cell corners; a corner that a
  // blocked cell touches stands at the cell's obstacle (or wall) height, every other corner lies
  // kHeightFieldDepthFactor times the tallest obstacle below the floor. The faces between them are so
  // steep that above the floor they reach at most sqrt(2) x resolution / (kHeightFieldDepthFactor + 1)
  // beyond the blocked cells (1.4 mm at 0.05 m cells), and nowhere short of them: the obstacles are
  // the grid's exactly (no filled cells), dilated by that sliver. MuJoCo's collision tests only the
  // faces near the chassis that reach above its bottom, so free floor costs next to nothing. A grid
  // without a single free corner keeps its boxes (MuJoCo would flatten a field with one height).
  kHeightField,
};
// The free corners' depth below the floor, in multiples of the tallest obstacle (see kHeightField).
inline constexpr double kHeightFieldDepthFactor = 49.0;

struct SceneOptions {
  double timestep_s = 0.005;         // 200 Hz; the contact time constant is 0.02 s
  double obstacle_height_m = 1.2;    // obstacles are extruded to this height [m]
  // Obstacle rectangles touching the map's border (the outer walls) [m]; 0: the obstacle height.
  double wall_height_m = 0.0;
  bool area_geoms = true;            // the world's areas as translucent floor patches
  bool props = true;                 // world.yaml props
  std::vector<Overlay> overlays;     // rules and other polygons
  Eigen::Vector3d robot_start{0, 0, 0};  // x [m], y [m], yaw [rad] of frame B
  double actuator_time_constant_s = 0.02;  // wheel velocity servo response
  // Collisions as explicit <contact><pair>s only (MuJoCo's collision="predefined"): wheels and caster
  // with the floor, the chassis with each obstacle. The same contacts the contype/conaffinity bits
  // allow, without the all-geom broad phase: about 1.5x faster steps on the facility. Off: every geom
  // pair the bits allow is tested (geoms added to the scene by hand then collide too).
  bool predefined_pairs = true;
  // Free cells that the robot's chassis (a cylinder of its footprint radius) cannot touch without
  // touching an obstacle join the obstacles before the merge (sim/rectangles.h disc_reachable_cells):
  // where the chassis fits is unchanged, and speckle near walls and ragged scanned walls cost far fewer
  // boxes. Off: exactly the grid's obstacle cells.
  bool fill_unreachable = true;
  ObstacleGeometry obstacle_geometry = ObstacleGeometry::kAuto;
  // kAuto's switch: more merged rectangles than this make a height field. Each box costs a collision
  // test on every step; 300 boxes already slow stepping about 8x against one height field (see
  // ../shared/NOTES-measured.md and bench/).
  int max_obstacle_boxes = 200;
  models::PackagePath packages = models::PackagePath::with_defaults();
};

struct SceneInfo {
  std::string xml_path;      // the written scene.xml
  std::string mesh_dir;      // its meshes/
  int obstacle_boxes = 0;    // boxes from the grid (merged rectangles); 0 with a height field
  int filled_cells = 0;      // free cells the chassis cannot touch, added to the obstacle boxes
  // the grid as one height field instead (ObstacleGeometry::kHeightField): its vertex rows and columns
  // (cells + 1 each way), and how far at most its faces reach beyond the blocked cells above the floor [m]
  bool height_field = false;
  int height_field_rows = 0, height_field_cols = 0;
  double height_field_dilation_m = 0.0;
  int area_geoms = 0;
  int overlay_geoms = 0;
  int prop_geoms = 0;
  int static_geoms = 0;      // every geom in the worldbody
};

// Builds the MJCF text for `world` and `robot`, converting meshes into `out_dir`/meshes (reused when
// already converted from the same source and scale).
// @throws InputError for unreadable meshes (robot visuals, props) or an unwritable folder.
std::string build_mjcf(const World& world, const models::DiffDriveRobot& robot, const SceneOptions& options,
                       const std::string& out_dir, SceneInfo* info = nullptr);

// build_mjcf written to `out_dir`/scene.xml.
// @throws InputError as build_mjcf, or if the file cannot be written.
SceneInfo write_scene(const World& world, const models::DiffDriveRobot& robot, const SceneOptions& options,
                      const std::string& out_dir);

// The obstacle rectangles of a world's grid (obstacle or unknown-as-obstacle cells), with
// `fill_radius_m` > 0 also the free cells a disc of that radius cannot touch without touching an
// obstacle (their number in *filled_cells).
std::vector<CellRect> obstacle_rectangles(const World& world, double fill_radius_m = 0.0, int* filled_cells = nullptr);

// The elevation of the obstacle height field (ObstacleGeometry::kHeightField) in metres above the floor,
// one value per cell corner, row-major from the grid's first row (rows = height + 1, columns = width +
// 1): a corner touched by a blocked cell is at that cell's height (`wall_height_m` for cells of a
// rectangle touching the map's border when > 0, else `obstacle_height_m`), every other corner
// kHeightFieldDepthFactor x the tallest below 0.
std::vector<double> obstacle_elevation(const World& world, double obstacle_height_m, double wall_height_m);

// A closed prism over a simple polygon between heights z0 < z1 (ear-clipping triangulation), for
// drawing polygons as meshes.
// @throws InputError if the polygon is degenerate (see polygon_defect).
models::TriangleMesh polygon_prism(const Polygon& polygon, double z0, double z1);

}  // namespace aplnav::sim
