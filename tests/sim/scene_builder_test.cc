// World + robot -> MJCF: what the scene holds, that MuJoCo compiles it, props through assimp.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/scene_builder.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>

#include "sim/mujoco_handles.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

namespace fs = std::filesystem;
using namespace aplnav;
using namespace aplnav::sim;
using aplnav::test::TempDir;

namespace {

int count_geoms(const mjModel& m, const std::string& prefix) {
  int n = 0;
  for (int g = 0; g < m.ngeom; ++g) {
    const char* name = mj_id2name(&m, mjOBJ_GEOM, g);
    n += name && std::string(name).rfind(prefix, 0) == 0;
  }
  return n;
}

}  // namespace

TEST_CASE("scene builder: the tiny world compiles with floor, merged obstacles, areas, overlays and the robot") {
  MujocoMessageGuard guard;
  TempDir dir;
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneOptions opt;
  opt.obstacle_height_m = 1.5;
  opt.wall_height_m = 2.5;
  Overlay triangle;
  triangle.name = "tri";
  triangle.polygon.points = {{1, 1}, {3, 1}, {2, 3}};
  Overlay rect;
  rect.name = "rect";
  rect.polygon.points = {{4, 6}, {8, 6}, {8, 7}, {4, 7}};
  opt.overlays = {triangle, rect};
  const SceneInfo info = write_scene(world, robot, opt, dir.file("scene"));
  CHECK(info.obstacle_boxes == 7);
  CHECK(info.area_geoms == 5);
  CHECK(info.overlay_geoms == 2);

  ModelPtr m = load_mjcf(info.xml_path);
  CHECK(count_geoms(*m, "obstacle_") == 7);
  CHECK(count_geoms(*m, "area_") == 5);
  CHECK(count_geoms(*m, "overlay_") == 2);
  // obstacles: boxes of the given height that only the chassis touches
  // (obstacle_0 is the bottom wall, at the wall height; the central block is interior)
  const int wall = mj_name2id(m.get(), mjOBJ_GEOM, "obstacle_0");
  CHECK(2 * m->geom_size[3 * wall + 2] == Approx(opt.wall_height_m));
  int interior = -1;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    if (name && std::string(name).rfind("obstacle_", 0) == 0 && std::abs(m->geom_pos[3 * g] - 6.0) < 1e-9 &&
        std::abs(m->geom_pos[3 * g + 1] - 4.0) < 1e-9) {
      interior = g;
    }
  }
  REQUIRE(interior >= 0);  // the block x 5..7, y 2.5..5.5
  const int obstacle = interior;
  CHECK(m->geom_type[obstacle] == mjGEOM_BOX);
  CHECK(2 * m->geom_size[3 * obstacle + 2] == Approx(1.5));
  CHECK(m->geom_size[3 * obstacle] == Approx(1.0));
  CHECK(m->geom_conaffinity[obstacle] == kObstacleBit);
  // areas and overlays are visual only; the triangle became a mesh, the rectangle a box
  for (const char* name : {"area_west", "overlay_0_tri", "overlay_1_rect"}) {
    const int g = mj_name2id(m.get(), mjOBJ_GEOM, name);
    REQUIRE(g >= 0);
    CHECK(m->geom_contype[g] == 0);
    CHECK(m->geom_conaffinity[g] == 0);
  }
  CHECK(m->geom_type[mj_name2id(m.get(), mjOBJ_GEOM, "overlay_0_tri")] == mjGEOM_MESH);
  CHECK(m->geom_type[mj_name2id(m.get(), mjOBJ_GEOM, "overlay_1_rect")] == mjGEOM_BOX);
  // the robot: free base, two hinge wheels with velocity actuators limited to the wheel speed, a caster
  CHECK(m->jnt_type[mj_name2id(m.get(), mjOBJ_JOINT, "robot_root")] == mjJNT_FREE);
  CHECK(m->jnt_type[mj_name2id(m.get(), mjOBJ_JOINT, "wheel_left")] == mjJNT_HINGE);
  CHECK(m->jnt_type[mj_name2id(m.get(), mjOBJ_JOINT, "wheel_right")] == mjJNT_HINGE);
  REQUIRE(m->nu == 2);
  CHECK(m->actuator_ctrlrange[1] == Approx(robot.wheel_speed_limit_radps));
  CHECK(m->actuator_biastype[0] == mjBIAS_AFFINE);  // velocity servo: force = kv (ctrl - qvel)
  const int caster = mj_name2id(m.get(), mjOBJ_GEOM, "robot_caster_0");
  REQUIRE(caster >= 0);
  CHECK(m->geom_condim[caster] == 1);
  CHECK(mj_name2id(m.get(), mjOBJ_GEOM, "robot_caster_1") < 0);
  // the base mesh (OBJ through assimp) is in the model as an STL mesh
  CHECK(m->nmesh >= 2);
  CHECK(m->body_mass[mj_name2id(m.get(), mjOBJ_BODY, "robot")] == Approx(robot.base_mass.mass_kg));
  CHECK(guard.warnings().empty());
}

TEST_CASE("scene builder: the facility scene stays far below the geom budget") {
  TempDir dir;
  const World world = load_world(default_world_dir());
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  const SceneInfo info = write_scene(world, robot, SceneOptions{}, dir.file("scene"));
  ModelPtr m = load_mjcf(info.xml_path);
  CHECK(info.obstacle_boxes == 49);
  CHECK(m->ngeom <= 2000);
  CHECK(info.static_geoms == 1 + 49 + static_cast<int>(world.areas.size()));
}

TEST_CASE("scene builder: props from world.yaml are placed through assimp, colliding ones as obstacles") {
  MujocoMessageGuard guard;
  TempDir dir;
  dir.write("w/tri.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  dir.write("w/world.yaml", "name: props\nmap: " + std::string(APLNAV_SOURCE_DIR) +
                                "/worlds/tiny/map.yaml\nprops:\n"
                                "  - {id: a, mesh: tri.obj, position: [3, 4], yaw_deg: 90, collide: true}\n");
  const World world = load_world(dir.file("w"));
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  const SceneInfo info = write_scene(world, robot, SceneOptions{}, dir.file("scene"));
  CHECK(info.prop_geoms == 2);
  ModelPtr m = load_mjcf(info.xml_path);
  const int box = mj_name2id(m.get(), mjOBJ_GEOM, "prop_a_box");
  REQUIRE(box >= 0);
  CHECK(m->geom_conaffinity[box] == kObstacleBit);
  // the 2 x 1 x 1 tetrahedron's bounds rotated by 90 degrees: centre at (3 - 0.5, 4 + 1)
  CHECK(m->geom_pos[3 * box + 0] == Approx(2.5));
  CHECK(m->geom_pos[3 * box + 1] == Approx(5.0));
  CHECK(m->geom_size[3 * box + 0] == Approx(1.0));
  CHECK(mj_name2id(m.get(), mjOBJ_GEOM, "prop_a_0") >= 0);

  // a second build reuses the converted meshes
  const auto before = fs::last_write_time(fs::directory_iterator(dir.file("scene/meshes"))->path());
  write_scene(world, robot, SceneOptions{}, dir.file("scene"));
  CHECK(fs::last_write_time(fs::directory_iterator(dir.file("scene/meshes"))->path()) == before);
  CHECK(guard.warnings().empty());
}

TEST_CASE("scene builder: the warehouse COLLADA props load into MuJoCo") {
  const std::string meshes = aplnav::test::shared_data_dir() + "/meshes";
  if (aplnav::test::shared_data_dir().empty()) {
    WARN("shared data absent");
    return;
  }
  MujocoMessageGuard guard;
  TempDir dir;
  dir.write("w/world.yaml",
            "name: warehouse\nmap: " + std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml\nprops:\n"
            "  - {id: shelf, mesh: " + meshes + "/aws_robomaker_warehouse_ShelfD_01/meshes/aws_robomaker_warehouse_ShelfD_01_visual.DAE, position: [3, 6]}\n"
            "  - {id: jack, mesh: " + meshes + "/aws_robomaker_warehouse_PalletJackB_01/meshes/aws_robomaker_warehouse_PalletJackB_01_visual.DAE, position: [8, 6], yaw_deg: 45}\n"
            "  - {id: clutter, mesh: " + meshes + "/aws_robomaker_warehouse_ClutteringA_01/meshes/aws_robomaker_warehouse_ClutteringA_01_visual.DAE, position: [10, 2], collide: true}\n");
  const World world = load_world(dir.file("w"));
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  const SceneInfo info = write_scene(world, robot, SceneOptions{}, dir.file("scene"));
  CHECK(info.prop_geoms >= 4);
  ModelPtr m = load_mjcf(info.xml_path);
  // the shelf stands on the floor, upright and in metres: its mesh's top a metre or more up
  const int shelf = mj_name2id(m.get(), mjOBJ_GEOM, "prop_shelf_0");
  REQUIRE(shelf >= 0);
  CHECK(m->geom_rbound[shelf] > 0.5);
  CHECK(m->geom_rbound[shelf] < 10.0);
  CHECK(guard.warnings().empty());
}

TEST_CASE("scene builder: roads carry arrows along their direction, two-way roads two opposite ones") {
  TempDir dir;
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneOptions opt;
  Overlay one_way, two_way, zone;
  one_way.name = "east";
  one_way.polygon.points = {{2.5, 0.5}, {9.5, 0.5}, {9.5, 2.5}, {2.5, 2.5}};
  one_way.direction = Vec2(1, 0);
  two_way = one_way;
  two_way.name = "both";
  two_way.two_way = true;
  zone.name = "zone";
  zone.polygon = one_way.polygon;
  opt.overlays = {one_way, two_way, zone};
  const SceneInfo info = write_scene(world, robot, opt, dir.file("scene"));
  CHECK(info.overlay_geoms == 3 + 1 + 2);
  ModelPtr m = load_mjcf(info.xml_path);
  CHECK(mj_name2id(m.get(), mjOBJ_GEOM, "overlay_0_east_arrow") >= 0);
  CHECK(mj_name2id(m.get(), mjOBJ_GEOM, "overlay_1_both_arrow_fwd") >= 0);
  CHECK(mj_name2id(m.get(), mjOBJ_GEOM, "overlay_1_both_arrow_back") >= 0);
  // an arrow's tip lies ahead of its tail along the direction
  const Polygon a = arrow_outline(Vec2(0, 0), Vec2(0, 1), 2.0);
  CHECK(a.points[3].y() == Approx(1.0));
  CHECK(a.points[0].y() == Approx(-1.0));
  CHECK(a.area() > 0);
}

TEST_CASE("scene builder: polygon prisms are closed meshes over the polygon") {
  Polygon l;
  l.points = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};  // an L, one reflex corner
  const auto mesh = polygon_prism(l, 0.0, 0.1);
  CHECK(mesh.vertices.size() == 12);
  CHECK(mesh.faces.size() == 2 * 4 + 2 * 6);  // 4 triangles top and bottom, 6 side quads
  // the triangles cover the area: sum of top-face areas = 3
  double area = 0;
  for (std::size_t i = 1; i < 8; i += 2) {
    const auto& f = mesh.faces[i];
    const Eigen::Vector3f a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    area += 0.5 * (b - a).cross(c - a).z();
  }
  CHECK(area == Approx(3.0));
  Polygon bad;
  bad.points = {{0, 0}, {1, 1}};
  CHECK_THROWS_AS(polygon_prism(bad, 0, 0.1), InputError);
}

namespace {

// Contacts of the robot's chassis with anything, the robot's frame B placed at (x, y) on the floor.
int chassis_contacts(const mjModel& m, mjData& d, double x, double y) {
  const int root = mj_name2id(&m, mjOBJ_JOINT, "robot_root");
  const int chassis = mj_name2id(&m, mjOBJ_GEOM, "robot_chassis");
  mj_resetData(&m, &d);
  double* q = d.qpos + m.jnt_qposadr[root];
  q[0] = x, q[1] = y, q[2] = 0, q[3] = 1, q[4] = q[5] = q[6] = 0;
  mj_forward(&m, &d);
  int n = 0;
  for (int i = 0; i < d.ncon; ++i) n += d.contact[i].geom1 == chassis || d.contact[i].geom2 == chassis;
  return n;
}

// Signed distance from a disc of radius r at map point p to the world's blocked cells (negative:
// overlap), looking `reach` beyond the disc (farther: 1e300).
double disc_clearance(const World& world, const Vec2& p, double r, double reach = 0.1) {
  const OccupancyGrid& g = world.grid;
  const Vec2 q = g.rect().to_grid(p);
  const double res = g.resolution();
  const int x0 = std::max(0, static_cast<int>(std::floor((q.x() - r - reach) / res)));
  const int x1 = std::min(g.width() - 1, static_cast<int>(std::floor((q.x() + r + reach) / res)));
  const int y0 = std::max(0, static_cast<int>(std::floor((q.y() - r - reach) / res)));
  const int y1 = std::min(g.height() - 1, static_cast<int>(std::floor((q.y() + r + reach) / res)));
  double best = 1e300;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (!world.obstacle(ix, iy)) continue;
      const double dx = std::max({ix * res - q.x(), 0.0, q.x() - (ix + 1) * res});
      const double dy = std::max({iy * res - q.y(), 0.0, q.y() - (iy + 1) * res});
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best == 1e300 ? best : best - r;
}

// For random chassis positions near obstacles: the chassis touches the scene's obstacles exactly when
// its disc overlaps a blocked cell, allowing the geometry's documented dilation (and MuJoCo's solver
// tolerance of 0.1 mm) around the boundary.
void check_chassis_contacts(const World& world, const SceneOptions& opt, const std::string& dir) {
  MujocoMessageGuard guard;
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  const SceneInfo info = write_scene(world, robot, opt, dir);
  ModelPtr m = load_mjcf(info.xml_path);
  DataPtr d = make_data(*m);
  const double r = robot.footprint_radius_m;
  const double dilation = info.height_field ? info.height_field_dilation_m : 0.0;
  const MapRect rect = world.grid.rect();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int touching = 0, clear = 0;
  for (int k = 0; k < 20000 && (touching < 150 || clear < 150); ++k) {
    const Vec2 p = rect.to_map(Vec2(u(rng) * rect.size.x(), u(rng) * rect.size.y()));
    const double c = disc_clearance(world, p, r);
    if (std::abs(c) > 0.05) continue;  // only near a boundary
    const int n = chassis_contacts(*m, *d, p.x(), p.y());
    INFO("chassis at (" << p.x() << ", " << p.y() << "): clearance " << c << " m, " << n << " contacts");
    if (c < -1e-4) {
      CHECK(n > 0);
      ++touching;
    } else if (c > dilation + 1e-4) {
      CHECK(n == 0);
      ++clear;
    }
  }
  CHECK(touching >= 150);
  CHECK(clear >= 150);
  CHECK(guard.warnings().empty());
}

}  // namespace

TEST_CASE("scene builder: a height field holds the grid's obstacles exactly, up to its documented sliver") {
  TempDir dir;
  const World tiny = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  SceneOptions opt;
  opt.obstacle_geometry = ObstacleGeometry::kHeightField;
  check_chassis_contacts(tiny, opt, dir.file("hfield"));
  // the same map turned and moved: the field turns with it
  dir.write("turned/map.yaml", "image: " + std::string(APLNAV_SOURCE_DIR) +
                                   "/worlds/tiny/map.pgm\nresolution: 0.1\norigin: [3.7, -2.2, 0.6]\nnegate: 0\n"
                                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const World turned = load_world(dir.file("turned/map.yaml"));
  check_chassis_contacts(turned, opt, dir.file("hfield_turned"));
  // and the boxes, the same way, without dilation (exact cells: no filling)
  SceneOptions boxes;
  boxes.obstacle_geometry = ObstacleGeometry::kBoxes;
  boxes.fill_unreachable = false;
  check_chassis_contacts(tiny, boxes, dir.file("boxes"));
}

TEST_CASE("scene builder: a speckled scan gets one height field instead of hundreds of boxes (ObstacleGeometry::kAuto)") {
  MujocoMessageGuard guard;
  TempDir dir;
  // 200 x 160 cells of 0.05 m: a frame of walls and 600 scattered single-cell speckles
  const int w = 200, h = 160;
  std::string pgm = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  std::string pixels(static_cast<std::size_t>(w) * h, static_cast<char>(254));
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> px(5, w - 6), py(5, h - 6);
  for (int i = 0; i < 600; ++i) pixels[static_cast<std::size_t>(py(rng)) * w + px(rng)] = 0;
  for (int x = 0; x < w; ++x) pixels[x] = pixels[static_cast<std::size_t>(h - 1) * w + x] = 0;
  for (int y = 0; y < h; ++y) pixels[static_cast<std::size_t>(y) * w] = pixels[static_cast<std::size_t>(y) * w + w - 1] = 0;
  dir.write("scan/map.pgm", pgm + pixels);
  dir.write("scan/map.yaml", "image: map.pgm\nresolution: 0.05\norigin: [-2.0, -1.0, 0.0]\nnegate: 0\n"
                             "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const World world = load_world(dir.file("scan/map.yaml"));
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneOptions opt;
  opt.fill_unreachable = false;
  REQUIRE(static_cast<int>(obstacle_rectangles(world).size()) > opt.max_obstacle_boxes);
  const SceneInfo info = write_scene(world, robot, opt, dir.file("scene"));
  CHECK(info.height_field);
  CHECK(info.obstacle_boxes == 0);
  CHECK(info.height_field_rows == h + 1);
  CHECK(info.height_field_cols == w + 1);
  CHECK(info.height_field_dilation_m == Approx(std::sqrt(2.0) * 0.05 / (kHeightFieldDepthFactor + 1)));
  ModelPtr m = load_mjcf(info.xml_path);
  CHECK(count_geoms(*m, "obstacle_") == 1);
  CHECK(m->nhfield == 1);
  CHECK(m->hfield_nrow[0] == h + 1);
  CHECK(m->hfield_ncol[0] == w + 1);
  // the elevation MuJoCo holds is the one written: a speckle's four corners at the top, the corners
  // around them at the bottom
  const std::vector<double> z = obstacle_elevation(world, opt.obstacle_height_m, 0.0);
  REQUIRE(z.size() == static_cast<std::size_t>((w + 1) * (h + 1)));
  const double lo = *std::min_element(z.begin(), z.end()), hi = *std::max_element(z.begin(), z.end());
  CHECK(hi == opt.obstacle_height_m);
  CHECK(lo == -kHeightFieldDepthFactor * opt.obstacle_height_m);
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (std::abs(m->hfield_data[i] - (z[i] - lo) / (hi - lo)) > 1e-6) FAIL("hfield vertex " << i << " differs");
  }
  // boxes when asked for, and on a clean map under kAuto (the facility, above, keeps its 49)
  opt.obstacle_geometry = ObstacleGeometry::kBoxes;
  CHECK(write_scene(world, robot, opt, dir.file("boxes")).obstacle_boxes > opt.max_obstacle_boxes);
  CHECK(guard.warnings().empty());
}

TEST_CASE("scene builder: a grid without a free corner keeps its boxes (a height field of one height would lie flat)") {
  MujocoMessageGuard guard;
  TempDir dir;
  dir.write("full/map.pgm", std::string("P5\n4 3\n255\n") + std::string(12, '\0'));
  dir.write("full/map.yaml", "image: map.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
                             "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const World world = load_world(dir.file("full/map.yaml"));
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneOptions opt;
  opt.obstacle_geometry = ObstacleGeometry::kHeightField;
  const SceneInfo info = write_scene(world, robot, opt, dir.file("scene"));
  CHECK_FALSE(info.height_field);
  CHECK(info.obstacle_boxes == 1);
  CHECK(load_mjcf(info.xml_path)->nhfield == 0);
  CHECK(guard.warnings().empty());
}
