// Differential-drive robots from plain URDF through urdfdom.
#include "models/robot_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "models/mesh_import.h"
#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::models {
namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return t;
}

Eigen::Vector3d to_vec(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// text without XML comments, so a commented-out xacro line does not count as xacro
std::string strip_comments(const std::string& xml) {
  static const std::regex comment_re("<!--[\\s\\S]*?-->");
  return std::regex_replace(xml, comment_re, "");
}

// ---- urdfdom's messages

// urdfdom reports problems through console_bridge's process-wide output handler and may still return a
// model (an unparsable <mass> drops the whole <inertial>); while parsing, its messages come here
class UrdfdomMessages : public console_bridge::OutputHandler {
 public:
  std::vector<std::string> errors, warnings;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors.push_back(text);
    } else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      warnings.push_back(text);
    }
  }
};

// console_bridge's handler is one pointer for the whole process: one parse at a time
std::mutex urdfdom_mutex;

urdf::ModelInterfaceSharedPtr parse_urdf_capturing(const std::string& xml, UrdfdomMessages& messages) {
  std::lock_guard<std::mutex> lock(urdfdom_mutex);
  console_bridge::useOutputHandler(&messages);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (...) {
    console_bridge::restorePreviousOutputHandler();
    throw;
  }
  console_bridge::restorePreviousOutputHandler();
  return model;
}

// ---- the values urdfdom passes through unchecked

std::string fmt(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

bool finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_pose(const urdf::Pose& p, const std::string& where) {
  if (!finite(p.position) || !std::isfinite(p.rotation.x) || !std::isfinite(p.rotation.y) ||
      !std::isfinite(p.rotation.z) || !std::isfinite(p.rotation.w)) {
    throw InputError(where + " <origin>: xyz and rpy must be finite numbers");
  }
}

// a size that must be a positive finite number [m]
void check_size(double v, const std::string& where, const std::string& element, const std::string& attribute) {
  if (!(std::isfinite(v) && v > 0)) {
    throw InputError(where + " <" + element + " " + attribute + "=\"" + fmt(v) + "\">: " + attribute +
                     " must be a positive number of metres");
  }
}

void check_geometry(const urdf::Geometry& g, const std::string& where) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      if (!(std::isfinite(b.dim.x) && std::isfinite(b.dim.y) && std::isfinite(b.dim.z) && b.dim.x > 0 && b.dim.y > 0 &&
            b.dim.z > 0)) {
        throw InputError(where + " <box size=\"" + fmt(b.dim.x) + " " + fmt(b.dim.y) + " " + fmt(b.dim.z) +
                         "\">: all three sizes must be positive numbers of metres");
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      check_size(c.radius, where, "cylinder", "radius");
      check_size(c.length, where, "cylinder", "length");
      break;
    }
    case urdf::Geometry::SPHERE:
      check_size(static_cast<const urdf::Sphere&>(g).radius, where, "sphere", "radius");
      break;
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      if (!finite(m.scale) || m.scale.x == 0 || m.scale.y == 0 || m.scale.z == 0) {
        throw InputError(where + " <mesh scale=\"" + fmt(m.scale.x) + " " + fmt(m.scale.y) + " " + fmt(m.scale.z) +
                         "\">: the scale factors must be finite and non-zero");
      }
      break;
    }
  }
}

// a link's <inertial>: mass in (0, kMaxLinkMassKg], inertia positive definite and physically possible
void check_inertial(const urdf::Inertial& in, const std::string& where) {
  check_pose(in.origin, where + " <inertial>");
  if (!(std::isfinite(in.mass) && in.mass > 0 && in.mass <= kMaxLinkMassKg)) {
    throw InputError(where + " <inertial><mass value=\"" + fmt(in.mass) + "\">: the mass must be a positive number "
                     "of kilograms, at most " + fmt(kMaxLinkMassKg));
  }
  const std::string inertia = where + " <inertial><inertia ixx=\"" + fmt(in.ixx) + "\" iyy=\"" + fmt(in.iyy) +
                              "\" izz=\"" + fmt(in.izz) + "\" ixy=\"" + fmt(in.ixy) + "\" ixz=\"" + fmt(in.ixz) +
                              "\" iyz=\"" + fmt(in.iyz) + "\">";
  for (double v : {in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz}) {
    if (!std::isfinite(v)) throw InputError(inertia + ": every entry must be a finite number [kg m^2]");
  }
  if (!(in.ixx > 0 && in.iyy > 0 && in.izz > 0)) {
    throw InputError(inertia + ": the diagonal (ixx, iyy, izz) must be positive; a rigid body has positive moments "
                     "of inertia about every axis");
  }
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(i).eigenvalues();  // ascending
  if (!(moments[0] > 0)) {
    throw InputError(inertia + ": not positive definite (principal moments " + fmt(moments[0]) + ", " +
                     fmt(moments[1]) + ", " + fmt(moments[2]) + "); the products of inertia are too large for "
                     "the diagonal");
  }
  if (moments[0] + moments[1] < moments[2] * (1 - 1e-9)) {
    throw InputError(inertia + ": the principal moments " + fmt(moments[0]) + ", " + fmt(moments[1]) + ", " +
                     fmt(moments[2]) + " break the triangle inequality (the two smaller must add up to at least "
                     "the largest), so no rigid body has them");
  }
  if (std::sqrt(moments[2] / in.mass) > kMaxGyrationRadiusM) {
    throw InputError(inertia + ": a largest principal moment of " + fmt(moments[2]) + " kg m^2 for " + fmt(in.mass) +
                     " kg puts the mass " + fmt(std::sqrt(moments[2] / in.mass)) + " m from its centre on average "
                     "(at most " + fmt(kMaxGyrationRadiusM) + " m for a mobile robot); check the units");
  }
}

// every link's and joint's numbers; the wheels' limits are checked once the wheels are known
void check_values(const urdf::ModelInterface& model, const std::string& file) {
  for (const auto& [name, link] : model.links_) {
    const std::string where = file + ": link '" + name + "'";
    if (link->inertial) check_inertial(*link->inertial, where);
    for (std::size_t k = 0; k < link->visual_array.size(); ++k) {
      const auto& v = link->visual_array[k];
      if (!v) continue;
      const std::string at = where + " <visual> " + std::to_string(k + 1);
      check_pose(v->origin, at);
      if (v->geometry) check_geometry(*v->geometry, at);
    }
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& c = link->collision_array[k];
      if (!c) continue;
      const std::string at = where + " <collision> " + std::to_string(k + 1);
      check_pose(c->origin, at);
      if (c->geometry) check_geometry(*c->geometry, at);
    }
  }
  for (const auto& [name, joint] : model.joints_) {
    const std::string where = file + ": joint '" + name + "'";
    check_pose(joint->parent_to_joint_origin_transform, where);
    if (!finite(joint->axis)) throw InputError(where + " <axis>: xyz must be finite numbers");
    if (const auto& l = joint->limits) {
      const std::string at = where + " <limit lower=\"" + fmt(l->lower) + "\" upper=\"" + fmt(l->upper) +
                             "\" velocity=\"" + fmt(l->velocity) + "\" effort=\"" + fmt(l->effort) + "\">";
      if (!std::isfinite(l->lower) || !std::isfinite(l->upper) || !std::isfinite(l->velocity) ||
          !std::isfinite(l->effort)) {
        throw InputError(at + ": every limit must be a finite number");
      }
      if (l->velocity < 0) throw InputError(at + ": velocity is a speed limit and cannot be negative [rad/s]");
      if (l->effort < 0) throw InputError(at + ": effort is a torque limit and cannot be negative [N m]");
    }
    if (const auto& d = joint->dynamics) {
      if (!(std::isfinite(d->damping) && std::isfinite(d->friction) && d->damping >= 0 && d->friction >= 0)) {
        throw InputError(where + " <dynamics damping=\"" + fmt(d->damping) + "\" friction=\"" + fmt(d->friction) +
                         "\">: damping and friction must be finite and not negative");
      }
    }
  }
}

// points on the surface of a collision or visual shape, in the frame `t` maps the shape frame into
struct ShapeSampler {
  const std::string& file;
  const std::string& base_dir;
  const PackagePath& packages;

  // `element` names the shape in messages, e.g. "link 'base_link' <collision> 1"
  std::vector<Eigen::Vector3d> points(const urdf::Geometry& g, const Eigen::Isometry3d& t,
                                      const std::string& element) const {
    std::vector<Eigen::Vector3d> out;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        for (int i = 0; i < 8; ++i) {
          out.push_back(t * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * b.dim.x, (i & 2 ? 0.5 : -0.5) * b.dim.y,
                                            (i & 4 ? 0.5 : -0.5) * b.dim.z));
        }
        break;
      }
      case urdf::Geometry::CYLINDER: {
        // a polygon circumscribing each end circle keeps the extents conservative
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        const int n = 32;
        const double r = c.radius / std::cos(M_PI / n);
        for (int i = 0; i < n; ++i) {
          const double a = 2 * M_PI * i / n;
          for (double z : {-0.5 * c.length, 0.5 * c.length}) {
            out.push_back(t * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z));
          }
        }
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        for (int axis = 0; axis < 3; ++axis) {
          for (double sign : {-1.0, 1.0}) {
            Eigen::Vector3d p = Eigen::Vector3d::Zero();
            p[axis] = sign * s.radius;
            out.push_back(t.translation() + p);  // a sphere's extents do not rotate
          }
        }
        // diagonal directions in the plane, for the radial extent
        const Eigen::Vector3d c = t.translation();
        const Eigen::Vector2d dir = c.head<2>().norm() > 1e-12 ? Eigen::Vector2d(c.head<2>().normalized())
                                                               : Eigen::Vector2d(1, 0);
        out.push_back(c + s.radius * Eigen::Vector3d(dir.x(), dir.y(), 0));
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        const std::string context = file + ": " + element;
        const std::string path = packages.resolve(m.filename, base_dir, context);
        MeshImportOptions opt;
        opt.scale = to_vec(m.scale);
        TriangleMesh mesh;
        try {
          mesh = import_mesh(path, opt);
        } catch (const InputError& e) {
          throw InputError(context + ": " + e.what());
        }
        for (const auto& v : mesh.vertices) out.push_back(t * v.cast<double>());
        break;
      }
    }
    return out;
  }
};

// inertia of a link's <inertial> about its COM, in the frame `t` maps the link frame into
MassProperties link_mass(const urdf::Inertial& in, const Eigen::Isometry3d& t) {
  MassProperties mp;
  mp.mass_kg = in.mass;
  const Eigen::Isometry3d t_com = t * to_isometry(in.origin);
  mp.com = t_com.translation();
  Eigen::Matrix3d i_local;
  i_local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  mp.inertia = t_com.linear() * i_local * t_com.linear().transpose();
  return mp;
}

// sum of mass properties (parallel-axis theorem)
MassProperties combine(const std::vector<MassProperties>& parts) {
  MassProperties total;
  for (const auto& p : parts) total.mass_kg += p.mass_kg;
  if (total.mass_kg <= 0) return total;
  for (const auto& p : parts) total.com += p.mass_kg * p.com;
  total.com /= total.mass_kg;
  for (const auto& p : parts) {
    const Eigen::Vector3d d = p.com - total.com;
    total.inertia += p.inertia + p.mass_kg * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

VisualShape make_visual(const urdf::Visual& v, const Eigen::Isometry3d& t_body_link, const std::string& link,
                        const std::string& file, const std::string& base_dir, const PackagePath& packages) {
  VisualShape s;
  s.link = link;
  s.pose = t_body_link * to_isometry(v.origin);
  if (v.material) s.rgba = {v.material->color.r, v.material->color.g, v.material->color.b, v.material->color.a};
  const urdf::Geometry& g = *v.geometry;
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.type = ShapeType::kBox;
      s.size = {b.dim.x, b.dim.y, b.dim.z};
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      s.type = ShapeType::kCylinder;
      s.size = {c.radius, c.length, 0};
      break;
    }
    case urdf::Geometry::SPHERE: {
      s.type = ShapeType::kSphere;
      s.size = {static_cast<const urdf::Sphere&>(g).radius, 0, 0};
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      s.type = ShapeType::kMesh;
      s.mesh_path = packages.resolve(m.filename, base_dir, file + ": link '" + link + "'");
      s.mesh_scale = to_vec(m.scale);
      break;
    }
  }
  return s;
}

}  // namespace

DiffDriveRobot parse_diffdrive_urdf(const std::string& xml, const std::string& file, const std::string& base_dir,
                                    const RobotLoadOptions& options) {
  // xacro must be expanded first: urdfdom does not evaluate macros or ${} expressions
  const std::string plain = strip_comments(xml);
  if (plain.find("<xacro:") != std::string::npos || plain.find("${") != std::string::npos ||
      plain.find("$(") != std::string::npos) {
    throw InputError(file + ": this is xacro input (xacro macros or ${...}/$(...) substitutions), not plain URDF; "
                     "expand it with xacro first, e.g. `xacro " + fs::path(file).filename().string() +
                     " > robot.urdf`, and load the result");
  }
  // any error urdfdom reports is fatal, even when it hands back a model
  UrdfdomMessages messages;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf_capturing(xml, messages);
  // urdfdom's links hold their children by shared_ptr, so joints closing a loop (refused below) make a
  // cycle that would outlive the model: the children are let go when this function is done with it
  struct LinkCycleBreaker {
    const urdf::ModelInterfaceSharedPtr& model;
    ~LinkCycleBreaker() {
      if (!model) return;
      for (auto& entry : model->links_) {
        entry.second->child_links.clear();
        entry.second->child_joints.clear();
      }
    }
  } const break_cycles{model};
  if (!messages.errors.empty()) {
    std::string text;
    for (const auto& e : messages.errors) text += (text.empty() ? "" : "; ") + e;
    throw InputError(file + ": not a valid URDF, urdfdom reports: " + text +
                     (model ? " (urdfdom would go on without that element)" : "") + "; fix the element it names");
  }
  if (!model || !model->getRoot()) {
    throw InputError(file + ": not a valid URDF (urdfdom rejected it); a plain URDF has one <robot> with <link> and "
                     "<joint> elements forming a tree");
  }
  check_values(*model, file);

  // every link's pose in the root frame, and the joint above it
  std::map<std::string, Eigen::Isometry3d> t_root;
  std::map<std::string, urdf::JointConstSharedPtr> joint_above;
  std::function<void(const urdf::LinkConstSharedPtr&, const Eigen::Isometry3d&)> walk =
      [&](const urdf::LinkConstSharedPtr& link, const Eigen::Isometry3d& t) {
        t_root[link->name] = t;
        for (const auto& j : link->child_joints) {
          const auto child = model->getLink(j->child_link_name);
          joint_above[child->name] = j;
          walk(child, t * to_isometry(j->parent_to_joint_origin_transform));
        }
      };
  walk(model->getRoot(), Eigen::Isometry3d::Identity());
  // urdfdom accepts joints that close a loop away from the root (a link below its own child): such links
  // are not reached from the root and have no pose
  for (const auto& [name, link] : model->links_) {
    if (t_root.count(name) == 0) {
      throw InputError(file + ": link '" + name + "' is not connected to the root link '" + model->getRoot()->name +
                       "' (its joints form a loop or a separate tree); every link must hang below the root "
                       "through one chain of joints");
    }
  }

  // the wheels: continuous joints not on caster links
  std::vector<urdf::JointConstSharedPtr> wheels;
  std::string continuous_names;
  for (const auto& [name, joint] : model->joints_) {
    if (joint->type != urdf::Joint::CONTINUOUS) continue;
    if (lower(joint->child_link_name).find("caster") != std::string::npos) continue;
    wheels.push_back(joint);
    continuous_names += (continuous_names.empty() ? "" : ", ") + name;
  }
  if (wheels.size() != 2) {
    throw InputError(file + ": a differential-drive robot needs exactly two continuous wheel joints, found " +
                     std::to_string(wheels.size()) + (continuous_names.empty() ? "" : " (" + continuous_names + ")") +
                     "; give each driven wheel a <joint type=\"continuous\"> with its axle as <axis>");
  }

  const ShapeSampler sampler{file, base_dir, options.packages};
  DiffDriveRobot robot;
  robot.name = model->getName();
  robot.urdf_path = file;
  robot.warnings = messages.warnings;

  // wheel centres, axes and radii in the root frame
  struct WheelInRoot {
    urdf::JointConstSharedPtr joint;
    Eigen::Vector3d center, axis;
    double radius = 0, width = 0;
  };
  std::vector<WheelInRoot> w(2);
  for (int i = 0; i < 2; ++i) {
    w[i].joint = wheels[i];
    const std::string& link_name = wheels[i]->child_link_name;
    const Eigen::Isometry3d& t = t_root.at(link_name);
    w[i].center = t.translation();
    const Eigen::Vector3d axis_link = to_vec(wheels[i]->axis);
    if (axis_link.norm() < 1e-9) {
      throw InputError(file + ": wheel joint '" + wheels[i]->name + "' has a zero <axis>; give the axle direction");
    }
    w[i].axis = t.linear() * axis_link.normalized();
    // the radius from a cylinder along the axle or a sphere
    const auto link = model->getLink(link_name);
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      const Eigen::Isometry3d tc = t * to_isometry(c->origin);
      if (c->geometry->type == urdf::Geometry::CYLINDER) {
        const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
        if (std::abs((tc.linear() * Eigen::Vector3d::UnitZ()).dot(w[i].axis)) > 0.99) {
          w[i].radius = cyl.radius;
          w[i].width = cyl.length;
          break;
        }
      } else if (c->geometry->type == urdf::Geometry::SPHERE) {
        w[i].radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
        w[i].width = 0.4 * w[i].radius;
        break;
      }
    }
    if (w[i].radius <= 0) {
      throw InputError(file + ": wheel link '" + link_name + "' has no <collision> cylinder along its joint axis (nor "
                       "a sphere); one gives the wheel radius");
    }
  }

  // a common horizontal axle along the root's y axis
  for (int i = 0; i < 2; ++i) {
    if (std::abs(w[i].axis.y()) < 0.999) {
      throw InputError(file + ": wheel joint '" + w[i].joint->name + "' turns about (" +
                       std::to_string(w[i].axis.x()) + ", " + std::to_string(w[i].axis.y()) + ", " +
                       std::to_string(w[i].axis.z()) + ") in the root link's frame; both wheel axles must lie "
                       "along the root link's y axis (x forward, z up)");
    }
  }
  if (w[0].center.y() < w[1].center.y()) std::swap(w[0], w[1]);  // w[0] is the left wheel
  const double track = w[0].center.y() - w[1].center.y();
  if (track <= 1e-6) {
    throw InputError(file + ": the wheels '" + w[0].joint->name + "' and '" + w[1].joint->name +
                     "' sit at the same y; a differential drive needs them apart along the axle");
  }
  if (std::abs(w[0].center.x() - w[1].center.x()) > 0.01 || std::abs(w[0].center.z() - w[1].center.z()) > 0.01 ||
      std::abs(w[0].radius - w[1].radius) > 0.005) {
    throw InputError(file + ": the wheels '" + w[0].joint->name + "' and '" + w[1].joint->name +
                     "' are not on one axle (their centres differ in x or z by more than 1 cm, or their radii "
                     "by more than 5 mm)");
  }

  // frame B below the axle midpoint
  robot.wheel_radius_m = 0.5 * (w[0].radius + w[1].radius);
  robot.track_width_m = track;
  const Eigen::Vector3d mid = 0.5 * (w[0].center + w[1].center);
  Eigen::Isometry3d t_b_root = Eigen::Isometry3d::Identity();
  t_b_root.translation() = -Eigen::Vector3d(mid.x(), mid.y(), mid.z() - robot.wheel_radius_m);
  robot.root_in_B = t_b_root;

  // the body each link rides on: a wheel, or the base
  auto body_of = [&](std::string link) -> int {
    while (true) {
      for (int i = 0; i < 2; ++i) {
        if (link == w[i].joint->child_link_name) return i;
      }
      const auto it = joint_above.find(link);
      if (it == joint_above.end()) return -1;
      link = it->second->parent_link_name;
    }
  };

  // wheels: frames, axes with the sign that drives forward, limits
  Wheel* wheel_out[2] = {&robot.left, &robot.right};
  for (int i = 0; i < 2; ++i) {
    Wheel& out = *wheel_out[i];
    out.joint = w[i].joint->name;
    out.link = w[i].joint->child_link_name;
    out.pose_B = t_b_root * t_root.at(out.link);
    out.radius_m = w[i].radius;
    out.width_m = w[i].width;
    // rolling: v = omega r (axis x z); a positive rate must move the robot along +x
    const double sign = w[i].axis.y() > 0 ? 1.0 : -1.0;
    out.axis_W = sign * to_vec(w[i].joint->axis).normalized();
    if (const auto& l = w[i].joint->limits) {
      // a wheel's limit: a positive speed (not "no limit"), an effort of 0 for no torque limit
      if (!(l->velocity > 0)) {
        throw InputError(file + ": joint '" + out.joint + "' <limit velocity=\"" + fmt(l->velocity) +
                         "\">: a wheel's velocity limit must be positive [rad/s]; omit <limit> to use the fallback "
                         "(--wheel-speed-limit)");
      }
      out.speed_limit_radps = l->velocity;
      out.effort_limit_nm = l->effort;
    }
  }

  // wheel speed limit: the URDF's, else the fallback
  double limit = 0;
  for (const Wheel* wh : wheel_out) {
    if (wh->speed_limit_radps > 0) limit = limit > 0 ? std::min(limit, wh->speed_limit_radps) : wh->speed_limit_radps;
  }
  if (limit <= 0) limit = options.fallback_wheel_speed_radps;
  if (limit <= 0) {
    throw InputError(file + ": the wheel joints '" + robot.left.joint + "' and '" + robot.right.joint +
                     "' give no <limit velocity=\"...\"> [rad/s]; add one, or pass a fallback (--wheel-speed-limit)");
  }
  robot.wheel_speed_limit_radps = limit;
  robot.wheel_torque_limit_nm = std::min(robot.left.effort_limit_nm, robot.right.effort_limit_nm);
  if (robot.wheel_torque_limit_nm <= 0) robot.wheel_torque_limit_nm = 0;
  robot.max_accel_mps2 = options.max_accel_mps2;

  // links: visuals, mass, footprint and height
  std::vector<MassProperties> base_parts, wheel_parts[2];
  double footprint = 0, height = 0;
  bool any_collision = false;
  std::vector<std::string> caster_links;
  for (const auto& [name, link] : model->links_) {
    const int body = body_of(name);
    const Eigen::Isometry3d t_b_link = t_b_root * t_root.at(name);
    const Eigen::Isometry3d t_body_link =
        body < 0 ? t_b_link : Eigen::Isometry3d(wheel_out[body]->pose_B.inverse() * t_b_link);

    // visuals
    for (std::size_t k = 0; k < link->visual_array.size(); ++k) {
      const auto& v = link->visual_array[k];
      if (!v || !v->geometry) continue;
      VisualShape s = make_visual(*v, t_body_link, name, file, base_dir, options.packages);
      s.source = file + ": link '" + name + "' <visual> " + std::to_string(k + 1);
      (body < 0 ? robot.base_visuals : wheel_out[body]->visuals).push_back(std::move(s));
    }
    // mass
    if (link->inertial) {
      MassProperties mp = link_mass(*link->inertial, t_body_link);
      (body < 0 ? base_parts : wheel_parts[body]).push_back(mp);
      robot.mass_kg += mp.mass_kg;
    }
    // extents of the collision shapes
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& c = link->collision_array[k];
      if (!c || !c->geometry) continue;
      any_collision = true;
      const std::string element = "link '" + name + "' <collision> " + std::to_string(k + 1);
      for (const auto& p : sampler.points(*c->geometry, t_b_link * to_isometry(c->origin), element)) {
        footprint = std::max(footprint, p.head<2>().norm());
        height = std::max(height, p.z());
      }
    }
    // every link named *caster* with a collision shape is a caster
    if (lower(name).find("caster") != std::string::npos && !link->collision_array.empty() && link->collision_array.front() &&
        link->collision_array.front()->geometry) {
      caster_links.push_back(name);
    }
  }
  if (!any_collision) {
    throw InputError(file + ": no link has a <collision> shape; the footprint comes from the collision shapes");
  }
  robot.footprint_radius_m = footprint;
  robot.height_m = height;
  robot.base_mass = combine(base_parts);
  robot.left.mass = combine(wheel_parts[0]);
  robot.right.mass = combine(wheel_parts[1]);
  if (robot.base_mass.mass_kg <= 0 || robot.left.mass.mass_kg <= 0 || robot.right.mass.mass_kg <= 0) {
    throw InputError(file + ": the base and both wheels need <inertial> with a positive <mass> (found base " +
                     std::to_string(robot.base_mass.mass_kg) + " kg, wheels " +
                     std::to_string(robot.left.mass.mass_kg) + " and " + std::to_string(robot.right.mass.mass_kg) +
                     " kg)");
  }

  // the casters: each a sphere touching the floor below its link's first collision shape
  if (caster_links.empty()) {
    throw InputError(file + ": no caster; add a link whose name contains 'caster' with a <collision> shape (a sphere "
                     "is best) where the robot rests on the floor besides its wheels");
  }
  for (const std::string& caster_link : caster_links) {
    const auto link = model->getLink(caster_link);
    const auto& c = link->collision_array.front();
    const Eigen::Isometry3d t_b_c = t_b_root * t_root.at(caster_link) * to_isometry(c->origin);
    double radius = 0;
    if (c->geometry->type == urdf::Geometry::SPHERE) {
      radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
    } else {
      // half the smallest extent of its shape
      const auto pts = sampler.points(*c->geometry, t_b_c, "link '" + caster_link + "' <collision> 1");
      Eigen::Vector3d lo = pts.front(), hi = pts.front();
      for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      radius = 0.5 * (hi - lo).minCoeff();
    }
    Caster caster;
    caster.link = caster_link;
    caster.radius_m = std::clamp(radius, 0.005, robot.wheel_radius_m);
    caster.center_B = Eigen::Vector3d(t_b_c.translation().x(), t_b_c.translation().y(), caster.radius_m);
    if (std::abs(caster.center_B.x()) < 0.2 * robot.wheel_radius_m) {
      throw InputError(file + ": caster link '" + caster_link + "' sits on the wheel axle; it must lie in front of or "
                       "behind the wheels so the robot rests on three points");
    }
    robot.casters.push_back(caster);
  }
  return robot;
}

DiffDriveRobot load_diffdrive_urdf(const std::string& path, const RobotLoadOptions& options) {
  reject_non_regular_file(path, "robot description");
  std::ifstream in(path);
  if (!in) {
    throw InputError("robot description '" + path + "' does not exist or cannot be read; give a plain URDF file");
  }
  if (path.size() >= 6 && lower(path.substr(path.size() - 6)) == ".xacro") {
    throw InputError(path + ": xacro files must be expanded first: run `xacro " + fs::path(path).filename().string() +
                     " > robot.urdf` and load robot.urdf");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_diffdrive_urdf(ss.str(), path, fs::path(path).parent_path().string(), options);
}

std::string default_robot_urdf() { return (fs::path(models_dir()) / "diffdrive" / "urdf" / "diffdrive.urdf").string(); }

}  // namespace aplnav::models
