// Helpers for the render tests: MuJoCo warnings and errors abort the test, and a minimal MJCF of a
// world (floor plus merged obstacle boxes) for tests that must not depend on the simulation's builder.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "worlds/image_io.h"
#include "worlds/world.h"

namespace aplnav::test {

// MuJoCo warnings are errors in tests (STYLE.md): print and abort, which fails the test loudly.
inline void install_mujoco_handlers() {
  mju_user_warning = [](const char* msg) {
    std::fprintf(stderr, "MuJoCo warning in a test: %s\n", msg);
    std::abort();
  };
  mju_user_error = [](const char* msg) {
    std::fprintf(stderr, "MuJoCo error in a test: %s\n", msg);
    std::abort();
  };
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

// Compiles MJCF text through a virtual file system.
inline ModelPtr model_from_xml(const std::string& xml) {
  install_mujoco_handlers();
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "model.xml", static_cast<int>(xml.size()));
  const int i = mj_findFileVFS(&vfs, "model.xml");
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs.filedata[i]));
  char error[1000] = "";
  mjModel* m = mj_loadXML("model.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("MJCF: ") + error);
  return ModelPtr(m);
}

// A minimal MJCF of a world, for the render tests only: a floor over the map and one box per maximal
// vertical stack of equal horizontal runs of obstacle cells, 1 m tall, plus one visual-only decoration
// (a box that collides with nothing) that top-down pictures must hide.
inline std::string minimal_world_mjcf(const World& world) {
  const OccupancyGrid& g = world.grid;
  const double r = g.resolution();
  struct Run {
    int x0, x1, y0, y1;
  };
  std::vector<Run> done, open;
  for (int iy = 0; iy < g.height(); ++iy) {
    std::vector<Run> row;
    for (int ix = 0; ix < g.width();) {
      if (!world.obstacle(ix, iy)) {
        ++ix;
        continue;
      }
      int end = ix;
      while (end < g.width() && world.obstacle(end, iy)) ++end;
      row.push_back({ix, end, iy, iy + 1});
      ix = end;
    }
    std::vector<Run> next;
    for (Run run : row) {
      for (auto it = open.begin(); it != open.end(); ++it) {
        if (it->x0 == run.x0 && it->x1 == run.x1) {
          run.y0 = it->y0;
          open.erase(it);
          break;
        }
      }
      next.push_back(run);
    }
    done.insert(done.end(), open.begin(), open.end());
    open = next;
  }
  done.insert(done.end(), open.begin(), open.end());

  std::ostringstream xml;
  const Vec2 c = g.origin() + 0.5 * Vec2(g.width_m(), g.height_m());
  xml << "<mujoco model=\"" << world.name << "\">\n"
      << "  <visual><global offwidth=\"640\" offheight=\"480\"/></visual>\n"
      << "  <worldbody>\n"
      << "    <light pos=\"" << c.x() << " " << c.y() << " 20\" dir=\"0 0 -1\"/>\n"
      << "    <geom name=\"floor\" type=\"plane\" pos=\"" << c.x() << " " << c.y() << " 0\" size=\""
      << 0.5 * g.width_m() << " " << 0.5 * g.height_m() << " 0.1\" rgba=\"0.9 0.9 0.8 1\"/>\n";
  for (const Run& run : done) {
    const Vec2 lo = g.origin() + Vec2(run.x0 * r, run.y0 * r);
    const Vec2 hi = g.origin() + Vec2(run.x1 * r, run.y1 * r);
    const Vec2 m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    xml << "    <geom type=\"box\" pos=\"" << m.x() << " " << m.y() << " 0.5\" size=\"" << h.x() << " " << h.y()
        << " 0.5\" rgba=\"0.3 0.3 0.6 1\"/>\n";
  }
  xml << "    <geom name=\"decoration\" type=\"box\" contype=\"0\" conaffinity=\"0\" pos=\"" << c.x() << " " << c.y()
      << " 0.01\" size=\"1 1 0.01\" rgba=\"1 0 1 1\"/>\n"
      << "  </worldbody>\n</mujoco>\n";
  return xml.str();
}

// The tiny world embedded in the repository.
inline World tiny_world() { return load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny"); }

// Writes an image as <$APLNAV_RENDER_DUMP>/<name>.png when that variable names a folder (for looking at
// what a test saw); does nothing otherwise.
inline void dump_image(const Image& image, const std::string& name) {
  const char* dir = std::getenv("APLNAV_RENDER_DUMP");
  if (dir && *dir) write_png(std::string(dir) + "/" + name + ".png", image.width, image.height, image.channels, image.pixels);
}

// The RGB of pixel (x, y) of an image.
struct Rgb {
  int r, g, b;
};
inline std::ostream& operator<<(std::ostream& os, const Rgb& c) {
  return os << "rgb(" << c.r << ", " << c.g << ", " << c.b << ")";
}
inline Rgb pixel_rgb(const Image& image, int x, int y) {
  const std::uint8_t* p = image.pixel(x, y);
  return {p[0], p[1], p[2]};
}
// True if the pixel is within `tol` of (r, g, b) in [0, 255] in each channel.
inline bool near_rgb(const Rgb& p, int r, int g, int b, int tol) {
  return std::abs(p.r - r) <= tol && std::abs(p.g - g) <= tol && std::abs(p.b - b) <= tol;
}

}  // namespace aplnav::test
