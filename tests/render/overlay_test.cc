// Overlay shapes: strip decomposition of polygon fills, and the geoms each primitive makes.
#include "render/overlay.h"

#include <catch2/catch.hpp>

namespace aplnav::render {
namespace {

double strips_area(const std::vector<Strip>& strips) {
  double a = 0;
  for (const Strip& s : strips) a += (s.x1 - s.x0) * (s.y1 - s.y0);
  return a;
}

TEST_CASE("overlay: a rectangle fills with exactly one strip") {
  const Polygon rect{{{1, 1}, {4, 1}, {4, 3}, {1, 3}}};
  const auto strips = polygon_strips(rect, 0.1);
  REQUIRE(strips.size() == 1);
  CHECK(strips[0].x0 == Approx(1));
  CHECK(strips[0].x1 == Approx(4));
  CHECK(strips[0].y0 == Approx(1));
  CHECK(strips[0].y1 == Approx(3));
}

TEST_CASE("overlay: an L-shaped polygon fills exactly with two strips") {
  const Polygon l{{{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 3}, {0, 3}}};
  const auto strips = polygon_strips(l, 0.1);
  CHECK(strips.size() == 2);
  CHECK(strips_area(strips) == Approx(l.area()));
}

TEST_CASE("overlay: slanted edges fill within the resolution, without overlaps") {
  const Polygon tri{{{0, 0}, {4, 0}, {2, 3}}};
  const double res = 0.05;
  const auto strips = polygon_strips(tri, res);
  CHECK(strips.size() == 60);
  // midpoint sampling: the strips' area equals the triangle's to second order
  CHECK(strips_area(strips) == Approx(tri.area()).epsilon(0.01));
  for (const Strip& s : strips) CHECK(s.y1 - s.y0 <= res + 1e-12);
  for (std::size_t i = 0; i < strips.size(); ++i) {
    for (std::size_t j = i + 1; j < strips.size(); ++j) {
      const bool overlap = strips[i].x0 < strips[j].x1 - 1e-9 && strips[j].x0 < strips[i].x1 - 1e-9 &&
                           strips[i].y0 < strips[j].y1 - 1e-9 && strips[j].y0 < strips[i].y1 - 1e-9;
      CHECK_FALSE(overlap);
    }
  }
}

TEST_CASE("overlay: a U-shaped polygon has two strips side by side in its arms") {
  const Polygon u{{{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}};
  const auto strips = polygon_strips(u, 0.1);
  CHECK(strips.size() == 3);
  CHECK(strips_area(strips) == Approx(u.area()));
}

TEST_CASE("overlay: collinear path points are merged into one band") {
  Overlay o;
  std::vector<Vec2> line;
  for (int i = 0; i <= 20; ++i) line.emplace_back(0.5 * i, 2.0);
  o.polyline(line, 0.3, Rgba{1, 0, 0, 1}, 0.1);
  // one box and two round ends
  REQUIRE(o.geoms().size() == 3);
  CHECK(o.geoms()[0].type == mjGEOM_BOX);
  CHECK(o.geoms()[0].size[0] == Approx(5.0));
  CHECK(o.geoms()[0].size[1] == Approx(0.15));
  // the slab's top is at the requested height
  CHECK(o.geoms()[0].pos[2] + o.geoms()[0].size[2] == Approx(0.1));
}

TEST_CASE("overlay: an L-shaped path has two bands and three discs") {
  Overlay o;
  o.polyline({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}}, 0.2, Rgba{0, 0, 1, 1}, 0.1);
  int boxes = 0, discs = 0;
  for (const mjvGeom& g : o.geoms()) {
    boxes += g.type == mjGEOM_BOX;
    discs += g.type == mjGEOM_CYLINDER;
  }
  CHECK(boxes == 2);
  CHECK(discs == 3);
  // discs are thin slabs too, their tops at the requested height
  for (const mjvGeom& g : o.geoms()) {
    if (g.type != mjGEOM_CYLINDER) continue;
    CHECK(g.size[0] == Approx(0.1));
    CHECK(g.size[2] == Approx(0.5 * Overlay::kSlab));
    CHECK(g.pos[2] + g.size[2] == Approx(0.1));
  }
}

TEST_CASE("overlay: an arrow points from tail to head") {
  Overlay o;
  o.arrow({0, 0}, {2, 0}, 0.1, 0.5, Rgba{0, 1, 0, 1}, 0.1);
  REQUIRE(o.geoms().size() == 4);
  // shaft centred between tail and head, chevron arms behind the head
  CHECK(o.geoms()[0].pos[0] == Approx(1.0));
  CHECK(o.geoms()[1].pos[0] < 2.0);
  CHECK(o.geoms()[1].pos[1] * o.geoms()[2].pos[1] < 0);
}

TEST_CASE("overlay: labels keep their text and anchor height") {
  Overlay o;
  o.label({1, 2}, "start", Rgba{0, 0, 0, 1}, 0.3);
  REQUIRE(o.labels().size() == 1);
  CHECK(o.labels()[0].text == "start");
  CHECK(o.labels()[0].p_W.z() == Approx(0.3));
  CHECK(o.geoms().empty());
}

}  // namespace
}  // namespace aplnav::render
