// URDF differential-drive robots: kinematics from urdfdom, visuals resolved, and clear errors.
#include "models/robot_model.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "worlds/errors.h"

namespace fs = std::filesystem;
using namespace aplnav::models;
using Catch::Matchers::Contains;

namespace {

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aplnav_robot_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// our robot's URDF text with a substitution, parsed from `dir`
DiffDriveRobot parse_variant(const std::string& from, const std::string& to, const std::string& dir = "") {
  std::string xml = read(default_robot_urdf());
  // every occurrence
  REQUIRE(xml.find(from) != std::string::npos);
  for (auto at = xml.find(from); at != std::string::npos; at = xml.find(from, at + to.size())) {
    xml.replace(at, from.size(), to);
  }
  return parse_diffdrive_urdf(xml, "variant.urdf", dir.empty() ? fs::path(default_robot_urdf()).parent_path().string() : dir);
}

std::string burger_urdf() {
  return std::string(APLNAV_SHARED_DATA_DIR) + "/robots/turtlebot3_burger/urdf/turtlebot3_burger.urdf";
}

}  // namespace

TEST_CASE("robot model: our diffdrive URDF gives its wheel radius, track, footprint, mass and limits") {
  const DiffDriveRobot r = load_diffdrive_urdf(default_robot_urdf());
  CHECK(r.name == "aplnav_diffdrive");
  CHECK(r.wheel_radius_m == Approx(0.08));
  CHECK(r.track_width_m == Approx(0.40));
  CHECK(r.mass_kg == Approx(20.1));
  CHECK(r.wheel_speed_limit_radps == Approx(18.75));
  CHECK(r.max_speed_mps() == Approx(1.5));
  CHECK(r.wheel_torque_limit_nm == Approx(12.0));
  // the base cylinder (radius 0.25 m, 3 cm behind the axle) sets the footprint
  CHECK(r.footprint_radius_m == Approx(0.28).margin(0.005));
  CHECK(r.height_m == Approx(0.27).margin(0.005));
  CHECK(r.left.pose_B.translation().y() == Approx(0.20));
  CHECK(r.right.pose_B.translation().y() == Approx(-0.20));
  CHECK(r.left.pose_B.translation().z() == Approx(0.08));
  REQUIRE(r.casters.size() == 1);
  CHECK(r.casters[0].link == "caster_link");
  CHECK(r.casters[0].center_B.x() == Approx(-0.20));
  CHECK(r.casters[0].radius_m == Approx(0.03));
  CHECK(r.warnings.empty());
  // positive wheel rates drive forward: the axes point along +y
  CHECK(r.left.axis_W.y() == Approx(1.0));
  // the OBJ base mesh resolved through package://
  REQUIRE_FALSE(r.base_visuals.empty());
  bool has_mesh = false;
  for (const auto& v : r.base_visuals) has_mesh |= v.type == ShapeType::kMesh && fs::exists(v.mesh_path);
  CHECK(has_mesh);
  double wl = 0, wr = 0;
  r.wheel_rates(1.0, 1.0, wl, wr);
  CHECK(wl == Approx((1.0 - 0.2) / 0.08));
  CHECK(wr == Approx((1.0 + 0.2) / 0.08));
}

TEST_CASE("robot model: the TurtleBot3 Burger loads through package:// with its real dimensions") {
  if (!fs::exists(burger_urdf())) {
    WARN("shared data absent: " << burger_urdf());
    return;
  }
  RobotLoadOptions opt;
  opt.packages.add_package("turtlebot3_description", fs::path(burger_urdf()).parent_path().parent_path().string());
  opt.fallback_wheel_speed_radps = 6.67;  // the Burger's URDF has no limits: 0.22 m/s / 0.033 m
  const DiffDriveRobot r = load_diffdrive_urdf(burger_urdf(), opt);
  CHECK(r.wheel_radius_m == Approx(0.033));
  CHECK(r.track_width_m == Approx(0.160));
  CHECK(r.mass_kg == Approx(0.825735 + 2 * 0.028499 + 0.005 + 0.114).epsilon(1e-4));
  CHECK(r.wheel_speed_limit_radps == Approx(6.67));
  // the base box 0.14 m square, 3.2 cm behind the axle: corner at hypot(0.102, 0.07)
  CHECK(r.footprint_radius_m == Approx(std::hypot(0.102, 0.070)).margin(0.002));
  // the STL meshes, in millimetres, scaled by the URDF
  bool has_mesh = false;
  for (const auto& v : r.base_visuals) has_mesh |= v.type == ShapeType::kMesh && v.mesh_scale.x() == Approx(0.001);
  CHECK(has_mesh);
  // without the fallback the missing velocity limit is an error
  RobotLoadOptions strict = opt;
  strict.fallback_wheel_speed_radps = 0;
  REQUIRE_THROWS_WITH(load_diffdrive_urdf(burger_urdf(), strict), Contains("limit velocity"));
}

TEST_CASE("robot model: a URDF without two continuous wheel joints is an error naming them") {
  REQUIRE_THROWS_WITH(parse_variant("name=\"wheel_right_joint\" type=\"continuous\"", "name=\"wheel_right_joint\" type=\"fixed\""),
                      Contains("exactly two continuous wheel joints, found 1") && Contains("wheel_left_joint"));
  REQUIRE_THROWS_WITH(parse_variant("name=\"lidar_joint\" type=\"fixed\"",
                                    "name=\"lidar_joint\" type=\"continuous\""),
                      Contains("found 3"));
}

TEST_CASE("robot model: links joined in a loop away from the root are refused naming one, not an internal error") {
  // base_link below its own wheel: urdfdom builds a tree from base_footprint that reaches neither
  REQUIRE_THROWS_WITH(parse_variant("<parent link=\"base_footprint\"/>", "<parent link=\"wheel_left_link\"/>"),
                      Contains("variant.urdf: link '") && Contains("is not connected to the root link 'base_footprint'"));
}

TEST_CASE("robot model: a folder given as the robot is named as one") {
  const std::string dir = fs::path(default_robot_urdf()).parent_path().string();
  REQUIRE_THROWS_WITH(load_diffdrive_urdf(dir, RobotLoadOptions{}), Contains("robot description '" + dir + "' is a folder"));
}

TEST_CASE("robot model: xacro input is rejected with the command that expands it") {
  REQUIRE_THROWS_WITH(parse_variant("<link name=\"base_footprint\"/>",
                                    "<xacro:property name=\"r\" value=\"0.1\"/><link name=\"base_footprint\"/>"),
                      Contains("xacro") && Contains("expand"));
  REQUIRE_THROWS_WITH(parse_variant("radius=\"0.25\"", "radius=\"${r}\""), Contains("xacro"));
  const std::string dir = scratch("xacro");
  std::ofstream(dir + "/robot.urdf.xacro") << "<robot name=\"x\"/>";
  REQUIRE_THROWS_WITH(load_diffdrive_urdf(dir + "/robot.urdf.xacro"), Contains("xacro robot.urdf.xacro > robot.urdf"));
  // a commented-out xacro line and a bare namespace declaration are plain URDF (as in the Burger)
  CHECK_NOTHROW(parse_variant("<link name=\"base_footprint\"/>",
                              "<!-- <xacro:include filename=\"x\"/> --><link name=\"base_footprint\"/>"));
}

TEST_CASE("robot model: missing mesh files and meshes without faces are errors naming the link") {
  REQUIRE_THROWS_WITH(parse_variant("meshes/base.obj", "meshes/absent.obj"),
                      Contains("link 'base_link'") && Contains("absent.obj") && Contains("does not exist"));
  REQUIRE_THROWS_WITH(parse_variant("package://aplnav_diffdrive/", "package://no_such_package/"),
                      Contains("package 'no_such_package'"));
  // a collision mesh of points only
  const std::string dir = scratch("faceless");
  std::ofstream(dir + "/points.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  REQUIRE_THROWS_WITH(parse_variant("<collision>\n      <origin xyz=\"-0.03 0 0.09\" rpy=\"0 0 0\"/>\n      <geometry>\n        <cylinder radius=\"0.25\" length=\"0.20\"/>",
                                    "<collision>\n      <origin xyz=\"-0.03 0 0.09\" rpy=\"0 0 0\"/>\n      <geometry>\n        <mesh filename=\"points.obj\"/>",
                                    dir),
                      Contains("link 'base_link'") && Contains("no faces"));
}

TEST_CASE("robot model: other malformed robots get clear errors") {
  REQUIRE_THROWS_WITH(load_diffdrive_urdf("/nonexistent/robot.urdf"), Contains("does not exist"));
  REQUIRE_THROWS_WITH(parse_diffdrive_urdf("<robot name=\"x\"><joint/></robot>", "bad.urdf", ""),
                      Contains("bad.urdf") && Contains("not a valid URDF"));
  REQUIRE_THROWS_WITH(parse_variant("caster_link", "rear_support"),
                      Contains("no caster"));
  REQUIRE_THROWS_WITH(parse_variant("<joint name=\"wheel_left_joint\" type=\"continuous\">\n    <parent link=\"base_link\"/>\n    <child link=\"wheel_left_link\"/>\n    <origin xyz=\"0 0.20 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>",
                                    "<joint name=\"wheel_left_joint\" type=\"continuous\">\n    <parent link=\"base_link\"/>\n    <child link=\"wheel_left_link\"/>\n    <origin xyz=\"0 0.20 0\" rpy=\"0 0 1.5708\"/>\n    <axis xyz=\"0 1 0\"/>"),
                      Contains("wheel_left_joint") && Contains("y axis"));
}

TEST_CASE("robot model: an error urdfdom reports is fatal even when it returns a model") {
  // urdfdom prints "mass [nan] is not a float" and hands back base_link without its inertial
  REQUIRE_THROWS_WITH(parse_variant("<mass value=\"18.0\"/>", "<mass value=\"nan\"/>"),
                      Contains("variant.urdf") && Contains("urdfdom") && Contains("mass [nan]") &&
                          Contains("base_link"));
  REQUIRE_THROWS_WITH(parse_variant("<mass value=\"18.0\"/>", "<mass value=\"inf\"/>"), Contains("urdfdom"));
  // the messages do not leak into the next parse
  CHECK_NOTHROW(parse_variant("<mass value=\"18.0\"/>", "<mass value=\"18.5\"/>"));
}

TEST_CASE("robot model: masses and inertias that no rigid body has are refused, naming link and element") {
  for (const char* mass : {"1e30", "-1", "0"}) {
    INFO(mass);
    REQUIRE_THROWS_WITH(parse_variant("<mass value=\"18.0\"/>", std::string("<mass value=\"") + mass + "\"/>"),
                        Contains("variant.urdf: link 'base_link' <inertial><mass value=") && Contains("positive"));
  }
  const std::string base_inertia = "<inertia ixx=\"0.33\" ixy=\"0\" ixz=\"0\" iyy=\"0.33\" iyz=\"0\" izz=\"0.56\"/>";
  // a negative diagonal
  REQUIRE_THROWS_WITH(parse_variant(base_inertia, "<inertia ixx=\"-0.33\" ixy=\"0\" ixz=\"0\" iyy=\"0.33\" iyz=\"0\" izz=\"0.56\"/>"),
                      Contains("link 'base_link' <inertial><inertia ixx=\"-0.33\"") && Contains("diagonal"));
  // products too large for the diagonal: an eigenvalue below zero
  REQUIRE_THROWS_WITH(parse_variant(base_inertia, "<inertia ixx=\"0.33\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.33\" iyz=\"0\" izz=\"0.56\"/>"),
                      Contains("link 'base_link'") && Contains("positive definite"));
  // izz above ixx + iyy
  REQUIRE_THROWS_WITH(parse_variant(base_inertia, "<inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.56\"/>"),
                      Contains("link 'base_link'") && Contains("triangle inequality"));
  // huge: 18 kg spread 10 km out
  REQUIRE_THROWS_WITH(parse_variant(base_inertia, "<inertia ixx=\"1e9\" ixy=\"0\" ixz=\"0\" iyy=\"1e9\" iyz=\"0\" izz=\"1e9\"/>"),
                      Contains("link 'base_link'") && Contains("check the units"));
  // at the limits: a valid body on the triangle's edge
  CHECK_NOTHROW(parse_variant(base_inertia, "<inertia ixx=\"0.28\" ixy=\"0\" ixz=\"0\" iyy=\"0.28\" iyz=\"0\" izz=\"0.56\"/>"));
}

TEST_CASE("robot model: a zero or negative size is refused as such, not as a missing shape") {
  // the wheels' cylinders (visual and collision alike)
  REQUIRE_THROWS_WITH(parse_variant("<cylinder radius=\"0.08\" length=\"0.04\"/>", "<cylinder radius=\"0\" length=\"0.04\"/>"),
                      Contains("link 'wheel_left_link' <visual> 1 <cylinder radius=\"0\">") && Contains("positive"));
  REQUIRE_THROWS_WITH(parse_variant("<sphere radius=\"0.03\"/>", "<sphere radius=\"-0.03\"/>"),
                      Contains("link 'caster_link'") && Contains("<sphere radius=\"-0.03\">"));
  REQUIRE_THROWS_WITH(parse_variant("scale=\"0.001 0.001 0.001\"", "scale=\"0.001 0 0.001\""),
                      Contains("link 'base_link' <visual> 1 <mesh scale=") && Contains("non-zero"));
}

TEST_CASE("robot model: a negative or zero wheel velocity limit is refused as such, not as a missing limit") {
  REQUIRE_THROWS_WITH(parse_variant("<limit velocity=\"18.75\" effort=\"12.0\"/>", "<limit velocity=\"-1\" effort=\"12.0\"/>"),
                      Contains("joint 'wheel_left_joint' <limit") && Contains("velocity=\"-1\"") &&
                          Contains("cannot be negative"));
  REQUIRE_THROWS_WITH(parse_variant("<limit velocity=\"18.75\" effort=\"12.0\"/>", "<limit velocity=\"0\" effort=\"12.0\"/>"),
                      Contains("joint 'wheel_left_joint' <limit velocity=\"0\">") && Contains("must be positive"));
  REQUIRE_THROWS_WITH(parse_variant("<limit velocity=\"18.75\" effort=\"12.0\"/>", "<limit velocity=\"18.75\" effort=\"-2\"/>"),
                      Contains("joint 'wheel_left_joint'") && Contains("effort"));
}

TEST_CASE("robot model: every caster is modelled") {
  const std::string front =
      "<joint name=\"caster_front_joint\" type=\"fixed\"><parent link=\"base_link\"/><child link=\"caster_front_link\"/>"
      "<origin xyz=\"0.18 0 -0.05\" rpy=\"0 0 0\"/></joint>"
      "<link name=\"caster_front_link\"><collision><geometry><sphere radius=\"0.025\"/></geometry></collision>"
      "<inertial><mass value=\"0.1\"/><inertia ixx=\"0.00004\" ixy=\"0\" ixz=\"0\" iyy=\"0.00004\" iyz=\"0\" izz=\"0.00004\"/>"
      "</inertial></link></robot>";
  const DiffDriveRobot r = parse_variant("</robot>", front);
  REQUIRE(r.casters.size() == 2);
  CHECK(r.casters[0].link == "caster_front_link");
  CHECK(r.casters[0].center_B.x() == Approx(0.18));
  CHECK(r.casters[0].radius_m == Approx(0.025));
  CHECK(r.casters[0].center_B.z() == Approx(0.025));
  CHECK(r.casters[1].link == "caster_link");
  CHECK(r.casters[1].center_B.x() == Approx(-0.20));
}

TEST_CASE("robot model: degenerate collision meshes are refused naming link and element") {
  const std::string dir = scratch("degenerate");
  std::ofstream(dir + "/nan.obj") << "v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n";
  std::ofstream(dir + "/flat.obj") << "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n";
  const std::string cylinder = "<collision>\n      <origin xyz=\"-0.03 0 0.09\" rpy=\"0 0 0\"/>\n      <geometry>\n        <cylinder radius=\"0.25\" length=\"0.20\"/>";
  const std::string mesh = "<collision>\n      <origin xyz=\"-0.03 0 0.09\" rpy=\"0 0 0\"/>\n      <geometry>\n        <mesh filename=\"";
  REQUIRE_THROWS_WITH(parse_variant(cylinder, mesh + "nan.obj\"/>", dir),
                      Contains("variant.urdf: link 'base_link' <collision> 1") && Contains("not finite"));
  REQUIRE_THROWS_WITH(parse_variant(cylinder, mesh + "flat.obj\"/>", dir),
                      Contains("variant.urdf: link 'base_link' <collision> 1") &&
                          (Contains("zero area") || Contains("non-zero area")));
}
