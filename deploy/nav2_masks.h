// A specification as Nav2 costmap filter masks (`aplnav export nav2`): a keepout mask of the avoid zones
// it still enforces (deploy/enforcement.h), a speed mask of its enforced speed-limit zones, and the
// parameters of Nav2's filter mask servers, costmap filter info servers and KeepoutFilter / SpeedFilter
// plugins that serve them.
//
// Both masks have the world map's size, resolution and origin (yaw included). A zone covers a cell when
// the cell's centre (OccupancyGrid::cell_center, map frame) lies inside or on its polygon.
//  - keepout.yaml + keepout.pgm: trinary; black (OccupancyGrid 100, lethal in the KeepoutFilter) in the
//    zones and in the world's impassable areas (the planner never enters them, whatever the map image
//    shows there), white (0) elsewhere. Filter info type 0, base 0, multiplier 1.
//  - speed.yaml + speed.pgm: scale mode with free_thresh 0 and occupied_thresh 1 (as Nav2's speed filter
//    tutorial), so that Nav2's map_server reads a pixel p as rint((255 - p) / 255 * 100). Every cell of a
//    zone holds its speed factor as a percent of the robot's maximum speed, rint(100 * factor) clamped to
//    [1, 100]; 0 (white) means no limit. Where zones overlap the slowest wins. That is the factor the
//    planner's slow edges run at in the zone (the slowest zone a move touches, planner/constraints.h), to
//    the percent Nav2's mask holds. Filter info type 1
//    (percent of maximum speed), base 0, multiplier 1: Nav2's SpeedFilter computes
//    speed_limit = base + multiplier * mask value = the percent itself.
// Roads have no mask: Nav2's filters cannot say "this way only"; the route and RMF graphs carry them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "deploy/enforcement.h"
#include "planner/scenario.h"
#include "worlds/image_io.h"
#include "worlds/occupancy_map.h"
#include "worlds/rules.h"

namespace aplnav::deploy {

// Mask cells in OccupancyGrid order (row 0 is the bottom row), the world grid's size.
using MaskCells = std::vector<std::int8_t>;

// Calls f(ix, iy) for every cell of `grid` whose centre lies inside or on `polygon`.
template <class F>
void for_each_cell_in(const OccupancyGrid& grid, const Polygon& polygon, F&& f);

// 100 in the cells of the given zones, 0 elsewhere.
MaskCells keepout_cells(const OccupancyGrid& grid, const std::vector<const Rule*>& zones);
// The percent of v_max of the slowest given speed-limit zone in each cell, 0 outside them.
MaskCells speed_cells(const OccupancyGrid& grid, const std::vector<const Rule*>& zones);

// The mask value of a speed factor: rint(100 * factor) clamped to [1, 100].
int speed_percent(double factor);
// The grey pixel that Nav2's map_server reads as `value` (0..100) in scale mode with free_thresh 0 and
// occupied_thresh 1, and that reading itself.
std::uint8_t speed_pixel(int value);
int nav2_scale_value(std::uint8_t pixel);

// The masks of a specification.
struct Nav2Masks {
  MaskCells keepout;
  MaskCells speed;
  std::vector<std::string> keepout_rules;  // ids of the avoid rules drawn
  std::vector<std::string> impassable;     // ids of the world's impassable areas drawn
  std::vector<std::string> speed_rules;    // ids of the speed-limit rules drawn
  std::vector<std::string> left_out;       // "id (importance I)" of avoid and speed rules not enforced
};

// The masks of weights w on the scenario's world, by `enf` (enforcement(scenario, w, threshold)).
Nav2Masks nav2_masks(const planner::Scenario& scenario, const Enforcement& enf);

// What export_nav2 wrote.
struct Nav2Export {
  Nav2Masks masks;
  std::vector<std::string> files;  // absolute paths, in writing order
};

// Writes keepout.yaml, keepout.pgm, speed.yaml, speed.pgm and nav2_params.yaml into `dir` (created if
// missing). `label` (e.g. "weights initial") heads the files' comments.
// @throws InputError naming the file if something cannot be written.
Nav2Export export_nav2(const planner::Scenario& scenario, const planner::Weights& w, double threshold,
                       const std::string& dir, const std::string& label);

// Writes one mask as a map_server map: `yaml_path` and the PGM beside it (same name, .pgm), the size and
// resolution of `grid`, the origin (x, y, yaw) of `map`. Keepout: trinary, lethal cells (100) black, the
// others white. Speed: scale mode (free_thresh 0, occupied_thresh 1), each cell's value 0..100 as the
// grey speed_pixel(value). `comment` heads the YAML.
// @throws InputError naming the file if it cannot be written.
void write_keepout_mask(const OccupancyGrid& grid, const MapMetadata& map, const MaskCells& cells,
                        const std::string& yaml_path, const std::string& comment);
void write_speed_mask(const OccupancyGrid& grid, const MapMetadata& map, const MaskCells& cells,
                      const std::string& yaml_path, const std::string& comment);

// The nav2_params.yaml text for masks written in `dir` (absolute).
std::string nav2_params_yaml(const std::string& dir, const std::string& label);

// A picture of the masks on the map (RGB, rows top to bottom, one pixel per cell): free space white,
// obstacles dark grey, keepout cells red, speed cells blue, darker for slower.
Image masks_picture(const OccupancyGrid& grid, const MaskCells& keepout, const MaskCells& speed);

// ---------------------------------------------------------------------------------------------------------

template <class F>
void for_each_cell_in(const OccupancyGrid& grid, const Polygon& polygon, F&& f) {
  if (polygon.points.empty() || grid.width() == 0 || grid.height() == 0) return;
  // the cells whose centres can lie in the polygon: the index box of its points (the map from points
  // to cell indices is affine, so the polygon's image lies in the box of its points' images)
  int x0 = grid.width(), y0 = grid.height(), x1 = -1, y1 = -1;
  for (const Vec2& p : polygon.points) {
    int ix = 0, iy = 0;
    grid.cell_of(p, ix, iy);
    x0 = std::min(x0, ix - 1), y0 = std::min(y0, iy - 1);
    x1 = std::max(x1, ix + 1), y1 = std::max(y1, iy + 1);
  }
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, grid.width() - 1), y1 = std::min(y1, grid.height() - 1);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      if (polygon.contains(grid.cell_center(ix, iy))) f(ix, iy);
    }
  }
}

}  // namespace aplnav::deploy
