// Zone figures of trajectories.
#include "sim/teleop_analysis.h"

#include <algorithm>
#include <cmath>

namespace aplnav::sim {

namespace {

const double kCos45 = std::cos(M_PI / 4);

// +1 along `dir`, -1 against it, 0 across (strictly within 45 degrees counts)
int sense(const Vec2& d, const Vec2& dir) {
  const double len = d.norm();
  if (len <= 0) return 0;
  const double c = d.dot(dir) / len;
  if (c > kCos45 + 1e-12) return 1;
  if (c < -kCos45 - 1e-12) return -1;
  return 0;
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

TrajectoryFigures analyze_trajectory(const std::vector<TimedPoint>& samples, const RuleSet& rules, double v_max_mps,
                                     const Vec2& goal, double goal_tolerance_m) {
  TrajectoryFigures f;
  const std::vector<Rule>& zones = rules.rules;
  for (const Rule& z : zones) {
    ZoneFigures zf;
    zf.id = z.id;
    zf.kind = z.type;
    f.zones.push_back(zf);
  }
  if (samples.empty()) return f;
  f.duration_s = samples.back().t_s - samples.front().t_s;
  std::vector<Vec2> centroids;
  for (const auto& z : zones) centroids.push_back(z.polygon.centroid());

  // the goal: the first sample within the tolerance ends the count
  std::size_t end = samples.size() - 1;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if ((samples[i].p - goal).norm() <= goal_tolerance_m) {
      f.reached = true;
      f.time_to_goal_s = samples[i].t_s - samples.front().t_s;
      end = i;
      break;
    }
  }

  // each piece counts for the zones holding its midpoint
  for (std::size_t i = 0; i < end; ++i) {
    const Vec2 d = samples[i + 1].p - samples[i].p;
    const double len = d.norm();
    const double dt = samples[i + 1].t_s - samples[i].t_s;
    f.path_length_m += len;
    const Vec2 mid = samples[i].p + 0.5 * d;
    const double speed = dt > 0 ? len / dt : 0;
    for (std::size_t k = 0; k < zones.size(); ++k) {
      const Rule& z = zones[k];
      if (!z.polygon.contains(mid)) continue;
      ZoneFigures& zf = f.zones[k];
      zf.time_inside_s += dt;
      zf.distance_inside_m += len;
      switch (z.type) {
        case RuleType::kAvoid: break;
        case RuleType::kSpeedLimit:
          zf.max_speed_mps = std::max(zf.max_speed_mps, speed);
          // a small tolerance: a robot holding the limit exactly does not exceed it
          if (speed > z.speed_factor * v_max_mps * 1.01 + 1e-6) {
            zf.time_over_limit_s += dt;
            zf.distance_over_limit_m += len;
          }
          break;
        case RuleType::kOneWayRoad:
        case RuleType::kTwoWayRoad: {
          Vec2 lane = z.direction;
          // two-way: the lane left of the direction runs against it
          if (z.type == RuleType::kTwoWayRoad && cross(z.direction, mid - centroids[k]) > 0) lane = -lane;
          const int s = sense(d, lane);
          if (s > 0) zf.distance_along_m += len;
          if (s < 0) zf.distance_against_m += len;
          break;
        }
      }
    }
  }
  return f;
}

std::vector<TimedPoint> timed_polyline(const std::vector<Vec2>& points, const std::vector<double>& speed_mps,
                                       double spacing_m) {
  std::vector<TimedPoint> out;
  if (points.empty()) return out;
  double t = 0;
  out.push_back({0.0, points.front()});
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec2 d = points[i + 1] - points[i];
    const double len = d.norm();
    const double v = i < speed_mps.size() && speed_mps[i] > 0 ? speed_mps[i] : 1.0;
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / spacing_m)));
    for (int k = 1; k <= pieces; ++k) {
      const double s = static_cast<double>(k) / pieces;
      out.push_back({t + s * len / v, points[i] + s * d});
    }
    t += len / v;
  }
  return out;
}

nlohmann::ordered_json figures_json(const sim::TrajectoryFigures& f) {
  nlohmann::ordered_json j;
  j["reached"] = f.reached;
  j["time_to_goal_s"] = f.reached ? nlohmann::ordered_json(f.time_to_goal_s) : nullptr;
  j["duration_s"] = f.duration_s;
  j["path_length_m"] = f.path_length_m;
  nlohmann::ordered_json zones = nlohmann::ordered_json::object();
  for (const auto& z : f.zones) {
    nlohmann::ordered_json zj;
    zj["kind"] = to_string(z.kind);
    zj["time_inside_s"] = z.time_inside_s;
    zj["distance_inside_m"] = z.distance_inside_m;
    if (z.kind == RuleType::kSpeedLimit) {
      zj["time_over_limit_s"] = z.time_over_limit_s;
      zj["distance_over_limit_m"] = z.distance_over_limit_m;
      zj["max_speed_mps"] = z.max_speed_mps;
    }
    if (z.kind == RuleType::kOneWayRoad || z.kind == RuleType::kTwoWayRoad) {
      zj["distance_along_m"] = z.distance_along_m;
      zj["distance_against_m"] = z.distance_against_m;
    }
    zones[z.id] = zj;
  }
  j["zones"] = zones;
  return j;
}

}  // namespace aplnav::sim
