// Authored floor plans: a layout.yaml lists walls and obstacles as rectangles (and door openings cut
// out of them); rasterize() turns it into the map_server image of the world. The embedded worlds'
// map.pgm files are generated this way (`aplnav world rasterize`), reproducibly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "worlds/geometry.h"

namespace aplnav {

struct LayoutRect {
  std::string name;
  Vec2 min_m = Vec2::Zero();  // lower-left corner [m]
  Vec2 max_m = Vec2::Zero();  // upper-right corner [m]
};

struct Layout {
  std::string path;
  double width_m = 0.0;
  double height_m = 0.0;
  double resolution_m = 0.1;
  double wall_thickness_m = 0.0;   // outer walls; 0 for none
  std::vector<LayoutRect> obstacles;
  std::vector<LayoutRect> openings;  // free space cut out of obstacles (doors)
};

// Reads a layout.yaml.
// @throws InputError with file:line for a missing file, syntax error, bad size or rectangle.
Layout load_layout(const std::string& path);

// Rasterizes a layout to an 8-bit grey image in map_server convention (254 free, 0 occupied), rows top
// to bottom. A cell is occupied when its centre lies in an obstacle or the outer wall and in no opening.
std::vector<std::uint8_t> rasterize(const Layout& layout, int& width, int& height);

}  // namespace aplnav
