// The query image (the paper's Fig. 5): the map with both alternative paths of a query in distinct
// colours, start and goal marked and labelled, every rule of the specification drawn, the rules each
// path violates highlighted in that path's colour, and a side panel with the legend (A and B), each
// path's duration and its list of violated rules.
#pragma once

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

}  // namespace aplnav::render
