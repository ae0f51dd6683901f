// The study interface's query images: real OSMesa renders of a query on the tiny world.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>

#include "study/query_renderer.h"
#include "worlds/rules.h"
#include "tests/render/render_test_util.h"
#include "tests/test_util.h"
#include "worlds/image_io.h"
#include "worlds/errors.h"

using namespace aplnav;
using nlohmann::json;

namespace {

// MuJoCo warnings fail the test
struct MujocoWarningsFail {
  MujocoWarningsFail() { test::install_mujoco_handlers(); }
} mujoco_warnings_fail;

const World& tiny() {
  static const World w = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  return w;
}

json query_info() {
  return {{"from", "west"},
          {"to", "east"},
          {"paths",
           {{"A", {{"time_s", 14.6}, {"violated", json::array()}, {"points", {{1.2, 4.0}, {2.6, 1.5}, {10.8, 1.5}, {10.8, 3.0}}}}},
            {"B", {{"time_s", 12.9}, {"violated", {"z"}}, {"points", {{1.2, 4.0}, {2.6, 6.5}, {8.5, 6.5}, {10.8, 3.0}}}}}}}};
}

Image decode(const std::vector<std::uint8_t>& png) {
  test::TempDir dir;
  std::ofstream(dir.file("q.png"), std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                          static_cast<std::streamsize>(png.size()));
  return read_image(dir.file("q.png"));
}

}  // namespace

TEST_CASE("study render: a query image is a 1280 x 720 PNG with both paths' colours") {
  const RuleSet rules =
      parse_rules("rules:\n  - id: z\n    type: avoid\n    polygon: [[5, 5.8], [7.5, 5.8], [7.5, 7.5], [5, 7.5]]\n", "r");
  study::OsmesaQueryRenderer renderer(tiny());
  renderer.prepare();
  const auto png = renderer.render_png(tiny(), rules, query_info(), "query 1: west->east");
  REQUIRE(png.size() > 8);
  CHECK(png[1] == 'P');
  const Image image = decode(png);
  CHECK(image.width == 1280);
  CHECK(image.height == 720);
  // some pixels in the blue of path A and the magenta of path B
  int blue = 0, magenta = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      blue += p[2] > 200 && p[0] < 60 && p[1] < 120;
      magenta += p[0] > 190 && p[1] < 60 && p[2] > 140;
    }
  }
  CHECK(blue > 100);
  CHECK(magenta > 100);
}

TEST_CASE("study render: a path naming a rule that is not drawn is refused") {
  study::OsmesaQueryRenderer renderer(tiny());
  CHECK_THROWS_AS(renderer.render_png(tiny(), no_rules(), query_info(), "q"), InputError);
}

TEST_CASE("study render: llvmpipe is told to draw on the render thread alone, unless the user said otherwise") {
  // (Mesa reads the variable when the process' first context is made; this checks what is asked)
  const char* before = std::getenv("LP_NUM_THREADS");
  const std::string saved = before ? before : "";
  unsetenv("LP_NUM_THREADS");
  { study::OsmesaQueryRenderer renderer(tiny()); }
  REQUIRE(std::getenv("LP_NUM_THREADS"));
  CHECK(std::string(std::getenv("LP_NUM_THREADS")) == "0");
  setenv("LP_NUM_THREADS", "3", 1);
  { study::OsmesaQueryRenderer renderer(tiny()); }
  CHECK(std::string(std::getenv("LP_NUM_THREADS")) == "3");
  if (before) {
    setenv("LP_NUM_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("LP_NUM_THREADS");
  }
}
