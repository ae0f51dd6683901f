// Inline worlds and small graphs for the planner tests.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/weights.h"
#include "worlds/world.h"

namespace aplnav::planner::testing {

// A world of w x h metres at 0.1 m cells, free inside an outer wall of one cell, with the given
// blocked rectangles [x0, y0, x1, y1] in metres.
inline World box_world(double w_m, double h_m, const std::vector<std::vector<double>>& blocks = {}) {
  const double res = 0.1;
  const int w = static_cast<int>(w_m / res + 0.5), h = static_cast<int>(h_m / res + 0.5);
  std::vector<std::int8_t> data(static_cast<std::size_t>(w) * h, 0);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const double x = (ix + 0.5) * res, y = (iy + 0.5) * res;
      bool blocked = ix == 0 || iy == 0 || ix == w - 1 || iy == h - 1;
      for (const auto& b : blocks) blocked = blocked || (x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]);
      data[static_cast<std::size_t>(iy) * w + ix] = blocked ? 100 : 0;
    }
  }
  World world;
  world.name = "inline";
  world.grid = OccupancyGrid(w, h, res, Vec2::Zero(), std::move(data));
  world.finalize();
  return world;
}

// Adds an endpoint area (a square of side 1 m around poi) and returns its index.
inline int add_endpoint(World& world, const std::string& id, Vec2 poi) {
  Area a;
  a.id = id;
  a.kind = AreaKind::kStorage;
  a.polygon.points = {poi + Vec2(-0.5, -0.5), poi + Vec2(0.5, -0.5), poi + Vec2(0.5, 0.5), poi + Vec2(-0.5, 0.5)};
  a.poi = poi;
  a.endpoint = true;
  world.areas.push_back(a);
  return static_cast<int>(world.areas.size()) - 1;
}

// Every ordered pair of endpoint areas as tasks, then finalize().
inline void add_all_tasks(World& world) {
  world.tasks.clear();
  for (std::size_t i = 0; i < world.areas.size(); ++i) {
    for (std::size_t j = 0; j < world.areas.size(); ++j) {
      if (i != j && world.areas[i].endpoint && world.areas[j].endpoint) {
        world.tasks.push_back({static_cast<int>(i), static_cast<int>(j)});
      }
    }
  }
  world.finalize();
}

// The graph `rules` plan on: `g` re-timed for their speed zones (planner::speed_zone_graph), or `g`.
inline LatticeGraph zone_graph(const LatticeGraph& g, const RuleSet& rules) {
  std::optional<LatticeGraph> timed = speed_zone_graph(g, rules);
  return timed ? std::move(*timed) : g;
}

// A full- and a half-speed edge between a and b, both ways, with times t and 2t.
inline void add_move_pair(std::vector<Edge>& edges, int a, int b, double t) {
  for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, a}}) {
    edges.push_back({u, v, t, 1.0, t, Speed::kFull});
    edges.push_back({u, v, t, 0.5, 2 * t, Speed::kSlow});
  }
}

// A weight vector written inline, e.g. W({2.0, 3.0}).
inline Weights W(std::initializer_list<double> values) {
  Weights w(static_cast<Eigen::Index>(values.size()));
  Eigen::Index k = 0;
  for (const double v : values) w[k++] = v;
  return w;
}

// (appended step by step: GCC 12 warns falsely (-Wrestrict) about `std::string + literal` here)
inline std::string tiny_dir() {
  std::string dir = APLNAV_SOURCE_DIR;
  dir.append("/worlds/tiny");
  return dir;
}
inline std::string facility_rules(const std::string& name) {
  std::string path = APLNAV_SOURCE_DIR;
  path.append("/worlds/facility/rules/").append(name).append(".yaml");
  return path;
}

}  // namespace aplnav::planner::testing
