#include "worlds/geometry.h"

#include <catch2/catch.hpp>

using aplnav::Polygon;
using aplnav::Vec2;

namespace {
Polygon square(double x0, double y0, double x1, double y1) {
  return Polygon{{Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)}};
}
}  // namespace

TEST_CASE("polygon: contains interior and boundary, not exterior") {
  const Polygon p = square(0, 0, 2, 1);
  CHECK(p.contains(Vec2(1, 0.5)));
  CHECK(p.contains(Vec2(0, 0.5)));   // on an edge
  CHECK(p.contains(Vec2(2, 1)));     // a corner
  CHECK_FALSE(p.contains(Vec2(2.01, 0.5)));
  CHECK_FALSE(p.contains(Vec2(-1, -1)));
}

TEST_CASE("polygon: area, signed area and centroid of a rectangle") {
  const Polygon p = square(1, 2, 4, 4);
  CHECK(p.area() == Approx(6.0));
  CHECK(p.signed_area() == Approx(6.0));
  Polygon cw{{p.points.rbegin(), p.points.rend()}};
  CHECK(cw.signed_area() == Approx(-6.0));
  CHECK(p.centroid().x() == Approx(2.5));
  CHECK(p.centroid().y() == Approx(3.0));
}

TEST_CASE("polygon: concave polygon containment") {
  // an L shape
  const Polygon l{{Vec2(0, 0), Vec2(3, 0), Vec2(3, 1), Vec2(1, 1), Vec2(1, 3), Vec2(0, 3)}};
  CHECK(l.contains(Vec2(0.5, 2.5)));
  CHECK(l.contains(Vec2(2.5, 0.5)));
  CHECK_FALSE(l.contains(Vec2(2, 2)));
  CHECK(aplnav::polygon_defect(l) == std::nullopt);
}

TEST_CASE("segments: crossing, touching, collinear overlap and disjoint") {
  CHECK(aplnav::segments_intersect(Vec2(0, 0), Vec2(2, 2), Vec2(0, 2), Vec2(2, 0)));
  CHECK(aplnav::segments_intersect(Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(1, 5)));
  CHECK(aplnav::segments_intersect(Vec2(0, 0), Vec2(2, 0), Vec2(1, 0), Vec2(3, 0)));
  CHECK_FALSE(aplnav::segments_intersect(Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(3, 0)));
  CHECK_FALSE(aplnav::segments_intersect(Vec2(0, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0.4, 0.6)));
}

TEST_CASE("polygon: segment intersection test") {
  const Polygon p = square(0, 0, 1, 1);
  CHECK(p.intersects_segment(Vec2(-1, 0.5), Vec2(2, 0.5)));  // passes through
  CHECK(p.intersects_segment(Vec2(0.5, 0.5), Vec2(0.6, 0.6)));  // inside
  CHECK_FALSE(p.intersects_segment(Vec2(-1, 2), Vec2(2, 2)));
}

TEST_CASE("polygon defects: too few points, zero area, self-intersection, duplicates") {
  CHECK_THAT(*aplnav::polygon_defect(Polygon{{Vec2(0, 0), Vec2(1, 0)}}),
             Catch::Contains("has 2 points; a polygon needs at least 3"));
  CHECK_THAT(*aplnav::polygon_defect(Polygon{{Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}}), Catch::Contains("zero area"));
  const Polygon bowtie{{Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}};
  CHECK_THAT(*aplnav::polygon_defect(bowtie), Catch::Contains("self-intersecting"));
  const Polygon dup{{Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(1, 1)}};
  CHECK_THAT(*aplnav::polygon_defect(dup), Catch::Contains("repeats point"));
  const Polygon spike{{Vec2(0, 0), Vec2(2, 0), Vec2(2, 2), Vec2(2, 1)}};
  CHECK(aplnav::polygon_defect(spike).has_value());
  CHECK(aplnav::polygon_defect(square(0, 0, 1, 1)) == std::nullopt);
}
