// World + robot -> MJCF.
#include "sim/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <Eigen/Geometry>

#include "sim/mujoco_handles.h"
#include "worlds/errors.h"

namespace aplnav::sim {
namespace fs = std::filesystem;
using models::DiffDriveRobot;
using models::ShapeType;
using models::TriangleMesh;
using models::VisualShape;

namespace {

// numbers as MJCF attributes: shortest round-trip-ish text
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string rgba(const std::array<double, 4>& c) {
  return num(c[0]) + " " + num(c[1]) + " " + num(c[2]) + " " + num(c[3]);
}
std::string rgba(const Eigen::Vector4d& c) { return rgba(std::array<double, 4>{c[0], c[1], c[2], c[3]}); }

// XML attribute text
std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::array<double, 4> area_colour(AreaKind kind) {
  switch (kind) {
    case AreaKind::kHighPedestrianTraffic: return {0.95, 0.75, 0.20, 0.35};
    case AreaKind::kLoadingDock: return {0.30, 0.45, 0.90, 0.35};
    case AreaKind::kStorage: return {0.55, 0.40, 0.25, 0.30};
    case AreaKind::kRobotParkingCharging: return {0.20, 0.75, 0.75, 0.35};
    case AreaKind::kHumanWorkArea: return {0.90, 0.45, 0.60, 0.35};
    case AreaKind::kHumanBreakArea: return {0.60, 0.85, 0.40, 0.35};
    case AreaKind::kAssemblyLine: return {0.45, 0.45, 0.50, 0.55};
  }
  return {0.5, 0.5, 0.5, 0.3};
}

bool is_axis_aligned_rectangle(const Polygon& p) {
  if (p.points.size() != 4) return false;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec2 d = p.points[(i + 1) % 4] - p.points[i];
    if (std::abs(d.x()) > 1e-9 && std::abs(d.y()) > 1e-9) return false;
  }
  return p.area() > 0;
}

// a line's provenance: a trailing comment naming the input the element was made from, which
// load_mjcf (sim/mujoco_handles.h) puts in place of the generated names when MuJoCo refuses the line
std::string from(const std::string& source) {
  if (source.empty()) return "";
  std::string text = source;
  for (auto at = text.find("--"); at != std::string::npos; at = text.find("--", at)) text.replace(at, 2, "- ");
  return "  <!-- " + std::string(kSourceMarker) + text + " -->";
}

// converted meshes in out_dir/meshes, reused when the same source and scale were converted before
class MeshCache {
 public:
  explicit MeshCache(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }

  // the STL files (relative to dir) for a source mesh
  std::vector<std::string> get(const std::string& source, const Eigen::Vector3d& scale) {
    // key: path, size, modification time and scale
    std::error_code ec;
    const auto size = fs::file_size(source, ec);
    const auto mtime = fs::last_write_time(source, ec).time_since_epoch().count();
    std::ostringstream key;
    key << fs::absolute(source).string() << '|' << size << '|' << mtime << '|' << scale.x() << ',' << scale.y()
        << ',' << scale.z();
    char hash[20];
    std::snprintf(hash, sizeof hash, "%016zx", std::hash<std::string>{}(key.str()));
    const std::string stem = fs::path(source).stem().string() + "_" + hash;

    // reuse stem.stl or stem_0.stl, stem_1.stl, ...
    std::vector<std::string> names;
    if (fs::exists(fs::path(dir_) / (stem + ".stl"))) {
      names.push_back(stem + ".stl");
    } else {
      for (int i = 0; fs::exists(fs::path(dir_) / (stem + "_" + std::to_string(i) + ".stl")); ++i) {
        names.push_back(stem + "_" + std::to_string(i) + ".stl");
      }
    }
    if (!names.empty()) return names;
    models::MeshImportOptions opt;
    opt.scale = scale;
    for (const auto& p : models::convert_to_stl(source, opt, dir_, stem)) names.push_back(fs::path(p).filename().string());
    return names;
  }

  // a generated mesh, written under a given name
  std::string put(const TriangleMesh& mesh, const std::string& name) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    models::write_binary_stl(mesh, (fs::path(dir_) / name).string());
    return name;
  }

 private:
  std::string dir_;
};

// MJCF text under construction: assets and bodies collected separately
struct Mjcf {
  std::ostringstream assets;
  std::ostringstream world;
  std::vector<std::string> obstacles;  // names of the geoms the chassis may hit
  int mesh_count = 0;

  // `source` (may be empty) is what the mesh was made from, for MuJoCo's messages (see from())
  std::string add_mesh_asset(const std::string& file, const std::string& source = "") {
    const std::string name = "mesh_" + std::to_string(mesh_count++);
    assets << "    <mesh name=\"" << name << "\" file=\"" << esc(file) << "\"/>" << from(source) << "\n";
    return name;
  }
};

// a visual of the robot as geoms (mesh parts or a primitive), each line naming its URDF element
void emit_visual(Mjcf& x, MeshCache& cache, const VisualShape& s, const std::string& indent) {
  const std::string common = " pos=\"" + vec(s.pose.translation()) + "\" quat=\"" + quat(s.pose.linear()) +
                             "\" rgba=\"" + rgba(s.rgba) + "\" contype=\"0\" conaffinity=\"0\" group=\"1\"";
  const std::string source = s.source.empty() ? "link '" + s.link + "' <visual>" : s.source;
  switch (s.type) {
    case ShapeType::kBox:
      x.world << indent << "<geom type=\"box\" size=\"" << vec(0.5 * s.size) << "\"" << common << "/>" << from(source)
              << "\n";
      break;
    case ShapeType::kCylinder:
      x.world << indent << "<geom type=\"cylinder\" size=\"" << num(s.size.x()) << " " << num(0.5 * s.size.y())
              << "\"" << common << "/>" << from(source) << "\n";
      break;
    case ShapeType::kSphere:
      x.world << indent << "<geom type=\"sphere\" size=\"" << num(s.size.x()) << "\"" << common << "/>"
              << from(source) << "\n";
      break;
    case ShapeType::kMesh: {
      std::vector<std::string> files;
      try {
        files = cache.get(s.mesh_path, s.mesh_scale);
      } catch (const InputError& e) {
        throw InputError(source + ": " + e.what());
      }
      const std::string mesh_source = source + " (mesh '" + s.mesh_path + "')";
      for (const auto& file : files) {
        const std::string name = x.add_mesh_asset(file, mesh_source);
        x.world << indent << "<geom type=\"mesh\" mesh=\"" << name << "\"" << common << "/>" << from(mesh_source)
                << "\n";
      }
      break;
    }
  }
}

std::string inertial(const models::MassProperties& mp) {
  const Eigen::Matrix3d& i = mp.inertia;
  return "<inertial pos=\"" + vec(mp.com) + "\" mass=\"" + num(mp.mass_kg) + "\" fullinertia=\"" + num(i(0, 0)) + " " +
         num(i(1, 1)) + " " + num(i(2, 2)) + " " + num(i(0, 1)) + " " + num(i(0, 2)) + " " + num(i(1, 2)) + "\"/>";
}

// a flat polygon: a box when it is an axis-aligned rectangle, else a prism mesh
void emit_polygon(Mjcf& x, MeshCache& cache, const std::string& name, const Polygon& polygon,
                  const std::array<double, 4>& colour, double z_top, int group) {
  const double thickness = 0.002;
  if (is_axis_aligned_rectangle(polygon)) {
    const Vec2 lo = polygon.min_corner(), hi = polygon.max_corner();
    const Vec2 c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    x.world << "    <geom name=\"" << esc(name) << "\" type=\"box\" pos=\"" << num(c.x()) << " " << num(c.y()) << " "
            << num(z_top - 0.5 * thickness) << "\" size=\"" << num(h.x()) << " " << num(h.y()) << " "
            << num(0.5 * thickness) << "\" rgba=\"" << rgba(colour) << "\" contype=\"0\" conaffinity=\"0\" group=\""
            << group << "\"/>\n";
    return;
  }
  const std::string file = cache.put(polygon_prism(polygon, z_top - thickness, z_top), "poly_" + std::to_string(x.mesh_count) + ".stl");
  const std::string mesh = x.add_mesh_asset(file);
  x.world << "    <geom name=\"" << esc(name) << "\" type=\"mesh\" mesh=\"" << mesh << "\" rgba=\"" << rgba(colour)
          << "\" contype=\"0\" conaffinity=\"0\" group=\"" << group << "\"/>\n";
}

}  // namespace

Polygon arrow_outline(const Vec2& centre, const Vec2& dir, double length) {
  // shaft half the length, head the other half, in the arrow's frame (x along dir)
  const Vec2 u = dir.normalized(), n(-u.y(), u.x());
  const double l = 0.5 * length, shaft = 0.08 * length, head = 0.22 * length;
  const std::vector<Vec2> local = {{-l, -shaft}, {0, -shaft}, {0, -head}, {l, 0}, {0, head}, {0, shaft}, {-l, shaft}};
  Polygon p;
  for (const Vec2& q : local) p.points.push_back(centre + q.x() * u + q.y() * n);
  return p;
}

std::vector<CellRect> obstacle_rectangles(const World& world, double fill_radius_m, int* filled_cells) {
  const int w = world.grid.width(), h = world.grid.height();
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(w) * h, 0);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) blocked[static_cast<std::size_t>(iy) * w + ix] = world.obstacle(ix, iy) ? 1 : 0;
  }
  // free cells no disc of the radius can touch join the obstacles
  int filled = 0;
  if (fill_radius_m > 0.0) {
    const std::vector<std::uint8_t> reachable = disc_reachable_cells(w, h, world.grid.resolution(), blocked, fill_radius_m);
    for (std::size_t i = 0; i < blocked.size(); ++i) {
      if (!blocked[i] && !reachable[i]) {
        blocked[i] = 1;
        ++filled;
      }
    }
  }
  if (filled_cells) *filled_cells = filled;
  return merge_cells(w, h, [&](int ix, int iy) { return blocked[static_cast<std::size_t>(iy) * w + ix] != 0; });
}

TriangleMesh polygon_prism(const Polygon& polygon, double z0, double z1) {
  if (auto defect = polygon_defect(polygon)) throw InputError("cannot draw polygon: " + *defect);
  // counter-clockwise vertex order
  std::vector<Vec2> pts = polygon.points;
  if (polygon.signed_area() < 0) std::reverse(pts.begin(), pts.end());
  const int n = static_cast<int>(pts.size());
  TriangleMesh mesh;
  for (const auto& p : pts) mesh.vertices.emplace_back(float(p.x()), float(p.y()), float(z0));
  for (const auto& p : pts) mesh.vertices.emplace_back(float(p.x()), float(p.y()), float(z1));

  // ear clipping of the outline
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  auto cross = [](const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::vector<std::array<int, 3>> tris;
  while (idx.size() > 3) {
    bool clipped = false;
    const int m = static_cast<int>(idx.size());
    for (int k = 0; k < m; ++k) {
      const int a = idx[(k + m - 1) % m], b = idx[k], c = idx[(k + 1) % m];
      if (cross(pts[a], pts[b], pts[c]) <= 1e-12) continue;  // reflex or flat corner
      bool inside = false;
      for (int q : idx) {
        if (q == a || q == b || q == c) continue;
        if (cross(pts[a], pts[b], pts[q]) >= 0 && cross(pts[b], pts[c], pts[q]) >= 0 &&
            cross(pts[c], pts[a], pts[q]) >= 0) {
          inside = true;
          break;
        }
      }
      if (inside) continue;
      tris.push_back({a, b, c});
      idx.erase(idx.begin() + k);
      clipped = true;
      break;
    }
    if (!clipped) {
      // collinear leftovers: drop a flat vertex
      idx.erase(idx.begin());
    }
  }
  if (idx.size() == 3) tris.push_back({idx[0], idx[1], idx[2]});

  // bottom faces down, top faces up, sides outwards
  for (const auto& t : tris) {
    mesh.faces.push_back({t[0], t[2], t[1]});
    mesh.faces.push_back({n + t[0], n + t[1], n + t[2]});
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.faces.push_back({i, j, n + j});
    mesh.faces.push_back({i, n + j, n + i});
  }
  return mesh;
}

std::vector<double> obstacle_elevation(const World& world, double obstacle_height_m, double wall_height_m) {
  const int w = world.grid.width(), h = world.grid.height();
  const std::size_t cols = static_cast<std::size_t>(w) + 1;
  // the cells of rectangles touching the border are walls (as the boxes' rule)
  std::vector<std::uint8_t> wall(static_cast<std::size_t>(w) * h, 0);
  if (wall_height_m > 0) {
    for (const CellRect& r : obstacle_rectangles(world)) {
      if (r.ix0 != 0 && r.iy0 != 0 && r.ix1 != w - 1 && r.iy1 != h - 1) continue;
      for (int iy = r.iy0; iy <= r.iy1; ++iy) {
        for (int ix = r.ix0; ix <= r.ix1; ++ix) wall[static_cast<std::size_t>(iy) * w + ix] = 1;
      }
    }
  }
  const double top = std::max(obstacle_height_m, wall_height_m);
  std::vector<double> z(cols * (static_cast<std::size_t>(h) + 1), -kHeightFieldDepthFactor * top);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      if (!world.obstacle(ix, iy)) continue;
      const double hc = wall[static_cast<std::size_t>(iy) * w + ix] ? wall_height_m : obstacle_height_m;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          double& corner = z[(static_cast<std::size_t>(iy) + dy) * cols + ix + dx];
          corner = std::max(corner, hc);
        }
      }
    }
  }
  return z;
}

namespace {

// The grid as one hfield geom (ObstacleGeometry::kHeightField): its elevation in MuJoCo's binary format
// (int32 rows, int32 columns, float32 values row by row from -y) in out_dir/meshes, and the geom at the
// map's centre, turned with the map, its zero level kHeightFieldDepthFactor x the tallest obstacle below
// the floor. MuJoCo scales the values to 0..1 itself (lowest to highest), so they are written so.
// False (and nothing emitted) when no corner is free: MuJoCo scales the elevation from its lowest to
// its highest value, so a field all at the top would lie flat at the bottom; such a grid keeps its boxes.
bool emit_height_field(Mjcf& x, const World& world, const SceneOptions& options, const std::string& out_dir,
                       SceneInfo& info) {
  const OccupancyGrid& g = world.grid;
  const double wall_h = options.wall_height_m > 0 ? options.wall_height_m : options.obstacle_height_m;
  const std::vector<double> z = obstacle_elevation(world, options.obstacle_height_m, wall_h);
  const double top = std::max(options.obstacle_height_m, wall_h);
  const double depth = kHeightFieldDepthFactor * top;
  if (*std::min_element(z.begin(), z.end()) > -depth) return false;
  const std::int32_t rows = g.height() + 1, cols = g.width() + 1;
  std::vector<float> data(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) data[i] = static_cast<float>((z[i] + depth) / (top + depth));

  const fs::path dir = fs::path(out_dir) / "meshes";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create folder '" + dir.string() + "': " + ec.message());
  const fs::path file = dir / "obstacle_grid.bin";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(&rows), sizeof rows);
    out.write(reinterpret_cast<const char*>(&cols), sizeof cols);
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(float)));
    if (!out) throw InputError("cannot write '" + file.string() + "'");
  }

  const MapRect rect = g.rect();
  const Vec2 centre = rect.to_map(0.5 * rect.size);
  const std::string turn =
      rect.yaw_rad == 0.0 ? "" : " quat=\"" + quat(Eigen::Matrix3d(Eigen::AngleAxisd(rect.yaw_rad, Eigen::Vector3d::UnitZ()))) + "\"";
  x.assets << "    <hfield name=\"obstacle_grid\" file=\"obstacle_grid.bin\" size=\"" << num(0.5 * rect.size.x()) << " "
           << num(0.5 * rect.size.y()) << " " << num(top + depth) << " 0.1\"/>"
           << from(world.map.image_path + ": the occupancy grid") << "\n";
  x.world << "    <geom name=\"obstacle_grid\" type=\"hfield\" hfield=\"obstacle_grid\" pos=\"" << num(centre.x()) << " "
          << num(centre.y()) << " " << num(-depth) << "\"" << turn << " material=\"obstacle\" contype=\"0\" conaffinity=\""
          << kObstacleBit << "\" group=\"0\"/>\n";
  x.obstacles.push_back("obstacle_grid");
  info.height_field = true;
  info.height_field_rows = rows;
  info.height_field_cols = cols;
  info.height_field_dilation_m = std::sqrt(2.0) * g.resolution() / (kHeightFieldDepthFactor + 1.0);
  return true;
}

}  // namespace

std::string build_mjcf(const World& world, const DiffDriveRobot& robot, const SceneOptions& options,
                       const std::string& out_dir, SceneInfo* info_out) {
  SceneInfo info;
  info.mesh_dir = (fs::path(out_dir) / "meshes").string();
  MeshCache cache(info.mesh_dir);
  Mjcf x;
  const OccupancyGrid& g = world.grid;
  const double res = g.resolution();
  // the map's rectangle in the map frame: turned by the map's yaw about its origin, as are the floor
  // and every obstacle box
  const MapRect rect = g.rect();
  const Vec2 lo = g.origin(), hi = g.origin() + rect.size;  // sizes only
  const Vec2 centre = rect.to_map(0.5 * rect.size);
  const std::string turn =
      rect.yaw_rad == 0.0 ? "" : " quat=\"" + quat(Eigen::Matrix3d(Eigen::AngleAxisd(rect.yaw_rad, Eigen::Vector3d::UnitZ()))) + "\"";

  // floor: a plane touched by wheels and caster only
  x.world << "    <light name=\"sun\" directional=\"true\" castshadow=\"false\" pos=\"" << num(centre.x()) << " "
          << num(centre.y()) << " 40\" dir=\"0.2 0.3 -1\" diffuse=\"0.7 0.7 0.7\"/>\n";
  x.world << "    <geom name=\"floor\" type=\"plane\" pos=\"" << num(centre.x()) << " " << num(centre.y())
          << " 0\"" << turn << " size=\"" << num(0.5 * (hi.x() - lo.x()) + 2) << " " << num(0.5 * (hi.y() - lo.y()) + 2)
          << " 0.1\" material=\"floor\" contype=\"0\" conaffinity=\"" << kFloorBit << "\" group=\"0\"/>\n";
  ++info.static_geoms;

  // obstacles and walls: merged cell rectangles extruded to the obstacle or (on the border) wall height,
  // or on speckled scans one height field (ObstacleGeometry)
  std::vector<CellRect> rects =
      obstacle_rectangles(world, options.fill_unreachable ? robot.footprint_radius_m : 0.0, &info.filled_cells);
  const bool height_field =
      !rects.empty() && (options.obstacle_geometry == ObstacleGeometry::kHeightField ||
                         (options.obstacle_geometry == ObstacleGeometry::kAuto &&
                          static_cast<int>(rects.size()) > options.max_obstacle_boxes));
  if (height_field && emit_height_field(x, world, options, out_dir, info)) {
    rects.clear();
    info.filled_cells = 0;
  }
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const CellRect& r = rects[i];
    const bool wall = r.ix0 == 0 || r.iy0 == 0 || r.ix1 == g.width() - 1 || r.iy1 == g.height() - 1;
    const double h = wall && options.wall_height_m > 0 ? options.wall_height_m : options.obstacle_height_m;
    // the box in grid coordinates, its centre in the map frame (with yaw 0 exactly origin + grid coordinates)
    const Vec2 a = Vec2(r.ix0 * res, r.iy0 * res);
    const Vec2 b = Vec2((r.ix1 + 1) * res, (r.iy1 + 1) * res);
    const Vec2 c = rect.yaw_rad == 0.0 ? Vec2(0.5 * ((g.origin().x() + a.x()) + (g.origin().x() + b.x())),
                                              0.5 * ((g.origin().y() + a.y()) + (g.origin().y() + b.y())))
                                       : rect.to_map(0.5 * (a + b));
    x.world << "    <geom name=\"obstacle_" << i << "\" type=\"box\" pos=\"" << num(c.x()) << " "
            << num(c.y()) << " " << num(0.5 * h) << "\"" << turn << " size=\"" << num(0.5 * (b.x() - a.x())) << " "
            << num(0.5 * (b.y() - a.y())) << " " << num(0.5 * h)
            << "\" material=\"obstacle\" contype=\"0\" conaffinity=\"" << kObstacleBit << "\" group=\"0\"/>\n";
    x.obstacles.push_back("obstacle_" + std::to_string(i));
  }
  info.obstacle_boxes = static_cast<int>(rects.size());
  info.static_geoms += info.obstacle_boxes + (info.height_field ? 1 : 0);

  // areas: translucent floor patches, visual only
  if (options.area_geoms) {
    for (const Area& area : world.areas) {
      emit_polygon(x, cache, "area_" + area.id, area.polygon, area_colour(area.kind), 0.002, 2);
      ++info.area_geoms;
    }
  }
  // overlays (rules): above the areas; roads with arrows along their direction
  for (std::size_t i = 0; i < options.overlays.size(); ++i) {
    const Overlay& o = options.overlays[i];
    const std::string name = "overlay_" + std::to_string(i) + "_" + o.name;
    emit_polygon(x, cache, name, o.polygon, o.rgba, o.z_m, 2);
    ++info.overlay_geoms;
    if (o.direction.norm() < 1e-9) continue;
    // arrow length: half the polygon's extent along the direction, 0.5..4 m
    const Vec2 u = o.direction.normalized(), n(-u.y(), u.x());
    double lo_u = 1e300, hi_u = -1e300, lo_n = 1e300, hi_n = -1e300;
    for (const Vec2& p : o.polygon.points) {
      lo_u = std::min(lo_u, p.dot(u)), hi_u = std::max(hi_u, p.dot(u));
      lo_n = std::min(lo_n, p.dot(n)), hi_n = std::max(hi_n, p.dot(n));
    }
    const double length = std::clamp(0.5 * (hi_u - lo_u), 0.5, 4.0);
    const Vec2 c = o.polygon.centroid();
    const std::array<double, 4> colour{o.rgba[0] * 0.6, o.rgba[1] * 0.6, o.rgba[2] * 0.6, 0.9};
    if (!o.two_way) {
      emit_polygon(x, cache, name + "_arrow", arrow_outline(c, u, length), colour, o.z_m + 0.002, 2);
      ++info.overlay_geoms;
    } else {
      const double offset = std::min(0.25 * (hi_n - lo_n), 0.3 * length);
      emit_polygon(x, cache, name + "_arrow_fwd", arrow_outline(c - offset * n, u, length), colour, o.z_m + 0.002, 2);
      emit_polygon(x, cache, name + "_arrow_back", arrow_outline(c + offset * n, -u, length), colour, o.z_m + 0.002, 2);
      info.overlay_geoms += 2;
    }
  }
  info.static_geoms += info.area_geoms + info.overlay_geoms;

  // props: converted meshes; a colliding prop adds its bounding box as an obstacle
  if (options.props) {
    for (const Prop& p : load_props(world, options.packages)) {
      const Eigen::Matrix3d rot = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const std::string placement = " pos=\"" + vec(p.position) + "\" quat=\"" + quat(rot) + "\"";
      std::vector<std::string> files;
      try {
        files = cache.get(p.mesh_path, p.scale);
      } catch (const InputError& e) {
        throw InputError(world.world_yaml + ": prop '" + p.id + "': " + e.what());
      }
      for (std::size_t k = 0; k < files.size(); ++k) {
        const std::string mesh = x.add_mesh_asset(files[k], world.world_yaml + ": prop '" + p.id + "' (mesh '" +
                                                  p.mesh_path + "')");
        x.world << "    <geom name=\"prop_" << esc(p.id) << "_" << k << "\" type=\"mesh\" mesh=\"" << mesh << "\""
                << placement << " rgba=\"" << rgba(p.rgba) << "\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n";
        ++info.prop_geoms;
      }
      if (p.collide) {
        models::MeshImportOptions opt;
        opt.scale = p.scale;
        const TriangleMesh m = models::import_mesh(p.mesh_path, opt);
        const Eigen::Vector3d mn = m.min_corner().cast<double>(), mx = m.max_corner().cast<double>();
        // the box is centred on the mesh's bounds, rotated with the prop
        const Eigen::Vector3d c = p.position + rot * (0.5 * (mn + mx));
        x.world << "    <geom name=\"prop_" << esc(p.id) << "_box\" type=\"box\" pos=\"" << vec(c) << "\" quat=\""
                << quat(rot) << "\" size=\"" << vec(0.5 * (mx - mn)) << "\" contype=\"0\" conaffinity=\""
                << kObstacleBit << "\" rgba=\"0 0 0 0\" group=\"3\"/>\n";
        x.obstacles.push_back("prop_" + p.id + "_box");
        ++info.prop_geoms;
      }
    }
  }
  info.static_geoms += info.prop_geoms;

  // the robot: base with a free joint, chassis for obstacle contacts, casters, two hinge wheels; the
  // lines name the URDF elements they come from
  const std::string& urdf = robot.urdf_path;
  const Eigen::Vector3d start = options.robot_start;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(start.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double chassis_bottom = std::min(0.01, 0.25 * robot.wheel_radius_m);
  const double chassis_top = std::max(robot.height_m, chassis_bottom + 0.02);
  const std::string base_inertial = urdf + ": the <inertial>s of every link but the wheels (the base)";
  x.world << "    <body name=\"robot\" pos=\"" << num(start.x()) << " " << num(start.y()) << " 0\" quat=\"" << quat(yaw)
          << "\">" << from(base_inertial) << "\n";
  x.world << "      <freejoint name=\"robot_root\"/>\n";
  x.world << "      " << inertial(robot.base_mass) << from(base_inertial) << "\n";
  x.world << "      <geom name=\"robot_chassis\" type=\"cylinder\" size=\"" << num(robot.footprint_radius_m) << " "
          << num(0.5 * (chassis_top - chassis_bottom)) << "\" pos=\"0 0 " << num(0.5 * (chassis_top + chassis_bottom))
          << "\" contype=\"" << kObstacleBit << "\" conaffinity=\"0\" rgba=\"0.2 0.6 1 0.15\" group=\"3\"/>"
          << from(urdf + ": the <collision> shapes (footprint and height)") << "\n";
  for (std::size_t i = 0; i < robot.casters.size(); ++i) {
    const models::Caster& c = robot.casters[i];
    x.world << "      <geom name=\"robot_caster_" << i << "\" type=\"sphere\" size=\"" << num(c.radius_m) << "\" pos=\""
            << vec(c.center_B) << "\" condim=\"1\" priority=\"1\" contype=\"" << kFloorBit
            << "\" conaffinity=\"0\" rgba=\"0.3 0.3 0.3 1\" group=\"3\"/>"
            << from(urdf + ": link '" + c.link + "' <collision> 1 (caster)") << "\n";
  }
  for (const VisualShape& s : robot.base_visuals) emit_visual(x, cache, s, "      ");

  // wheel servo gain: effective inertia at the wheel over the time constant
  const double r = robot.wheel_radius_m;
  const double inertia_at_wheel = 0.5 * robot.mass_kg * r * r;
  const double kv = inertia_at_wheel / options.actuator_time_constant_s;
  const models::Wheel* wheels[2] = {&robot.left, &robot.right};
  const char* side[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const models::Wheel& w = *wheels[i];
    const std::string wheel_inertial = urdf + ": link '" + w.link + "' <inertial> (and any link fixed to it)";
    x.world << "      <body name=\"wheel_" << side[i] << "\" pos=\"" << vec(w.pose_B.translation()) << "\" quat=\""
            << quat(w.pose_B.linear()) << "\">" << from(wheel_inertial) << "\n";
    x.world << "        <joint name=\"wheel_" << side[i] << "\" type=\"hinge\" axis=\"" << vec(w.axis_W)
            << "\" damping=\"0.001\"/>" << from(urdf + ": joint '" + w.joint + "'") << "\n";
    x.world << "        " << inertial(w.mass) << from(wheel_inertial) << "\n";
    x.world << "        <geom name=\"wheel_" << side[i] << "_contact\" type=\"sphere\" size=\"" << num(w.radius_m)
            << "\" contype=\"" << kFloorBit << "\" conaffinity=\"0\" friction=\"1.2 0.01 0.001\" rgba=\"0.1 0.1 0.1 0.3\" group=\"3\"/>"
            << from(urdf + ": link '" + w.link + "' <collision> (wheel radius)") << "\n";
    for (const VisualShape& s : w.visuals) emit_visual(x, cache, s, "        ");
    x.world << "      </body>\n";
  }
  x.world << "    </body>\n";

  // assemble
  std::ostringstream out;
  out << "<!-- generated by aplnav from world '" << esc(world.name) << "' and robot '" << esc(robot.name)
      << "': floor, "
      << (info.height_field ? "the obstacle grid as one height field" : std::to_string(info.obstacle_boxes) + " obstacle boxes (merged grid cells)")
      << ", " << info.area_geoms
      << " areas, " << info.overlay_geoms << " overlays, " << info.prop_geoms << " prop geoms -->\n";
  out << "<mujoco model=\"" << esc(world.name) << "_" << esc(robot.name) << "\">\n";
  out << "  <compiler angle=\"radian\" meshdir=\"meshes\" autolimits=\"true\"/>\n";
  out << "  <option timestep=\"" << num(options.timestep_s) << "\" integrator=\"implicit\""
      << (options.predefined_pairs ? " collision=\"predefined\"" : "") << "/>\n";
  out << "  <statistic center=\"" << num(centre.x()) << " " << num(centre.y()) << " 0\" extent=\""
      << num(std::max(hi.x() - lo.x(), hi.y() - lo.y())) << "\"/>\n";
  out << "  <visual>\n    <global offwidth=\"1920\" offheight=\"1080\"/>\n    <quality shadowsize=\"2048\"/>\n"
         "    <map znear=\"0.01\" zfar=\"500\"/>\n  </visual>\n";
  out << "  <asset>\n";
  out << "    <texture name=\"floor\" type=\"2d\" builtin=\"checker\" rgb1=\"0.82 0.82 0.80\" rgb2=\"0.76 0.76 0.74\" "
         "width=\"64\" height=\"64\"/>\n";
  out << "    <material name=\"floor\" texture=\"floor\" texrepeat=\"" << num(0.5 * (hi.x() - lo.x()) + 2) << " "
      << num(0.5 * (hi.y() - lo.y()) + 2) << "\"/>\n";
  out << "    <material name=\"obstacle\" rgba=\"0.35 0.37 0.42 1\"/>\n";
  out << x.assets.str();
  out << "  </asset>\n";
  out << "  <worldbody>\n" << x.world.str() << "  </worldbody>\n";
  // the contact pairs: the same friction and condim the geoms' own attributes combine to
  if (options.predefined_pairs) {
    out << "  <contact>\n";
    for (const char* wheel : {"wheel_left_contact", "wheel_right_contact"}) {
      out << "    <pair geom1=\"floor\" geom2=\"" << wheel << "\" condim=\"3\" friction=\"1.2 1.2 0.01 0.001 0.001\"/>\n";
    }
    for (std::size_t i = 0; i < robot.casters.size(); ++i) {
      out << "    <pair geom1=\"floor\" geom2=\"robot_caster_" << i << "\" condim=\"1\"/>\n";
    }
    for (const auto& name : x.obstacles) {
      out << "    <pair geom1=\"robot_chassis\" geom2=\"" << esc(name) << "\" condim=\"3\"/>\n";
    }
    out << "  </contact>\n";
  }
  out << "  <actuator>\n";
  for (int i = 0; i < 2; ++i) {
    out << "    <velocity name=\"wheel_" << side[i] << "\" joint=\"wheel_" << side[i] << "\" kv=\"" << num(kv)
        << "\" ctrlrange=\"" << num(-robot.wheel_speed_limit_radps) << " " << num(robot.wheel_speed_limit_radps) << "\"";
    if (robot.wheel_torque_limit_nm > 0) {
      out << " forcerange=\"" << num(-robot.wheel_torque_limit_nm) << " " << num(robot.wheel_torque_limit_nm) << "\"";
    }
    out << "/>" << from(robot.urdf_path + ": joint '" + wheels[i]->joint + "' <limit> and the masses") << "\n";
  }
  out << "  </actuator>\n</mujoco>\n";
  if (info_out) *info_out = info;
  return out.str();
}

SceneInfo write_scene(const World& world, const DiffDriveRobot& robot, const SceneOptions& options,
                      const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("cannot create scene folder '" + out_dir + "': " + ec.message());
  SceneInfo info;
  const std::string xml = build_mjcf(world, robot, options, out_dir, &info);
  info.xml_path = (fs::path(out_dir) / "scene.xml").string();
  std::ofstream out(info.xml_path);
  out << xml;
  if (!out) throw InputError("cannot write '" + info.xml_path + "'");
  return info;
}

}  // namespace aplnav::sim
