// `aplnav render ...` end to end on the tiny world: the images and frames are written with the asked
// size, bad input gives "aplnav: error:" and exit code 2 (app/render_commands.cc).
#include <filesystem>

#include <catch2/catch.hpp>

#include "tests/test_util.h"
#include "worlds/image_io.h"

namespace aplnav::test {
namespace {

const std::string kTiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";

// a short simulated session on the tiny world, logged (with --images when asked)
std::string learn(const TempDir& dir, const std::string& extra = "") {
  const std::string log = dir.file("session.jsonl");
  const auto r = run(aplnav_binary() + " learn --world " + kTiny + " --user sim --iterations 4 --seed 3 --no-global --log " +
                     log + " " + extra);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return log;
}

TEST_CASE("render commands: query, spec and map images of the tiny world have the requested size") {
  TempDir dir;
  const auto q = run(aplnav_binary() + " render query --world " + kTiny + " --from west --to east --width 640 --height 360 -o " +
                     dir.file("q.png"));
  INFO(q.output);
  REQUIRE(q.exit_code == 0);
  CHECK_THAT(q.output, Catch::Contains("A (initial)") && Catch::Contains("B (base)"));
  const Image qi = read_image(dir.file("q.png"));
  CHECK(qi.width == 640);
  CHECK(qi.height == 360);

  const auto s = run(aplnav_binary() + " render spec --world " + kTiny + " --weights base --from west --to east -o " +
                     dir.file("spec.png"));
  INFO(s.output);
  REQUIRE(s.exit_code == 0);
  CHECK_THAT(s.output, Catch::Contains("importance left 0.00"));
  CHECK(read_image(dir.file("spec.png")).width == 1280);

  const auto m = run(aplnav_binary() + " render map --world " + kTiny + " --view perspective --width 320 --height 240 -o " +
                     dir.file("m.png"));
  INFO(m.output);
  REQUIRE(m.exit_code == 0);
  CHECK(read_image(dir.file("m.png")).height == 240);
}

TEST_CASE("render commands: run frames from a trajectory written by sim run") {
  TempDir dir;
  const auto sim = run(aplnav_binary() + " sim run --world " + kTiny + " --from west --to north --out " + dir.file("t.csv"));
  INFO(sim.output);
  REQUIRE(sim.exit_code == 0);
  const auto r = run(aplnav_binary() + " render run --world " + kTiny + " --traj " + dir.file("t.csv") +
                     " --fps 2 --width 320 --height 240 -o " + dir.file("frames"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("frames/frame_00000.png")));
  CHECK(read_image(dir.file("frames/frame_00001.png")).width == 320);

  // run.mp4 by default (ffmpeg is in the Debian package list): one video frame per PNG, at their size
  REQUIRE(aplnav::test::listed_debian_package("ffmpeg"));
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("frames"))) pngs += e.path().extension() == ".png";
  CHECK(pngs >= 2);
  CHECK_THAT(r.output, Catch::Contains("video " + dir.file("frames/run.mp4")));
  const auto v = aplnav::test::probe_video(dir.file("frames/run.mp4"));
  INFO(v.output);
  REQUIRE(v.exit_code == 0);
  CHECK(v.width == 320);
  CHECK(v.height == 240);
  CHECK(v.frames == pngs);

  // --no-mp4: the frames only
  const auto frames_only = run(aplnav_binary() + " render run --world " + kTiny + " --traj " + dir.file("t.csv") +
                               " --fps 2 --width 320 --height 240 --no-mp4 -o " + dir.file("frames_only"));
  CHECK(frames_only.exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("frames_only/frame_00000.png")));
  CHECK_FALSE(std::filesystem::exists(dir.file("frames_only/run.mp4")));
}

TEST_CASE("render commands: bad input is an error with exit code 2") {
  TempDir dir;
  const auto area = run(aplnav_binary() + " render query --world " + kTiny + " --from west --to nowhere -o " + dir.file("q.png"));
  CHECK(area.exit_code == 2);
  CHECK_THAT(area.output, Catch::Contains("aplnav: error:") && Catch::Contains("nowhere"));
  const auto size = run(aplnav_binary() + " render map --world " + kTiny + " --width 5 -o " + dir.file("m.png"));
  CHECK(size.exit_code == 2);
  CHECK_THAT(size.output, Catch::Contains("16..4096"));
  dir.write("bad.csv", "t_s,x_m\n0,abc\n");
  const auto traj = run(aplnav_binary() + " render run --world " + kTiny + " --traj " + dir.file("bad.csv") + " -o " +
                        dir.file("f"));
  CHECK(traj.exit_code == 2);
  CHECK_THAT(traj.output, Catch::Contains("aplnav: error:"));
  const auto view = run(aplnav_binary() + " render run --world " + kTiny + " --traj x.csv --view side -o " + dir.file("f"));
  CHECK(view.exit_code == 2);
}

TEST_CASE("render commands: query --session (alias --log), spec --session and learn --images draw a session") {
  TempDir dir;
  const std::string log = learn(dir, "--images " + dir.file("queries"));
  CHECK(std::filesystem::exists(dir.file("queries/query_01.png")));

  const auto q = run(aplnav_binary() + " render query --log " + log + " --iteration 1 --width 640 --height 360 -o " +
                           dir.file("q1.png"));
  INFO(q.output);
  REQUIRE(q.exit_code == 0);
  CHECK(read_image(dir.file("q1.png")).width == 640);

  const auto s = run(aplnav_binary() + " render spec --session " + log + " -o " + dir.file("spec.png"));
  INFO(s.output);
  REQUIRE(s.exit_code == 0);
  CHECK(read_image(dir.file("spec.png")).width == 1280);

  const auto all = run(aplnav_binary() + " render query --session " + log + " --iteration all --width 320 --height 180 -o " +
                             dir.file("all"));
  INFO(all.output);
  REQUIRE(all.exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("all/query_01.png")));
  CHECK(read_image(dir.file("all/query_01.png")).width == 320);

  const auto bad = run(aplnav_binary() + " render query --log " + log + " --iteration 99 -o " + dir.file("x.png"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("--iteration 99"));
  const auto word = run(aplnav_binary() + " render query --log " + log + " --iteration first -o " + dir.file("x.png"));
  CHECK(word.exit_code == 2);
  CHECK_THAT(word.output, Catch::Contains("expected a query number"));
}

TEST_CASE("render commands: map --grid draws the grid picture, its step chosen or given, bad flags refused") {
  TempDir dir;
  const auto g = run(aplnav_binary() + " render map --world " + kTiny + " --grid --width 640 --height 480 -o " +
                     dir.file("g.png"));
  INFO(g.output);
  REQUIRE(g.exit_code == 0);
  CHECK_THAT(g.output, Catch::Contains("map of tiny with a 1 m grid of the map frame (x 0..12, y 0..8 m; 5 areas") &&
                           Catch::Contains("written to " + dir.file("g.png")));
  const Image gi = read_image(dir.file("g.png"));
  CHECK(gi.width == 640);
  CHECK(gi.height == 480);
  const auto step = run(aplnav_binary() + " render map --world " + kTiny + " --grid --grid-step 0.5 --width 640 --height 480 -o " +
                        dir.file("s.png"));
  CHECK(step.exit_code == 0);
  CHECK_THAT(step.output, Catch::Contains("with a 0.5 m grid"));

  // bad flags, each named
  const auto no_grid = run(aplnav_binary() + " render map --world " + kTiny + " --grid-step 2 -o " + dir.file("x.png"));
  CHECK(no_grid.exit_code == 2);
  CHECK_THAT(no_grid.output, Catch::Contains("aplnav: error: --grid-step goes with --grid"));
  const auto view = run(aplnav_binary() + " render map --world " + kTiny + " --grid --view perspective -o " + dir.file("x.png"));
  CHECK(view.exit_code == 2);
  CHECK_THAT(view.output, Catch::Contains("--grid draws the map from straight above; drop --view perspective"));
  const auto azimuth = run(aplnav_binary() + " render map --world " + kTiny + " --grid --azimuth 30 -o " + dir.file("x.png"));
  CHECK(azimuth.exit_code == 2);
  CHECK_THAT(azimuth.output, Catch::Contains("drop --azimuth"));
  const auto zero = run(aplnav_binary() + " render map --world " + kTiny + " --grid --grid-step 0 -o " + dir.file("x.png"));
  CHECK(zero.exit_code == 2);
  CHECK_THAT(zero.output, Catch::Contains("--grid-step 0: give a grid step of more than 0 m"));
  const auto fine = run(aplnav_binary() + " render map --world " + kTiny + " --grid --grid-step 0.001 -o " + dir.file("x.png"));
  CHECK(fine.exit_code == 2);
  CHECK_THAT(fine.output, Catch::Contains("grid step 0.001 m: its lines would lie") && Catch::Contains("give a step of at least"));
  CHECK_FALSE(std::filesystem::exists(dir.file("x.png")));
}

}  // namespace
}  // namespace aplnav::test
