// The world's model through sim's scene builder, as pictures use it: obstacles dark, floor white, no
// area or rule geoms, the robot shown or hidden.
#include "render/world_scene.h"

#include <catch2/catch.hpp>

#include "render/renderer.h"
#include "tests/render/render_test_util.h"
#include "worlds/input_error.h"

namespace aplnav::render {
namespace {

using test::near_rgb;
using test::pixel_rgb;

GlContext& gl() {
  static GlContext context;
  return context;
}

TEST_CASE("world scene: the tiny world renders top-down with obstacles, floor and the robot") {
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  const WorldModel wm = build_world_model(world, dir.path());
  REQUIRE(wm.model);
  CHECK(wm.scene.area_geoms == 0);
  CHECK(wm.scene.obstacle_boxes > 0);

  Renderer renderer(gl(), *wm.model, RendererOptions{600, 400, 0, 100});
  const TopDownView view = whole_map_view(world);
  const PixelRect rect{0, 0, 600, 400};
  for (const bool hide : {true, false}) {
    renderer.begin(600, 400, Rgba{0, 0, 0, 1});
    SceneStyle style;
    style.hide_dynamic = hide;
    const Projection p = renderer.draw_scene(rect, view, style, Overlay{});
    const Image im = renderer.finish();
    test::dump_image(im, hide ? "tiny_world_no_robot" : "tiny_world_robot");
    // the block's centre is an obstacle; open floor is white
    const auto block = p.to_pixel(Vec2(6.0, 4.0), 1.2);
    const auto floor = p.to_pixel(Vec2(4.0, 4.0), 0.0);
    REQUIRE(block);
    REQUIRE(floor);
    CHECK(near_rgb(pixel_rgb(im, int(block->x()), int(block->y())), 31, 31, 31, 3));
    CHECK(near_rgb(pixel_rgb(im, int(floor->x()), int(floor->y())), 255, 255, 255, 3));
    // the robot waits at the west area's point of interest
    const auto robot = p.to_pixel(world.areas[world.find_area("west")].poi, 0.1);
    REQUIRE(robot);
    const bool white = near_rgb(pixel_rgb(im, int(robot->x()), int(robot->y())), 255, 255, 255, 3);
    CHECK(white == hide);
  }
}

TEST_CASE("world scene: a robot file that does not exist is an input error") {
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  CHECK_THROWS_AS(build_world_model(world, dir.path(), "/no/such/robot.urdf"), InputError);
}

}  // namespace
}  // namespace aplnav::render
