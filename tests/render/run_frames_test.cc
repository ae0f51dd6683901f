// Run frames on the tiny world: one frame per 1/fps of trajectory time plus the last pose, each a PNG
// of the requested size showing the robot's marker where it is; bad trajectories are input errors.
#include "render/run_frames.h"

#include <cstdlib>
#include <filesystem>

#include <catch2/catch.hpp>

#include "render/world_scene.h"
#include "tests/render/render_test_util.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

namespace aplnav::render {
namespace {

using test::pixel_rgb;

// one OpenGL context for the whole test program; MuJoCo warnings abort it
GlContext& gl() {
  test::install_mujoco_handlers();
  static GlContext context;
  return context;
}

// 3.1 s eastwards at 1 m/s from the west area, sampled every 20 ms
std::vector<sim::TrajectorySample> straight_run() {
  std::vector<sim::TrajectorySample> traj;
  for (int i = 0; i <= 155; ++i) {
    sim::TrajectorySample s;
    s.t_s = 0.02 * i;
    s.x_m = 1.2 + s.t_s;
    s.y_m = 4.0;
    s.v_mps = 1.0;
    traj.push_back(s);
  }
  return traj;
}

TEST_CASE("run frames: one sample per frame time, and the last one") {
  const auto traj = straight_run();
  const auto idx = frame_samples(traj, 5.0);
  REQUIRE(idx.size() == 17);  // t = 0, 0.2, ..., 3.0, then 3.1
  CHECK(idx.front() == 0);
  CHECK(idx[1] == 10);
  CHECK(idx[15] == 150);
  CHECK(idx.back() == 155);
  CHECK(frame_samples(traj, 0.0).empty());
}

TEST_CASE("run frames: PNGs of the robot moving along the trajectory") {
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  const WorldModel wm = build_world_model(world, dir.path());
  sim::Simulation simulation(wm.scene.xml_path, wm.robot);
  Renderer renderer(gl(), *wm.model, RendererOptions{480, 320, 0, 100});
  test::TempDir out;

  RunFramesInput input;
  input.trajectory = straight_run();
  input.robot_radius_m = wm.robot.footprint_radius_m;
  input.planned = PathDrawing{"planned", {{1.2, 4.0}, {4.3, 4.0}}, 3.1, {}, palette::kPathA, {}};
  RunFramesOptions options;
  options.width = 480;
  options.height = 320;
  options.fps = 5.0;
  options.mp4 = false;  // the video is the next test's
  const RunFramesResult r = render_run_frames(renderer, simulation, world, input, options, out.path().string());
  REQUIRE(r.frames.size() == 17);
  for (const std::string& f : r.frames) CHECK(std::filesystem::exists(f));
  CHECK(r.mp4.empty());
  CHECK_FALSE(std::filesystem::exists(out.file("run.mp4")));

  // the marker's heading tick points east of the robot: dark pixels there in the last frame, not in the first
  const Projection p = [&] {
    renderer.begin(480, 320, Rgba{});
    return renderer.draw_scene(PixelRect{0, 0, 480, 320}, whole_map_view(world), SceneStyle{}, Overlay{});
  }();
  auto dark_near = [&](const Image& im, const Vec2& q) {
    const auto px = p.to_pixel(q, layer::kMarker);
    int dark = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const auto c = pixel_rgb(im, int(px->x()) + dx, int(px->y()) + dy);
        dark += c.r + c.g + c.b < 150;
      }
    return dark > 0;
  };
  const Image first = read_image(r.frames.front());
  const Image last = read_image(r.frames.back());
  CHECK(first.width == 480);
  CHECK(first.height == 320);
  const double reach = 1.4 * std::max(wm.robot.footprint_radius_m, 7.0 * top_down_metres_per_pixel(
                                                                          PixelRect{0, 0, 480, 320}, whole_map_view(world)));
  const Vec2 end(4.3, 4.0);
  CHECK(dark_near(last, end + Vec2(reach, 0)));
  CHECK_FALSE(dark_near(first, end + Vec2(reach, 0)));
  test::dump_image(last, "run_last_frame");
}

TEST_CASE("run frames: run.mp4 decodes to one frame per PNG at the frames' size") {
  // ffmpeg is in the Debian package list, which make test (CI) installs: its absence is a failure
  REQUIRE(test::listed_debian_package("ffmpeg"));
  INFO("ffmpeg is listed in scripts/debian-packages.txt; run scripts/install-deps");
  REQUIRE(ffmpeg_available());
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  const WorldModel wm = build_world_model(world, dir.path());
  sim::Simulation simulation(wm.scene.xml_path, wm.robot);
  Renderer renderer(gl(), *wm.model, RendererOptions{160, 96, 0, 100});
  test::TempDir out;
  RunFramesInput input;
  input.trajectory = straight_run();
  RunFramesOptions options;
  options.width = 160;
  options.height = 96;
  options.fps = 2.5;  // t = 0, 0.4, ..., 2.8, then the last sample at 3.1: 9 frames
  const RunFramesResult r = render_run_frames(renderer, simulation, world, input, options, out.path().string());
  REQUIRE(r.frames.size() == 9);
  REQUIRE(r.mp4 == out.file("run.mp4"));
  const test::VideoProbe v = test::probe_video(r.mp4);
  INFO(v.output);
  REQUIRE(v.exit_code == 0);
  CHECK(v.codec == "h264");
  CHECK(v.width == 160);
  CHECK(v.height == 96);
  CHECK(v.frames == 9);
}

TEST_CASE("run frames: MP4 asked for without ffmpeg on the PATH is an error before any frame is drawn") {
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  const WorldModel wm = build_world_model(world, dir.path());
  sim::Simulation simulation(wm.scene.xml_path, wm.robot);
  Renderer renderer(gl(), *wm.model, RendererOptions{160, 96, 0, 100});
  test::TempDir out, empty;
  RunFramesInput input;
  input.trajectory = straight_run();
  RunFramesOptions options;
  options.width = 160;
  options.height = 96;
  // a PATH without ffmpeg, restored however the checks end
  struct PathGuard {
    std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
    explicit PathGuard(const std::string& path) { setenv("PATH", path.c_str(), 1); }
    ~PathGuard() { setenv("PATH", saved.c_str(), 1); }
  };
  {
    const PathGuard guard(empty.path().string());
    CHECK_FALSE(ffmpeg_available());
    CHECK_THROWS_WITH(render_run_frames(renderer, simulation, world, input, options, out.path().string()),
                      Catch::Contains("ffmpeg is not on the PATH") && Catch::Contains("--no-mp4"));
  }
  CHECK_FALSE(std::filesystem::exists(out.file("frame_00000.png")));
}

TEST_CASE("run frames: an empty or time-reversed trajectory and a bad frame rate are input errors") {
  const World world = test::tiny_world();
  ScratchDir dir("aplnav-render-test");
  const WorldModel wm = build_world_model(world, dir.path());
  sim::Simulation simulation(wm.scene.xml_path, wm.robot);
  Renderer renderer(gl(), *wm.model, RendererOptions{320, 240, 0, 100});
  test::TempDir out;
  RunFramesOptions options;
  options.width = 320;
  options.height = 240;
  RunFramesInput input;
  CHECK_THROWS_WITH(render_run_frames(renderer, simulation, world, input, options, out.path().string()),
                    Catch::Contains("no samples"));
  input.trajectory = straight_run();
  std::swap(input.trajectory[3], input.trajectory[4]);
  CHECK_THROWS_WITH(render_run_frames(renderer, simulation, world, input, options, out.path().string()),
                    Catch::Contains("sample 5"));
  input.trajectory = straight_run();
  options.fps = 0;
  CHECK_THROWS_AS(render_run_frames(renderer, simulation, world, input, options, out.path().string()), InputError);
  options.fps = 5;
  options.width = 321;
  CHECK_THROWS_WITH(render_run_frames(renderer, simulation, world, input, options, out.path().string()),
                    Catch::Contains("even"));
}

}  // namespace
}  // namespace aplnav::render
