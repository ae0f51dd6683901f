// The offscreen renderer on the tiny world built from a minimal MJCF: image size, flat colours,
// hidden decorations, and that the projection says where drawn points land (top-down and perspective).
#include "render/renderer.h"

#include <catch2/catch.hpp>

#include "tests/render/render_test_util.h"
#include "worlds/errors.h"

namespace aplnav::render {
namespace {

using test::near_rgb;
using test::pixel_rgb;

GlContext& gl() {
  static GlContext context;
  return context;
}

struct TinyScene {
  World world = test::tiny_world();
  test::ModelPtr model = test::model_from_xml(test::minimal_world_mjcf(world));
};

TopDownView whole_map(const World& w) {
  TopDownView view;
  view.min_corner = w.grid.origin();
  view.max_corner = w.grid.origin() + Vec2(w.grid.width_m(), w.grid.height_m());
  return view;
}

// centroid of the pixels within tol of a colour, in a square window around (cx, cy)
std::optional<Eigen::Vector2d> blob_centre(const Image& im, int r, int g, int b, double cx, double cy, int half) {
  Eigen::Vector2d sum(0, 0);
  int n = 0;
  for (int y = std::max(0, int(cy) - half); y < std::min(im.height, int(cy) + half); ++y) {
    for (int x = std::max(0, int(cx) - half); x < std::min(im.width, int(cx) + half); ++x) {
      if (near_rgb(pixel_rgb(im, x, y), r, g, b, 40)) {
        sum += Eigen::Vector2d(x + 0.5, y + 0.5);
        ++n;
      }
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

TEST_CASE("renderer: the image has the requested size and rejects sizes beyond its buffer") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{320, 200, 0, 100});
  renderer.begin(320, 200, Rgba{0, 0, 0, 1});
  renderer.draw_scene(PixelRect{0, 0, 320, 200}, whole_map(s.world), SceneStyle{}, Overlay{});
  const Image image = renderer.finish();
  CHECK(image.width == 320);
  CHECK(image.height == 200);
  CHECK(image.channels == 3);
  CHECK(image.pixels.size() == 320u * 200u * 3u);

  renderer.begin(100, 50, Rgba{0, 0, 0, 1});
  CHECK(renderer.finish().width == 100);
  CHECK_THROWS_AS(renderer.begin(321, 200, Rgba{}), aplnav::InternalError);
  CHECK_THROWS_AS(Renderer(gl(), *s.model, RendererOptions{0, 200, 0, 100}), aplnav::InternalError);
  CHECK_THROWS_AS(Renderer(gl(), *s.model, RendererOptions{320, 200, 0, 120}), aplnav::InternalError);
}

TEST_CASE("renderer: flat top-down view shows floor, obstacles and overlay in exactly their colours") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{480, 320, 0, 100});
  renderer.begin(480, 320, Rgba{0, 0, 0, 1});
  Overlay overlay;
  const Vec2 marker(1.2, 4.0);  // west poi: free space
  overlay.disc(marker, 0.4, Rgba{0.2f, 0.4f, 0.8f, 1}, 1.5);
  const Projection proj = renderer.draw_scene(PixelRect{0, 0, 480, 320}, whole_map(s.world), SceneStyle{}, overlay);
  const Image im = renderer.finish();

  // the disc: exactly its colour at its projected centre
  const auto p = proj.to_pixel(marker, 1.5);
  REQUIRE(p);
  INFO("disc pixel " << pixel_rgb(im, int(p->x()), int(p->y())));
  CHECK(near_rgb(pixel_rgb(im, int(p->x()), int(p->y())), 51, 102, 204, 2));

  // a free cell is white floor, an obstacle cell (the map's border) the obstacle colour
  const auto free_px = proj.to_pixel(Vec2(4.0, 4.0), 0.0);
  REQUIRE(free_px);
  CHECK(near_rgb(pixel_rgb(im, int(free_px->x()), int(free_px->y())), 255, 255, 255, 2));
  int bx = -1, by = -1;
  for (int iy = 0; iy < s.world.grid.height() && bx < 0; ++iy) {
    for (int ix = 0; ix < s.world.grid.width(); ++ix) {
      // an obstacle cell whose neighbours are obstacles too, so the pixel is well inside
      bool solid = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) solid = solid && s.world.obstacle(ix + dx, iy + dy);
      if (solid) {
        bx = ix;
        by = iy;
        break;
      }
    }
  }
  REQUIRE(bx >= 0);
  const auto obst_px = proj.to_pixel(s.world.grid.cell_center(bx, by), 1.0);
  REQUIRE(obst_px);
  INFO("obstacle pixel " << pixel_rgb(im, int(obst_px->x()), int(obst_px->y())));
  CHECK(near_rgb(pixel_rgb(im, int(obst_px->x()), int(obst_px->y())), 31, 31, 31, 2));

  // the magenta decoration at the map centre is hidden
  const auto c = proj.to_pixel(Vec2(6.0, 4.0), 0.02);
  REQUIRE(c);
  CHECK_FALSE(near_rgb(pixel_rgb(im, int(c->x()), int(c->y())), 255, 0, 255, 60));
}

TEST_CASE("renderer: top-down markers land within a pixel of their projection, at any height") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{640, 400, 4, 100});
  renderer.begin(640, 400, Rgba{0, 0, 0, 1});
  const std::vector<Eigen::Vector3d> points = {{1.0, 1.0, 0.05}, {11.0, 7.0, 0.05}, {6.0, 4.0, 3.0}, {10.8, 3.0, 1.2}};
  Overlay overlay;
  for (const auto& q : points) overlay.disc(Vec2(q.x(), q.y()), 0.25, Rgba{1, 0, 0, 1}, q.z());
  const PixelRect rect{40, 20, 560, 360};
  const Projection proj = renderer.draw_scene(rect, whole_map(s.world), SceneStyle{}, overlay);
  const Image im = renderer.finish();
  test::dump_image(im, "top_down_markers");
  for (const auto& q : points) {
    const auto p = proj.to_pixel(q);
    REQUIRE(p);
    CHECK(rect.contains(p->x(), p->y()));
    const auto blob = blob_centre(im, 255, 0, 0, p->x(), p->y(), 20);
    REQUIRE(blob);
    CHECK((*blob - *p).norm() < 1.0);
  }
  // the scale the layout computes beforehand is the rendered one
  CHECK(proj.metres_per_pixel(0.0) == Approx(top_down_metres_per_pixel(rect, whole_map(s.world))).epsilon(1e-4));
  // the whole map fits inside the viewport, within its margin
  const auto lo = proj.to_pixel(Vec2(0, 0), 0.0), hi = proj.to_pixel(Vec2(12, 8), 0.0);
  REQUIRE(lo);
  REQUIRE(hi);
  CHECK(lo->x() >= rect.left + 7.5);
  CHECK(hi->x() <= rect.left + rect.width - 7.5);
  CHECK(hi->y() >= rect.top + 7.5);
  CHECK(lo->y() <= rect.top + rect.height - 7.5);
}

TEST_CASE("renderer: perspective markers land where the projection says") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{640, 480, 4, 100});
  renderer.begin(640, 480, Rgba{0, 0, 0, 1});
  PerspectiveView view;
  view.lookat = Eigen::Vector3d(6, 4, 0);
  view.distance_m = 14;
  view.azimuth_deg = 60;
  view.elevation_deg = -40;
  SceneStyle style;
  style.shading = Shading::kLit;
  Overlay overlay;
  const std::vector<Eigen::Vector3d> points = {{6.0, 1.5, 0.05}, {3.0, 5.0, 0.05}, {9.0, 3.0, 0.05}};
  for (const auto& q : points) overlay.disc(Vec2(q.x(), q.y()), 0.3, Rgba{1, 0, 0, 1}, q.z());
  const Projection proj = renderer.draw_scene(PixelRect{0, 0, 640, 480}, view, style, overlay);
  const Image im = renderer.finish();
  test::dump_image(im, "perspective");
  for (const auto& q : points) {
    const auto p = proj.to_pixel(q);
    REQUIRE(p);
    // lit red: a strong red channel, weak green and blue
    Eigen::Vector2d sum(0, 0);
    int n = 0;
    for (int y = int(p->y()) - 25; y < int(p->y()) + 25; ++y) {
      for (int x = int(p->x()) - 25; x < int(p->x()) + 25; ++x) {
        if (x < 0 || y < 0 || x >= im.width || y >= im.height) continue;
        const auto c = pixel_rgb(im, x, y);
        if (c.r > 100 && c.g < 60 && c.b < 60) {
          sum += Eigen::Vector2d(x + 0.5, y + 0.5);
          ++n;
        }
      }
    }
    REQUIRE(n > 0);
    CHECK((sum / n - *p).norm() < 1.5);
  }
}

TEST_CASE("renderer: text is drawn where asked and measured consistently") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{400, 200, 0, 100});
  renderer.begin(400, 200, Rgba{1, 1, 1, 1});
  const int w = renderer.text_width("Path A");
  const int h = renderer.line_height();
  CHECK(w > 0);
  CHECK(h > 0);
  CHECK(renderer.text_width("Path A  ") > w);
  renderer.draw_text("Path A", 50, 60, Rgba{0, 0, 0, 1});
  const Image im = renderer.finish();
  int dark_inside = 0, dark_outside = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      if (pixel_rgb(im, x, y).r > 128) continue;
      const bool inside = x >= 49 && x <= 50 + w && y >= 59 && y <= 60 + h;
      (inside ? dark_inside : dark_outside)++;
    }
  }
  CHECK(dark_inside > 20);
  CHECK(dark_outside == 0);
}

TEST_CASE("renderer: an image drawn into a rect reads back unchanged, the rest of the image untouched") {
  TinyScene s;
  Renderer renderer(gl(), *s.model, RendererOptions{200, 120, 0, 100});
  renderer.begin(200, 120, Rgba{1, 1, 1, 1});
  // an odd width (rows not a multiple of 4 bytes) of distinct bytes
  Image pattern;
  pattern.width = 37;
  pattern.height = 23;
  pattern.channels = 3;
  for (int i = 0; i < 37 * 23 * 3; ++i) pattern.pixels.push_back(static_cast<std::uint8_t>((i * 7 + i / 111) % 256));
  const PixelRect rect{51, 17, 37, 23};
  renderer.draw_image(rect, pattern);
  const Image back = renderer.read(rect);
  CHECK(back.width == 37);
  CHECK(back.height == 23);
  CHECK(back.pixels == pattern.pixels);
  // outside the rect the background stays
  const Image whole = renderer.finish();
  int changed_outside = 0;
  for (int y = 0; y < whole.height; ++y) {
    for (int x = 0; x < whole.width; ++x) {
      if (rect.contains(x, y)) continue;
      changed_outside += !near_rgb(pixel_rgb(whole, x, y), 255, 255, 255, 0);
    }
  }
  CHECK(changed_outside == 0);
  CHECK_THROWS_AS(renderer.read(PixelRect{190, 0, 20, 10}), aplnav::InternalError);
  CHECK_THROWS_AS(renderer.draw_image(PixelRect{0, 0, 36, 23}, pattern), aplnav::InternalError);
}

}  // namespace
}  // namespace aplnav::render
