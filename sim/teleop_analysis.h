// Rule compliance of a driven (or planned) trajectory: time to goal, path length, time in each avoid
// zone, time and distance above the limit in each speed zone, distance against each one-way road,
// distance along each road, for the rules of worlds/rules.h (sim/ stays independent of the planner).
// Pure computation on timed positions.
//
// Every piece between two consecutive samples counts for the zone that holds its midpoint (boundary
// included), with its duration, its length and its speed = length / duration. A piece drives against a
// road when its heading lies within 45 degrees of the road's opposite direction, along it when within
// 45 degrees of its direction (the planner's mapping of roads to edges). Two-way roads are split into
// two lanes along the direction through the polygon's centroid, right-hand traffic as in the planner:
// right of the direction the lane runs with it, left of it against it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "worlds/geometry.h"
#include "worlds/rules.h"

namespace aplnav::sim {

struct TimedPoint {
  double t_s = 0;
  Vec2 p = Vec2::Zero();  // [m]
};

struct ZoneFigures {
  std::string id;
  RuleType kind = RuleType::kAvoid;
  double time_inside_s = 0;
  double distance_inside_m = 0;
  double time_over_limit_s = 0;      // speed zones
  double distance_over_limit_m = 0;  // speed zones
  double max_speed_mps = 0;          // speed zones: fastest piece inside
  double distance_along_m = 0;       // roads: with the direction of travel (road use)
  double distance_against_m = 0;     // roads: against it
};

struct TrajectoryFigures {
  bool reached = false;
  double time_to_goal_s = -1;  // first time within the goal tolerance; -1 if never
  double duration_s = 0;       // first to last sample
  double path_length_m = 0;    // until the goal was reached (or the end)
  std::vector<ZoneFigures> zones;  // in the order of the zones given
};

// Figures of a trajectory (samples in time order) for each rule's zone, counted until the goal is
// first within `goal_tolerance_m` (or to the end when it never is). A speed limit allows
// factor * v_max_mps, with 1% tolerance.
TrajectoryFigures analyze_trajectory(const std::vector<TimedPoint>& samples, const RuleSet& rules, double v_max_mps,
                                     const Vec2& goal, double goal_tolerance_m);

// A polyline driven at the given speed per segment, sampled every `spacing_m` metres at least (with
// each vertex kept), starting at t = 0: planner paths in the same form as driven trajectories.
std::vector<TimedPoint> timed_polyline(const std::vector<Vec2>& points, const std::vector<double>& speed_mps,
                                       double spacing_m = 0.05);

// The figures as JSON, as `aplnav teleop analyze --json` prints each column: reached, time_to_goal_s
// (null if never), duration_s, path_length_m, and per zone id its kind, time and distance inside, for
// speed limits time and distance over the limit and the fastest speed, for roads the distance along and
// against.
nlohmann::ordered_json figures_json(const TrajectoryFigures& figures);

}  // namespace aplnav::sim
