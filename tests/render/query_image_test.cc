// The query image on the tiny world (minimal MJCF): size, each path's colour where its points project,
// highlighted violations, bad input, and a golden image compared with a tolerance.
#include "render/query_image.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include <catch2/catch.hpp>

#include "planner/scenario.h"
#include "planner/search.h"
#include "render/planner_drawing.h"
#include "render/world_scene.h"
#include "tests/render/render_test_util.h"
#include "worlds/errors.h"

namespace aplnav::render {
namespace {

using test::near_rgb;
using test::pixel_rgb;

// one OpenGL context for the whole test program; MuJoCo warnings abort it
GlContext& gl() {
  test::install_mujoco_handlers();
  static GlContext context;
  return context;
}

int to255(float c) { return static_cast<int>(std::lround(c * 255.0f)); }

// A query on the tiny world: A below the block along a road, B above it through an avoid zone and a
// speed limit.
QueryScene tiny_query() {
  QueryScene q;
  q.subtitle = "query 1: task west -> east";
  q.start = Vec2(1.2, 4.0);
  q.goal = Vec2(10.8, 3.0);
  q.start_label = "west";
  q.goal_label = "east";
  q.rules.push_back({"bottom_road", RuleType::kOneWayRoad, Polygon{{{3, 0.8}, {9, 0.8}, {9, 2.2}, {3, 2.2}}}, Vec2(1, 0), 1.0});
  q.rules.push_back({"quiet_corner", RuleType::kAvoid, Polygon{{{5, 5.8}, {7.5, 5.8}, {7.5, 7.5}, {5, 7.5}}}, Vec2::Zero(), 1.0});
  q.rules.push_back({"slow_gate", RuleType::kSpeedLimit, Polygon{{{8.0, 2.6}, {9.2, 2.6}, {9.2, 5.0}, {8.0, 5.0}}}, Vec2::Zero(), 1.0});
  q.a.points = {{1.2, 4.0}, {2.6, 4.0}, {2.6, 1.5}, {10.8, 1.5}, {10.8, 3.0}};
  q.a.duration_s = 14.6;
  q.b.points = {{1.2, 4.0}, {2.6, 4.0}, {2.6, 6.5}, {8.5, 6.5}, {8.5, 3.0}, {10.8, 3.0}};
  q.b.duration_s = 12.9;
  q.b.violated = {"quiet_corner", "slow_gate"};
  return q;
}

// the tiny world as sim's scene builder makes it, shared by the tests of this file
struct Fixture {
  GlContext& context = gl();
  World world = test::tiny_world();
  ScratchDir dir{"aplnav-render-test"};
  WorldModel wm = build_world_model(world, dir.path());
  const mjModel* model = wm.model.get();
};

// points every `step` metres along a polyline
std::vector<Vec2> samples(const std::vector<Vec2>& pts, double step) {
  std::vector<Vec2> out;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = (pts[i + 1] - pts[i]).norm();
    for (double s = 0; s < len; s += step) out.push_back(pts[i] + (pts[i + 1] - pts[i]) * (s / len));
  }
  out.push_back(pts.back());
  return out;
}

// distance from p to a polyline [m]
double distance_to(const std::vector<Vec2>& pts, const Vec2& p) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec2 d = pts[i + 1] - pts[i];
    const double t = std::clamp((p - pts[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (pts[i] + t * d - p).norm());
  }
  return best;
}

TEST_CASE("query image: default size is 1280 x 720 and the map keeps its aspect ratio") {
  Fixture f;
  Renderer renderer(gl(), *f.model);
  const QueryImage q = render_query_image(renderer, f.world, tiny_query());
  CHECK(q.image.width == 1280);
  CHECK(q.image.height == 720);
  CHECK(q.map_rect.width == 1280 - query_panel_width(1280));
  // metres per pixel are the same along x and y: the map's corners project 12 x 8 m apart
  const auto lo = q.map.to_pixel(Vec2(0, 0)), hi = q.map.to_pixel(Vec2(12, 8));
  REQUIRE(lo);
  REQUIRE(hi);
  CHECK((hi->x() - lo->x()) / 12.0 == Approx((lo->y() - hi->y()) / 8.0).epsilon(0.002));
  test::dump_image(q.image, "tiny_query_1280");
}

TEST_CASE("query image: each path's colour is found at the pixels where its points project") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{960, 540, 4, 150});
  const QueryScene scene = tiny_query();
  const QueryImage q = render_query_image(renderer, f.world, scene, QueryImageOptions{960, 540});
  auto far_from_ends = [&](const Eigen::Vector2d& px) {
    for (const Vec2& e : {scene.start, scene.goal}) {
      if ((px - *q.map.to_pixel(e, layer::kMarker)).norm() < 45) return false;
    }
    return true;
  };
  int checked_a = 0, checked_b = 0;
  for (const Vec2& p : samples(scene.b.points, 0.25)) {
    const auto px = q.map.to_pixel(p, layer::kPath + 0.01);
    REQUIRE(px);
    if (!far_from_ends(*px)) continue;
    INFO("B at (" << p.x() << ", " << p.y() << ") -> " << pixel_rgb(q.image, int(px->x()), int(px->y())));
    CHECK(near_rgb(pixel_rgb(q.image, int(px->x()), int(px->y())), to255(palette::kPathB.r), to255(palette::kPathB.g),
                   to255(palette::kPathB.b), 3));
    ++checked_b;
  }
  for (const Vec2& p : samples(scene.a.points, 0.25)) {
    const auto px = q.map.to_pixel(p, layer::kPath);
    REQUIRE(px);
    // A's centre lies under B where they share the way
    if (!far_from_ends(*px) || distance_to(scene.b.points, p) < 4 * q.m_per_px) continue;
    INFO("A at (" << p.x() << ", " << p.y() << ") -> " << pixel_rgb(q.image, int(px->x()), int(px->y())));
    CHECK(near_rgb(pixel_rgb(q.image, int(px->x()), int(px->y())), to255(palette::kPathA.r), to255(palette::kPathA.g),
                   to255(palette::kPathA.b), 3));
    ++checked_a;
  }
  CHECK(checked_a > 30);
  CHECK(checked_b > 30);

  // where the paths share their first stretch, B's narrow band lies on A's wide one: B at the centre,
  // A beside it
  const auto shared = q.map.to_pixel(Vec2(2.1, 4.0), layer::kPath);
  REQUIRE(shared);
  CHECK(near_rgb(pixel_rgb(q.image, int(shared->x()), int(shared->y())), to255(palette::kPathB.r),
                 to255(palette::kPathB.g), to255(palette::kPathB.b), 3));
  CHECK(near_rgb(pixel_rgb(q.image, int(shared->x()), int(shared->y()) + 3), to255(palette::kPathA.r),
                 to255(palette::kPathA.g), to255(palette::kPathA.b), 3));
}

TEST_CASE("query image: the rules a path violates are outlined in its colour, the others are not") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{960, 540, 0, 150});
  const QueryScene scene = tiny_query();
  const QueryImage q = render_query_image(renderer, f.world, scene, QueryImageOptions{960, 540});
  const Rgba b = palette::kPathB;
  // on the avoid zone's left edge (x = 5) and on the speed limit's right edge (x = 9.2): B's colour
  for (const Vec2& p : {Vec2(5.0, 6.2), Vec2(9.2, 4.0)}) {
    const auto px = q.map.to_pixel(p, layer::kHighlight);
    REQUIRE(px);
    CHECK(near_rgb(pixel_rgb(q.image, int(px->x()), int(px->y())), to255(b.r), to255(b.g), to255(b.b), 3));
  }
  // on the road's edge (not violated): no path colour
  const auto road_edge = q.map.to_pixel(Vec2(6.0, 2.2), layer::kOutline);
  REQUIRE(road_edge);
  const auto c = pixel_rgb(q.image, int(road_edge->x()), int(road_edge->y()));
  CHECK_FALSE(near_rgb(c, to255(b.r), to255(b.g), to255(b.b), 40));
  CHECK_FALSE(near_rgb(c, to255(palette::kPathA.r), to255(palette::kPathA.g), to255(palette::kPathA.b), 40));
}

TEST_CASE("query image: each broken rule is listed with how much of it, in the side panel only") {
  const Rule avoid{"quiet_corner", RuleType::kAvoid, Polygon{}, Vec2::Zero(), {}, 0.5, ""};
  const Rule road{"bottom_road", RuleType::kOneWayRoad, Polygon{}, Vec2(1, 0), {}, 0.5, ""};
  const Rule slow{"slow_gate", RuleType::kSpeedLimit, Polygon{}, Vec2::Zero(), {}, 0.5, ""};
  CHECK(violation_note(avoid, 3.24, 2.0) == "quiet_corner: 3.2 m inside");
  CHECK(violation_note(road, 4.0, 3.0) == "bottom_road: 4.0 m against its direction");
  CHECK(violation_note(slow, 1.8, 2.06) == "slow_gate: 2.1 s above the limit (1.8 m)");

  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{960, 540, 0, 150});
  const QueryScene plain = tiny_query();
  QueryScene noted = plain;
  noted.b.violation_notes = {violation_note(avoid, 3.2, 2.0), violation_note(slow, 1.8, 2.1)};
  const QueryImage p = render_query_image(renderer, f.world, plain, QueryImageOptions{960, 540});
  const QueryImage n = render_query_image(renderer, f.world, noted, QueryImageOptions{960, 540});
  REQUIRE(p.image.pixels.size() == n.image.pixels.size());
  // the map is the same picture; the panel's text differs
  int map_diff = 0, panel_diff = 0;
  for (int y = 0; y < p.image.height; ++y) {
    for (int x = 0; x < p.image.width; ++x) {
      const bool differs = std::memcmp(p.image.pixel(x, y), n.image.pixel(x, y), static_cast<std::size_t>(p.image.channels)) != 0;
      if (!differs) continue;
      const bool in_map = x >= p.map_rect.left && x < p.map_rect.left + p.map_rect.width;
      (in_map ? map_diff : panel_diff) += 1;
    }
  }
  CHECK(map_diff == 0);
  CHECK(panel_diff > 100);
}

TEST_CASE("query image: an unknown violated rule or a one-point path is an input error") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{640, 360, 0, 100});
  QueryScene scene = tiny_query();
  scene.a.violated = {"no_such_rule"};
  CHECK_THROWS_WITH(render_query_image(renderer, f.world, scene, QueryImageOptions{640, 360}),
                    Catch::Contains("no_such_rule") && Catch::Contains("path A"));
  scene = tiny_query();
  scene.b.points = {Vec2(1, 1)};
  CHECK_THROWS_AS(render_query_image(renderer, f.world, scene, QueryImageOptions{640, 360}), InputError);
  CHECK_THROWS_AS(render_query_image(renderer, f.world, tiny_query(), QueryImageOptions{1920, 1080}),
                  aplnav::InternalError);
}

// Queries that differ in every part a query image shows: the paths (one along the block's edge, where
// the obstacle covers part of its band, one through the block), which rules each violates, start and
// goal, the panel's text; and a second rule set (other rules, one faded).
std::vector<QueryScene> varied_queries() {
  std::vector<QueryScene> out;
  const QueryScene base = tiny_query();
  out.push_back(base);
  QueryScene q = base;
  q.a.points = {{1.2, 4.0}, {4.95, 4.0}, {4.95, 6.5}, {10.8, 6.5}, {10.8, 3.0}};
  q.a.violated = {"quiet_corner"};
  q.b.points = {{1.2, 4.0}, {6.0, 4.0}, {10.8, 3.0}};
  q.b.violated = {};
  q.b.violation_notes = {};
  q.subtitle = "query 2: task west -> east";
  out.push_back(q);
  q = base;
  q.start = Vec2(10.8, 3.0);
  q.goal = Vec2(1.2, 4.0);
  q.start_label = "east";
  q.goal_label = "west";
  std::reverse(q.a.points.begin(), q.a.points.end());
  std::reverse(q.b.points.begin(), q.b.points.end());
  std::swap(q.a.violated, q.b.violated);
  q.a.violation_notes = {"quiet_corner: 2.5 m inside", "slow_gate: 1.2 s above the limit (2.4 m)"};
  out.push_back(q);
  q = base;
  q.rules.push_back({"east_strip", RuleType::kTwoWayRoad, Polygon{{{10.0, 0.5}, {11.5, 0.5}, {11.5, 7.0}, {10.0, 6.2}}},
                     Vec2(0, 1), 0.4});
  q.rules[0].strength = 0.2;
  q.a.violated = {"east_strip", "bottom_road"};
  out.push_back(q);
  return out;
}

TEST_CASE("query image cache: every image equals render_query_image's, pixel for pixel") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{960, 540, 0, 150});
  const QueryImageOptions options{960, 540};
  const std::vector<QueryScene> queries = varied_queries();
  // capacity 1: the two rule sets, asked by turns, are drawn again at every change
  QueryImageCache cache(renderer, f.world, options, 1);
  const int order[] = {0, 1, 3, 2, 3, 0, 1};
  for (const int i : order) {
    INFO("query " << i);
    const QueryImage expected = render_query_image(renderer, f.world, queries[static_cast<std::size_t>(i)], options);
    const QueryImage got = cache.render(queries[static_cast<std::size_t>(i)]);
    REQUIRE(got.image.width == expected.image.width);
    REQUIRE(got.image.height == expected.image.height);
    std::size_t differ = 0;
    for (std::size_t k = 0; k < got.image.pixels.size(); ++k) differ += got.image.pixels[k] != expected.image.pixels[k];
    CHECK(differ == 0);
    CHECK(got.map_rect.width == expected.map_rect.width);
    CHECK(got.m_per_px == expected.m_per_px);
    const auto p = got.map.to_pixel(Vec2(3, 3)), e = expected.map.to_pixel(Vec2(3, 3));
    REQUIRE(p);
    REQUIRE(e);
    CHECK((*p - *e).norm() == 0.0);
  }
  CHECK(cache.full_images() == 0);
  CHECK(cache.maps_drawn() == 5);  // 0, 3, 0 (for 2), 3, 0; then 1 is 0's rule set again
  CHECK(cache.size() == 1);

  // room for both: each rule set drawn once
  QueryImageCache roomy(renderer, f.world, options);
  for (const int i : order) roomy.render(queries[static_cast<std::size_t>(i)]);
  CHECK(roomy.maps_drawn() == 2);
  CHECK(roomy.size() == 2);
}

TEST_CASE("query image cache: with multisampling, or a query's bad input, it draws as render_query_image") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{640, 360, 4, 100});
  const QueryImageOptions options{640, 360};
  QueryImageCache cache(renderer, f.world, options);
  const QueryImage expected = render_query_image(renderer, f.world, tiny_query(), options);
  const QueryImage got = cache.render(tiny_query());
  CHECK(got.image.pixels == expected.image.pixels);
  CHECK(cache.full_images() == 1);
  CHECK(cache.maps_drawn() == 0);

  QueryScene bad = tiny_query();
  bad.a.violated = {"no_such_rule"};
  CHECK_THROWS_WITH(cache.render(bad), Catch::Contains("no_such_rule") && Catch::Contains("path A"));
  CHECK_THROWS_AS(QueryImageCache(renderer, f.world, options, 0), aplnav::InternalError);
}

// The study's own case: the embedded facility (walls, shelves, props) with its typical rules, at the
// study's 1280 x 720, queries of optimal paths under the initial and the base weights of several tasks.
TEST_CASE("query image cache: on the facility with its typical rules, images equal render_query_image's") {
  planner::ScenarioOptions o;
  o.rules_path = default_world_dir() + "/rules/typical.yaml";
  const planner::Scenario scenario = planner::Scenario::load(o);
  const planner::LatticeGraph& graph = scenario.graph();
  ScratchDir dir{"aplnav-render-test"};
  const WorldModel wm = build_world_model(scenario.world(), dir.path());
  Renderer renderer(gl(), *wm.model);
  QueryImageCache cache(renderer, scenario.world());
  planner::SearchWorkspace ws;
  const std::size_t step = std::max<std::size_t>(1, graph.tasks().size() / 4);
  int compared = 0;
  for (std::size_t t = 0; t < graph.tasks().size(); t += step) {
    const planner::GraphTask& task = graph.tasks()[t];
    const planner::ConstraintSet& c = scenario.constraints();
    const auto a = planner::shortest_path(graph, c, c.initial_weights(), task.source, task.target, ws);
    const auto b = planner::shortest_path(graph, c, c.base_weights(), task.source, task.target, ws);
    REQUIRE(a);
    REQUIRE(b);
    QueryScene scene;
    scene.rules = rule_drawings(scenario.rules());
    scene.a = path_drawing(graph, c, *a, "A");
    scene.b = path_drawing(graph, c, *b, "B");
    scene.start = graph.position(task.source);
    scene.goal = graph.position(task.target);
    scene.subtitle = "task " + task.name;
    INFO("task " << task.name << ", B violates " << scene.b.violated.size() << " rules");
    const QueryImage expected = render_query_image(renderer, scenario.world(), scene);
    const QueryImage got = cache.render(scene);
    CHECK(got.image.pixels == expected.image.pixels);
    ++compared;
  }
  CHECK(compared >= 4);
  CHECK(cache.maps_drawn() == 1);
  CHECK(cache.full_images() == 0);
}

// The golden image: the tiny world's query at 640 x 360, on sim's scene of the tiny world. Regenerate after an intended change of the
// picture with APLNAV_UPDATE_GOLDEN=1 and look at it before committing.
TEST_CASE("query image: the tiny world's query matches its golden image within a tolerance") {
  Fixture f;
  Renderer renderer(gl(), *f.model, RendererOptions{640, 360, 4, 100});
  const QueryImage q = render_query_image(renderer, f.world, tiny_query(), QueryImageOptions{640, 360});
  const std::string golden = std::string(APLNAV_SOURCE_DIR) + "/tests/render/golden/tiny_query.png";
  const char* update = std::getenv("APLNAV_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::filesystem::create_directories(std::filesystem::path(golden).parent_path());
    write_png(golden, q.image.width, q.image.height, 3, q.image.pixels);
    WARN("golden image rewritten: " << golden);
  }
  const Image expected = read_image(golden);
  REQUIRE(expected.width == q.image.width);
  REQUIRE(expected.height == q.image.height);
  REQUIRE(expected.channels == 3);
  // tolerance: small differences anywhere (rasterisation, antialiasing), large ones in few pixels
  double sum = 0;
  int large = 0;
  for (std::size_t i = 0; i < expected.pixels.size(); i += 3) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(expected.pixels[i + c]) - int(q.image.pixels[i + c]));
      sum += d;
      worst = std::max(worst, d);
    }
    large += worst > 48;
  }
  const double mean = sum / expected.pixels.size();
  const double large_share = double(large) / (expected.width * expected.height);
  INFO("mean absolute difference " << mean << ", share of pixels off by more than 48: " << large_share);
  CHECK(mean < 1.5);
  CHECK(large_share < 0.005);
  test::dump_image(q.image, "tiny_query_640");
}

}  // namespace
}  // namespace aplnav::render
