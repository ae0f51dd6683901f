// The map picture for placing areas (`aplnav render map --grid`): the map straight down with a metre
// grid of the map frame (a turned map shows turned under grid lines that stay upright), axes with
// their coordinates labelled, a scale bar, the rules, and every area outlined with its point of
// interest and labelled with its display name (its id when it has none). Coordinates can be read off
// it to within a grid step.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "render/map_drawing.h"
#include "render/renderer.h"
#include "worlds/world.h"

namespace aplnav::render {

struct GridMapOptions {
  int width = 1280;
  int height = 720;
  double step_m = 0.0;  // grid step [m]; 0: chosen from the map's size and the picture's (see below)
};

struct GridMapImage {
  Image image;
  Projection map;                  // where map points land
  PixelRect map_rect;              // the grid's frame in the image
  double step_m = 0.0;             // the grid step used [m]
  Vec2 min_corner = Vec2::Zero();  // the frame's corners [m], map frame: the map's bounds
  Vec2 max_corner = Vec2::Zero();
  std::vector<double> xs;          // the vertical grid lines' x [m]
  std::vector<double> ys;          // the horizontal grid lines' y [m]
  int label_every_x = 1;           // every how many lines carries its coordinate
  int label_every_y = 1;
  double scale_bar_m = 0.0;        // the scale bar's length [m]
  PixelRect scale_bar;             // and where it is drawn
};

// The colours of the grid: lines, the lines of x = 0 and y = 0, areas.
namespace palette {
inline constexpr Rgba kGrid{0.55f, 0.70f, 0.92f, 1.0f};
inline constexpr Rgba kGridZero{0.10f, 0.30f, 0.80f, 1.0f};
inline constexpr Rgba kArea{0.00f, 0.45f, 0.52f, 1.0f};
}  // namespace palette

// The most grid lines an automatic step draws (both directions together), and the least distance
// between lines it accepts [px].
inline constexpr int kMaxAutoGridLines = 30;
inline constexpr double kMinAutoGridSpacingPx = 24.0;
// The least distance between lines of a step that is given [px]: closer lines would merge.
inline constexpr double kMinGridSpacingPx = 4.0;

// The multiples of `step` within [lo, hi] (with a relative tolerance of 1e-9 of the step at both
// ends), in increasing order.
std::vector<double> grid_values(double lo, double hi, double step);

// A grid coordinate as labelled: as many decimals as the step has (5 -> "5", 0.5 -> "-2.5", 0.25 ->
// "0.25"), never "-0".
std::string grid_label(double value, double step);

// The pixel row or column a grid line lies in, for its projected coordinate: the pixel it falls in.
inline int grid_line_pixel(double projected) { return static_cast<int>(std::floor(projected)); }

// The picture of `world` with its grid through `renderer` (whose model must be the world's): the
// given rules drawn as render map draws them, the world's areas on top. With options.step_m 0 the step
// is the smallest of 1, 2 or 5 times a power of ten [m] that draws at most kMaxAutoGridLines lines and
// lines at least kMinAutoGridSpacingPx apart.
// @throws InputError when options.step_m is negative or not finite, or draws lines closer than
//   kMinGridSpacingPx in this picture (naming the step, the spacing and the smallest step that fits)
//   or fewer than two lines across the map either way (naming the largest step that draws two),
//   or when the picture leaves less than 100 px each way for the map beside its title and coordinates.
GridMapImage render_grid_map_image(Renderer& renderer, const World& world, const std::vector<RuleDrawing>& rules,
                                   const GridMapOptions& options = {});

}  // namespace aplnav::render
