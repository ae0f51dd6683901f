// The query image (the paper's Fig. 5): the map with both alternative paths of a query in distinct
// colours, start and goal marked and labelled, every rule of the specification drawn, the rules each
// path violates highlighted in that path's colour, and a side panel with the legend (A and B), each
// path's duration and its list of violated rules.
#pragma once

#include <cstddef>
#include <list>
#include <string>
#include <vector>

#include "render/map_drawing.h"
#include "render/renderer.h"
#include "worlds/world.h"

namespace aplnav::render {

struct QueryScene {
  std::string title = "Which path should the robot take?";
  std::string subtitle;  // e.g. "query 3: task west -> east"
  Vec2 start = Vec2::Zero();
  Vec2 goal = Vec2::Zero();
  std::string start_label = "start";
  std::string goal_label = "goal";
  std::vector<RuleDrawing> rules;
  PathDrawing a;  // drawn in palette::kPathA, named "A" unless named
  PathDrawing b;  // palette::kPathB, "B"
};

struct QueryImageOptions {
  int width = 1280;
  int height = 720;
};

struct QueryImage {
  Image image;
  Projection map;      // where map points land
  PixelRect map_rect;  // the map's part of the image
  double m_per_px = 0; // on the floor
};

// The side panel's width for an image of this width [px].
int query_panel_width(int image_width);

// Draws the query image through `renderer`, whose model must be `world`'s.
// @throws InputError if a path names a violated rule that is not among the scene's rules, or has fewer
//   than two points; std::invalid_argument if the size exceeds the renderer's maximum.
QueryImage render_query_image(Renderer& renderer, const World& world, const QueryScene& scene,
                              const QueryImageOptions& options = {});

// Query images as render_query_image draws them, pixel for pixel, at less cost per query when many
// queries share a rule set (a study participant's queries all do). The map with every rule, the part
// that depends on the rule set only, is drawn once and kept for the last `capacity` rule sets (about
// 2 MB each at 1280 x 720). A query then draws its own part of the map (the highlighted rules, the
// paths, start and goal, which lie above every rule) with the obstacles, which may cover it, and
// everything but its own shapes in a key colour; it takes the kept map wherever the key shows, then
// draws the labels and the panel as usual. That is exact because the query's shapes are opaque and
// lie above every rule (map_drawing.h's layers), so wherever they show in the full picture they show
// alone. Where it would not be (a renderer with multisampling, whose edges blend; a translucent shape;
// shapes that take every key colour) the image is drawn in full.
// Use from the renderer's thread; one cache per renderer.
class QueryImageCache {
 public:
  // `renderer`'s model must be `world`'s; both must outlive the cache.
  // @throws InternalError if capacity is 0.
  QueryImageCache(Renderer& renderer, const World& world, QueryImageOptions options = {}, std::size_t capacity = 64);

  // The query image, as render_query_image(renderer, world, scene, options) would draw it.
  // @throws as render_query_image.
  QueryImage render(const QueryScene& scene);

  // Rule sets whose map is kept.
  std::size_t size() const { return maps_.size(); }
  // Maps of rule sets drawn so far (each rule set's first query, and again after it was dropped).
  int maps_drawn() const { return maps_drawn_; }
  // Images drawn in full (see above).
  int full_images() const { return full_images_; }

 private:
  struct Map {
    std::string key;  // the rule set, as drawn
    Image pixels;     // the map rect with every rule
  };
  const Image& map_of(const QueryScene& scene);

  Renderer& renderer_;
  const World& world_;
  QueryImageOptions options_;
  std::size_t capacity_;
  std::list<Map> maps_;  // most recently used first
  int maps_drawn_ = 0;
  int full_images_ = 0;
};

}  // namespace aplnav::render
