// The grid map (render/grid_map_image.h) on the tiny world and on a turned copy of its map (minimal
// MJCF): grid lines in the pixels where the projection puts the map frame's multiples of the step,
// the lines through the origin darker, a turned map drawn turned under upright lines, coordinates
// beside the frame, a scale bar of its length, the areas labelled, the step chosen from the sizes,
// and bad steps refused.
#include "render/grid_map_image.h"

#include <filesystem>

#include <catch2/catch.hpp>

#include "render/world_scene.h"
#include "tests/render/render_test_util.h"
#include "tests/test_util.h"
#include "tests/turned_world.h"
#include "worlds/errors.h"

namespace aplnav::render {
namespace {

using Catch::Contains;
using test::near_rgb;
using test::pixel_rgb;

GlContext& gl() {
  test::install_mujoco_handlers();
  static GlContext context;
  return context;
}

int to255(float c) { return static_cast<int>(std::lround(c * 255.0f)); }
bool is(const test::Rgb& p, const Rgba& c, int tol = 2) { return near_rgb(p, to255(c.r), to255(c.g), to255(c.b), tol); }

// A world, its model as sim's scene builder makes it (turned with a turned map) and a renderer for
// pictures up to 640 x 480.
struct Fixture {
  explicit Fixture(World w) : world(std::move(w)) {
    gl();
    wm = build_world_model(world, dir.path());
    RendererOptions ro;
    ro.max_width = 640;
    ro.max_height = 480;
    renderer = std::make_unique<Renderer>(gl(), *wm.model, ro);
  }
  World world;
  ScratchDir dir{"aplnav-grid-test"};
  WorldModel wm;
  std::unique_ptr<Renderer> renderer;
};

World tiny_map() { return load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/map.yaml"); }

// The colour a grid line at coordinate v has.
Rgba line_colour(double v) { return v == 0.0 ? palette::kGridZero : palette::kGrid; }

// Every pixel of every grid line inside the frame has its line's colour (the horizontal lines are drawn
// last, so the vertical ones are checked between them); the lines on the frame's edges are left out.
// Returns the pixels checked.
int check_lines(const GridMapImage& im) {
  const PixelRect& r = im.map_rect;
  std::vector<int> rows;
  // as drawn: the lines on the frame's edges inside it
  for (double y : im.ys) {
    rows.push_back(std::clamp(grid_line_pixel(im.map.to_pixel(Vec2(im.min_corner.x(), y))->y()), r.top,
                              r.top + r.height - 1));
  }
  int checked = 0;
  for (std::size_t i = 1; i + 1 < im.xs.size(); ++i) {
    const int col = grid_line_pixel(im.map.to_pixel(Vec2(im.xs[i], im.min_corner.y()))->x());
    INFO("x = " << im.xs[i] << " in column " << col);
    for (int y = r.top; y < r.top + r.height; ++y) {
      if (std::find(rows.begin(), rows.end(), y) != rows.end()) continue;
      INFO("row " << y);
      REQUIRE(is(pixel_rgb(im.image, col, y), line_colour(im.xs[i])));
      ++checked;
    }
  }
  for (std::size_t j = 1; j + 1 < im.ys.size(); ++j) {
    INFO("y = " << im.ys[j] << " in row " << rows[j]);
    for (int x = r.left; x < r.left + r.width; ++x) {
      REQUIRE(is(pixel_rgb(im.image, x, rows[j]), line_colour(im.ys[j])));
      ++checked;
    }
  }
  return checked;
}

// True when the map point lies at least `margin` [m] from every grid line.
bool off_lines(const GridMapImage& im, const Vec2& p, double margin) {
  const double fx = std::abs(p.x() / im.step_m - std::round(p.x() / im.step_m)) * im.step_m;
  const double fy = std::abs(p.y() / im.step_m - std::round(p.y() / im.step_m)) * im.step_m;
  return fx > margin && fy > margin;
}

// True when the cell of p and its eight neighbours are all obstacles (`want` true) or all traversable.
bool uniform(const World& w, const Vec2& p, bool want) {
  int ix = 0, iy = 0;
  w.grid.cell_of(p, ix, iy);
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (!w.grid.in_bounds(ix + dx, iy + dy)) return false;
      if (w.obstacle(ix + dx, iy + dy) != want) return false;
    }
  }
  return true;
}

TEST_CASE("grid map: the tiny map's grid lines lie in the pixels of the map frame's metres") {
  Fixture f(tiny_map());
  const GridMapImage im = render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 0});
  test::dump_image(im.image, "grid_tiny");
  CHECK(im.image.width == 640);
  CHECK(im.image.height == 480);
  // 12 m x 8 m: a 1 m step draws 13 + 9 lines, a 0.5 m step would draw 44
  CHECK(im.step_m == 1.0);
  CHECK(im.min_corner == Vec2(0, 0));
  CHECK(im.max_corner == Vec2(12, 8));
  REQUIRE(im.xs.size() == 13);
  REQUIRE(im.ys.size() == 9);
  CHECK(im.xs[5] == 5.0);
  CHECK(im.label_every_x == 1);
  CHECK(im.label_every_y == 1);
  CHECK(check_lines(im) > 2000);

  // between the lines the map as it is: free floor white, obstacles dark
  int floor = 0, walls = 0;
  for (double x = 0.05; x < 12; x += 0.1) {
    for (double y = 0.05; y < 8; y += 0.1) {
      const Vec2 p(x, y);
      if (!off_lines(im, p, 0.08)) continue;
      const auto px = im.map.to_pixel(p);
      const auto c = pixel_rgb(im.image, static_cast<int>(px->x()), static_cast<int>(px->y()));
      if (uniform(f.world, p, false)) {
        INFO(p.transpose());
        REQUIRE(near_rgb(c, 255, 255, 255, 2));
        ++floor;
      } else if (uniform(f.world, p, true)) {
        INFO(p.transpose());
        REQUIRE(near_rgb(c, 31, 31, 31, 3));
        ++walls;
      }
    }
  }
  CHECK(floor > 3000);
  CHECK(walls > 100);
}

TEST_CASE("grid map: a turned map is drawn turned under upright lines of the map frame") {
  test::TempDir dir;
  test::Turn t;
  t.origin = Vec2(3.5, -2.0);
  t.yaw_rad = 1.0;
  test::write_turned_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", dir.path(), t);
  Fixture f(load_world(dir.file("map.yaml")));
  const GridMapImage im = render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 0});
  test::dump_image(im.image, "grid_turned");
  // the turned rectangle spans x -3.23 .. 9.98, y -2 .. 12.41: 13 + 15 lines of 1 m
  CHECK(im.min_corner.isApprox(f.world.grid.rect().bounds_min()));
  CHECK(im.max_corner.isApprox(f.world.grid.rect().bounds_max()));
  CHECK(im.step_m == 1.0);
  CHECK(im.xs == grid_values(-3.5, 9.5, 1.0));
  CHECK(im.ys == grid_values(-2.0, 12.0, 1.0));
  CHECK(check_lines(im) > 2000);
  // the lines through the map frame's origin are the dark ones
  const auto o = im.map.to_pixel(Vec2(0, 0));
  CHECK(is(pixel_rgb(im.image, grid_line_pixel(o->x()), grid_line_pixel(o->y()) + 7), palette::kGridZero));
  CHECK(is(pixel_rgb(im.image, grid_line_pixel(o->x()) + 7, grid_line_pixel(o->y())), palette::kGridZero));

  // the map's cells where the turn puts them: each original cell's centre, turned, in its colour
  const World original = tiny_map();
  int floor = 0, walls = 0;
  for (int iy = 0; iy < original.grid.height(); ++iy) {
    for (int ix = 0; ix < original.grid.width(); ++ix) {
      const Vec2 p = t.point(original.grid.cell_center(ix, iy));
      if (!off_lines(im, p, 0.08)) continue;
      const auto px = im.map.to_pixel(p);
      const auto c = pixel_rgb(im.image, static_cast<int>(px->x()), static_cast<int>(px->y()));
      if (uniform(original, original.grid.cell_center(ix, iy), false)) {
        INFO(p.transpose());
        REQUIRE(near_rgb(c, 255, 255, 255, 2));
        ++floor;
      } else if (uniform(original, original.grid.cell_center(ix, iy), true)) {
        INFO(p.transpose());
        REQUIRE(near_rgb(c, 31, 31, 31, 3));
        ++walls;
      }
    }
  }
  CHECK(floor > 3000);
  CHECK(walls > 100);
}

TEST_CASE("grid map: coordinates beside the frame, a scale bar of its length, the areas labelled") {
  Fixture f(test::tiny_world());
  const GridMapImage im = render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 0});
  test::dump_image(im.image, "grid_tiny_areas");
  const PixelRect& r = im.map_rect;
  const int lh = f.renderer->line_height();
  auto dark_in = [&](int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = std::max(0, y0); y < std::min(im.image.height, y1); ++y) {
      for (int x = std::max(0, x0); x < std::min(im.image.width, x1); ++x) n += pixel_rgb(im.image, x, y).r < 80;
    }
    return n;
  };
  // text under every vertical line and left of every horizontal one, nothing between the labels
  for (double x : im.xs) {
    INFO("x = " << x);
    const int col = grid_line_pixel(im.map.to_pixel(Vec2(x, 0))->x());
    CHECK(dark_in(col - 8, r.top + r.height + 8, col + 8, r.top + r.height + 8 + lh) > 5);
  }
  for (double y : im.ys) {
    INFO("y = " << y);
    const int row = grid_line_pixel(im.map.to_pixel(Vec2(0, y))->y());
    CHECK(dark_in(r.left - 40, row - lh / 2, r.left - 8, row + lh / 2) > 5);
  }
  const int mid = grid_line_pixel(im.map.to_pixel(Vec2(0.5, 0))->x());
  CHECK(dark_in(mid - 3, r.top + r.height + 8, mid + 3, r.top + r.height + 8 + lh) == 0);

  // the scale bar: a quarter of the 12 m frame, rounded down to 2 m, drawn at the map's scale
  CHECK(im.scale_bar_m == 2.0);
  const double px = 2.0 / im.map.metres_per_pixel();
  CHECK(std::abs(im.scale_bar.width - px) <= 1.0);
  CHECK(dark_in(im.scale_bar.left, im.scale_bar.top, im.scale_bar.left + im.scale_bar.width,
                im.scale_bar.top + im.scale_bar.height) == im.scale_bar.width * im.scale_bar.height);

  // each area: its point of interest a ringed dot, its id in text above it
  const Rgba text = palette::kArea.mixed(palette::kText, 0.5f);
  for (const Area& a : f.world.areas) {
    INFO(a.id);
    const auto p = im.map.to_pixel(a.poi);
    const int x = static_cast<int>(p->x()), y = static_cast<int>(p->y());
    // (a grid line may cross the dot)
    int ring = 0, centre = 0;
    for (int yy = y - 5; yy <= y + 5; ++yy) {
      for (int xx = x - 5; xx <= x + 5; ++xx) {
        ring += is(pixel_rgb(im.image, xx, yy), palette::kArea);
        centre += std::hypot(xx + 0.5 - p->x(), yy + 0.5 - p->y()) < 1.5 && near_rgb(pixel_rgb(im.image, xx, yy), 255, 255, 255, 2);
      }
    }
    CHECK(ring > 20);
    CHECK(centre >= 1);
    const int w = f.renderer->text_width(a.display_name());
    int ink = 0;
    for (int yy = y - 2 * lh; yy < y - lh / 2; ++yy) {
      for (int xx = x - w / 2; xx < x + w / 2; ++xx) ink += is(pixel_rgb(im.image, xx, yy), text, 40);
    }
    CHECK(ink > 5);
  }

  // the label is the display name: "North work area" has ink left of where "north" would end, and an
  // unnamed area's label is its id, as narrow as that
  const Area& north = f.world.areas[static_cast<std::size_t>(f.world.find_area("north"))];
  REQUIRE(north.name == "North work area");
  const auto label_ink = [&](const GridMapImage& image, const Area& area) {
    const auto p = image.map.to_pixel(area.poi);
    const int x = static_cast<int>(p->x()), y = static_cast<int>(p->y());
    const int wide = f.renderer->text_width(north.name), narrow = f.renderer->text_width(north.id);
    int n = 0;
    for (int yy = y - 2 * lh; yy < y - lh / 2; ++yy) {
      for (int xx = x - wide / 2; xx < x - narrow / 2 - 3; ++xx) n += is(pixel_rgb(image.image, xx, yy), text, 40);
    }
    return n;
  };
  CHECK(label_ink(im, north) > 5);
  World unnamed = f.world;
  for (Area& a : unnamed.areas) a.name.clear();
  const GridMapImage by_id = render_grid_map_image(*f.renderer, unnamed, {}, GridMapOptions{640, 480, 0});
  CHECK(label_ink(by_id, north) == 0);
}

TEST_CASE("grid map: the step follows the picture and the map, or is given") {
  Fixture f(tiny_map());
  // a smaller picture: 1 m would be about 20 px, so 2 m
  const GridMapImage small = render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{320, 240, 0});
  CHECK(small.step_m == 2.0);
  CHECK(small.xs == std::vector<double>{0, 2, 4, 6, 8, 10, 12});
  CHECK(check_lines(small) > 500);

  // a given step, finer than the automatic one: the labels thin out where they would crowd
  const GridMapImage fine = render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 0.25});
  CHECK(fine.step_m == 0.25);
  CHECK(fine.xs.size() == 49);
  CHECK(fine.label_every_x > 1);
  CHECK(check_lines(fine) > 10000);

  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 0.01}),
                      Contains("grid step 0.01 m: its lines would lie") && Contains("give a step of at least 0.0"));
  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 1e-300}),
                      Contains("grid step 1e-300 m"));
  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, 9}),
                      Contains("grid step 9 m draws fewer than two lines across the 12 x 8 m map") &&
                          Contains("give a step of at most 2 m"));
  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{120, 90, 0}),
                      Contains("a 120 x 90 picture leaves") && Contains("needs 100 px each way"));
  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, -1}),
                      Contains("grid step -1 m: give a step of more than 0 m"));
  REQUIRE_THROWS_WITH(render_grid_map_image(*f.renderer, f.world, {}, GridMapOptions{640, 480, std::nan("")}),
                      Contains("grid step nan m"));
}

TEST_CASE("grid map: coordinates are written with the step's decimals, and the lines are its multiples") {
  CHECK(grid_label(5, 5) == "5");
  CHECK(grid_label(-15, 5) == "-15");
  CHECK(grid_label(-2.5, 0.5) == "-2.5");
  CHECK(grid_label(3, 0.5) == "3.0");
  CHECK(grid_label(0.25, 0.25) == "0.25");
  CHECK(grid_label(-0.0, 1) == "0");
  CHECK(grid_label(-1e-12, 0.1) == "0.0");
  CHECK(grid_label(20, 20) == "20");
  CHECK(grid_values(-0.3, 2.1, 0.5) == std::vector<double>{0, 0.5, 1, 1.5, 2});
  CHECK(grid_values(-15.1, 15.08, 5) == std::vector<double>{-15, -10, -5, 0, 5, 10, 15});
  CHECK(grid_values(0, 1, 2) == std::vector<double>{0});
}

}  // namespace
}  // namespace aplnav::render
