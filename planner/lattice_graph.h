// The facility as a doubly weighted directed multigraph on a square lattice (paper section 3.1, 3.3.1):
// vertices are lattice points in free space with clearance for the robot's disc, every 16-connected
// move between two such points whose straight segment keeps that clearance is a pair of parallel edges,
// one at full speed and one slow, with time t(e) = length / speed. The graph a world builds is
// rule-independent: its slow edges run at half speed (the paper's model). Speed zones of other factors
// re-time the slow edges of the moves they touch in a copy (with_slow_factors, made by
// planner::speed_zone_graph for a rule set). Immutable after construction and safe to share between
// threads.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "worlds/geometry.h"
#include "worlds/world.h"

namespace aplnav::planner {

// How the lattice graph is built from a world.
struct LatticeOptions {
  double spacing_m = 1.0;       // lattice step [m]
  double robot_radius_m = 0.3;  // clearance kept from obstacles and impassable areas [m]
  double v_max_mps = 1.0;       // full speed [m/s]; the slow parallel edge runs at half of it (kSlowFactor)
  int connectivity = 16;        // 16 (default) or 8 neighbours per vertex
  // How far a task endpoint area's point of interest, or a point x,y given as an endpoint, may lie
  // from the graph vertex it snaps to [m]; 0 (default): two lattice steps. Infinity accepts any
  // distance (the readiness check builds so and judges the distances itself). It changes no vertex
  // or edge, only which endpoints are refused.
  double snap_tolerance_m = 0.0;
};

// The snap tolerance in effect [m]: options.snap_tolerance_m, or two lattice steps when it is 0.
double snap_limit_m(const LatticeOptions& options);

// Which of the two parallel edges of a move: the full-speed one or the slow one.
enum class Speed : std::uint8_t { kFull = 0, kSlow = 1 };

// The slow edge's share of v_max outside every speed zone: half speed (the paper's model, and the
// default factor of a speed limit, kDefaultSpeedFactor in worlds/rules.h).
inline constexpr double kSlowFactor = 0.5;

// One directed edge.
struct Edge {
  int from = -1;
  int to = -1;
  double length_m = 0.0;
  double speed_mps = 0.0;
  double time_s = 0.0;  // t(e) = length_m / speed_mps
  Speed speed = Speed::kFull;
};

// A transport task of the world, snapped to the graph.
struct GraphTask {
  std::string name;  // "from->to", the world's task name
  int from_area = -1;  // index into World::areas
  int to_area = -1;
  int source = -1;  // vertex s_i
  int target = -1;  // vertex g_i
};

// Layout invariants that callers may rely on (and the search does):
//  - vertices are numbered row-major over the lattice (y, then x, both ascending);
//  - edges are grouped into moves: edges 2m and 2m+1 are the full-speed and the slow edge of move m,
//    with the same `from`, `to` and length; the slow edge runs at a share of v_max in (0, 1]
//    (kSlowFactor in a built graph);
//  - the moves of vertex v are [move_begin(v), move_end(v)) (CSR), so its out-edges are
//    [2 * move_begin(v), 2 * move_end(v)), ordered by target direction;
//  - for every move u->v there is the reverse move v->u (the graph is symmetric) and the graph is
//    strongly connected (only the largest component is kept).
class LatticeGraph {
 public:
  LatticeGraph() = default;

  int num_vertices() const { return static_cast<int>(positions_.size()); }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  int num_moves() const { return static_cast<int>(edges_.size() / 2); }

  // Position of vertex v [m], map frame.
  const Vec2& position(int v) const { return positions_[static_cast<std::size_t>(v)]; }
  const std::vector<Vec2>& positions() const { return positions_; }
  const Edge& edge(int e) const { return edges_[static_cast<std::size_t>(e)]; }
  const std::vector<Edge>& edges() const { return edges_; }
  // t(e) of every edge, flat [s].
  const std::vector<double>& edge_times() const { return edge_time_; }

  // CSR adjacency over moves (see the invariants above).
  int move_begin(int v) const { return move_offset_[static_cast<std::size_t>(v)]; }
  int move_end(int v) const { return move_offset_[static_cast<std::size_t>(v) + 1]; }
  // Target vertex of move m (the `to` of edges 2m and 2m+1), stored flat for the search.
  int move_target(int m) const { return move_target_[static_cast<std::size_t>(m)]; }
  const std::vector<int>& move_offsets() const { return move_offset_; }
  const std::vector<int>& move_targets() const { return move_target_; }

  // Sum of t(e) over all edges of the graph [s]: the upper bound u of penalty weights (section 3.4).
  double total_time_s() const { return total_time_s_; }
  // Shortest edge time [s].
  double min_time_s() const { return min_time_s_; }

  // The world's tasks with their snapped vertices, in the world's order.
  const std::vector<GraphTask>& tasks() const { return tasks_; }
  // The vertex an area's point of interest snapped to, or -1 if it lies farther than the snap
  // tolerance (snap_limit_m) from every vertex (only possible for areas that are no task endpoint).
  int area_vertex(int area) const { return area_vertex_[static_cast<std::size_t>(area)]; }
  // Area ids, parallel to World::areas, so that a graph can name areas without its world.
  const std::vector<std::string>& area_ids() const { return area_ids_; }
  // Index of the area with this id, or -1.
  int find_area(const std::string& id) const;

  // The vertex nearest to p [m] (ties, within 1 nm, to the lower id); -1 only for an empty graph.
  int nearest_vertex(const Vec2& p) const;

  const LatticeOptions& options() const { return options_; }
  // The map's rectangle in the map frame (turned by the map's yaw), for checking that rule polygons
  // lie on the map; a graph made from positions alone (make_graph) has their bounding box.
  const MapRect& map_rect() const { return map_rect_; }
  // Its axis-aligned bounds in the map frame [m].
  const Vec2& map_min() const { return map_min_; }
  const Vec2& map_max() const { return map_max_; }
  // Lattice vertices dropped because they lay outside the largest strongly connected component.
  int dropped_vertices() const { return dropped_vertices_; }
  // Human-readable warnings from construction (e.g. what was dropped).
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Bytes held by the graph's arrays (for the memory budget).
  std::size_t memory_bytes() const;

 private:
  friend LatticeGraph build_lattice_graph(const World& world, const LatticeOptions& options);
  friend LatticeGraph make_graph(std::vector<Vec2> positions, const std::vector<Edge>& edges);
  friend LatticeGraph with_slow_factors(const LatticeGraph& graph, std::span<const double> factors);

  LatticeOptions options_;
  std::vector<Vec2> positions_;
  std::vector<Edge> edges_;
  std::vector<double> edge_time_;
  std::vector<int> move_offset_;  // size num_vertices + 1
  std::vector<int> move_target_;  // size num_moves
  std::vector<GraphTask> tasks_;
  std::vector<int> area_vertex_;
  std::vector<std::string> area_ids_;
  MapRect map_rect_;
  Vec2 map_min_ = Vec2::Zero();
  Vec2 map_max_ = Vec2::Zero();
  double total_time_s_ = 0.0;
  double min_time_s_ = 0.0;
  int dropped_vertices_ = 0;
  std::vector<std::string> warnings_;
};

// The most lattice points a graph may have (before obstacles remove any): 2 million; a finer lattice is
// refused with the numbers. Measured: the facility at 0.06 m (1.1 million points) builds 891783
// vertices and 28.3 million edges in 27 s at a peak of 2.2 GB (`aplnav plan`); `graph export` streams
// that graph's 3.7 GB of JSON in 186 s at a peak of 2.6 GB (measured under load).
inline constexpr long long kMaxLatticePoints = 2'000'000;

// The largest full speed v_max a graph may have [m/s]: far beyond any ground robot, and low enough that edge
// times stay well above the rounding of the costs t(e) + w(e).
inline constexpr double kMaxSpeedMps = 100.0;

// Builds the lattice graph of a world: lattice points from the map's lower-left corner (offset by half
// a step) every `spacing_m`, kept where a disc of `robot_radius_m` around them touches no blocked cell
// and no impassable area; moves to the 8 or 16 lattice neighbours kept where the straight segment keeps
// the same clearance and crosses no impassable area. Only the largest strongly connected component is
// kept (a warning counts what was dropped). Each task endpoint snaps to the vertex nearest its point of
// interest.
// @throws InputError if an option is out of range (spacing <= 0, radius < 0, v_max <= 0, connectivity
//   not 8 or 16, snap tolerance < 0), if no vertex remains, or if an endpoint area's point of interest
//   lies farther than the snap tolerance (snap_limit_m) from every kept vertex (the message names the
//   area).
LatticeGraph build_lattice_graph(const World& world, const LatticeOptions& options = {});

// The vertex a command-line endpoint names: an area id (its snapped point of interest) or a point
// "x,y" [m] (the nearest vertex). `flag` (e.g. "--from") and `world_name` are for the messages.
// @throws InputError for an unknown area (listing the areas), an area without a vertex, a malformed
//   point, or a point farther than the snap tolerance (snap_limit_m) from every vertex.
int resolve_endpoint(const LatticeGraph& graph, const std::string& spec, const std::string& flag,
                     const std::string& world_name);

// True if a disc of `radius_m` swept along the segment from a to b (map frame [m]) stays on the map and
// touches no cell the lattice avoids (obstacle, unknown as obstacle, impassable), tested as the
// lattice's moves are (every half map cell): for legs off the lattice, e.g. from a requested goal to
// its vertex.
bool segment_clear(const World& world, const Vec2& a, const Vec2& b, double radius_m);

// A copy of `graph` whose slow edge of move m runs at factors[m] * v_max, with t(e) = length / speed
// and the totals (total_time_s, min_time_s) recomputed; vertices, moves, full-speed edges, tasks and
// areas are the same. A factor of exactly kSlowFactor gives the very edge a built graph has.
// @throws InternalError if factors.size() != num_moves() or a factor is not in (0, 1].
LatticeGraph with_slow_factors(const LatticeGraph& graph, std::span<const double> factors);

// Builds a graph from explicit vertices and edges, for tests and tools: `edges` lists full-speed and
// slow edges in any order; they are paired into moves by (from, to) and must come in pairs (one
// kFull and one kSlow per ordered vertex pair). No connectivity is enforced, no tasks or areas.
// @throws InternalError if the edges do not pair up or name missing vertices.
LatticeGraph make_graph(std::vector<Vec2> positions, const std::vector<Edge>& edges);

}  // namespace aplnav::planner
