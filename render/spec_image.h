// The specification image (the paper's Figs. 1 and 6): the rules drawn on the map; given the strengths
// left after learning, the initial specification (left) beside the final one (right) whose rules are
// faded by how much their importance dropped. Optionally a path on each side (e.g. a task's path
// under the initial and under the final weights, as in Fig. 1).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/map_drawing.h"
#include "render/renderer.h"
#include "worlds/world.h"

namespace aplnav::render {

struct SpecScene {
  std::string title = "Specification";
  std::vector<RuleDrawing> rules;      // at their initial strength (usually 1)
  std::vector<double> final_strengths; // one per rule: draw the final side; empty: one map only
  std::string left_caption = "initial specification";
  std::string right_caption = "final specification";
  std::optional<PathDrawing> left_path;
  std::optional<PathDrawing> right_path;
};

struct SpecImageOptions {
  int width = 1280;
  int height = 720;
};

struct SpecImage {
  Image image;
  Projection left;
  std::optional<Projection> right;
  PixelRect left_rect, right_rect;
};

// @throws InputError if final_strengths is neither empty nor one per rule; std::invalid_argument if
//   the size exceeds the renderer's maximum.
SpecImage render_spec_image(Renderer& renderer, const World& world, const SpecScene& scene,
                            const SpecImageOptions& options = {});

}  // namespace aplnav::render
