// Mapping rules to constraints on edges, their bounds, and the weight presets and files.
#include "planner/constraints.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::planner {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// cos(45 degrees): an edge follows a direction when the angle between them is strictly below 45 degrees
constexpr double kCos45 = 0.70710678118654752;
constexpr double kAngleTol = 1e-9;

// One lane of a road: a one-way road is one lane, a two-way road two.
struct Lane {
  int rule = -1;
  std::string prefix;  // "ID" or "ID.fwd" / "ID.back"
  Vec2 direction = Vec2::Zero();
  // two-way lanes: the lane is the part of the polygon on one side of the centre line
  int side = 0;  // 0: whole polygon; +1: right of the line through `centre` along the road's direction; -1: left
  Vec2 centre = Vec2::Zero();
  Vec2 axis = Vec2::Zero();  // the road's direction (not the lane's)
  int reward = -1, penalty = -1;  // indices into the draft constraint list
};

// How far [m] a point may lie off a line or a box and still count as on it: far above the rounding of
// map coordinates (a turned map's points carry errors of about 1e-14 m), far below any lattice step, so
// that a lattice point on a rule's boundary or a two-way road's centre line is decided the same in any
// map frame (tests/planner/turned_map_test.cc).
constexpr double kOnLineTol = 1e-9;

// A polygon's bounding box, a quick test before the exact one (a little wider, never narrower, than
// the polygon's tests).
struct Bounds {
  Vec2 lo, hi;
  bool overlaps(const Vec2& a, const Vec2& b) const {
    return std::max(a.x(), b.x()) >= lo.x() - kOnLineTol && std::min(a.x(), b.x()) <= hi.x() + kOnLineTol &&
           std::max(a.y(), b.y()) >= lo.y() - kOnLineTol && std::min(a.y(), b.y()) <= hi.y() + kOnLineTol;
  }
};

// The bounding boxes of the rules' polygons.
std::vector<Bounds> rule_bounds(const RuleSet& rules) {
  std::vector<Bounds> out;
  out.reserve(rules.rules.size());
  for (const Rule& rule : rules.rules) out.push_back({rule.polygon.min_corner(), rule.polygon.max_corner()});
  return out;
}

// True if the segment a-b of a move touches the zone of rule r: then the move's edges lie in it.
bool touches_zone(const Rule& rule, const Bounds& bounds, const Vec2& a, const Vec2& b) {
  return bounds.overlaps(a, b) && rule.polygon.intersects_segment(a, b);
}

// Per move the smallest factor of the speed zones it touches, kSlowFactor where it touches none.
std::vector<double> zone_factors(const LatticeGraph& graph, const RuleSet& rules, const std::vector<Bounds>& bounds) {
  std::vector<double> out(static_cast<std::size_t>(graph.num_moves()), kSlowFactor);
  std::vector<std::size_t> zones;
  for (std::size_t r = 0; r < rules.rules.size(); ++r) {
    if (rules.rules[r].type == RuleType::kSpeedLimit) zones.push_back(r);
  }
  if (zones.empty()) return out;
  for (int m = 0; m < graph.num_moves(); ++m) {
    const Edge& full = graph.edge(2 * m);
    const Vec2& a = graph.position(full.from);
    const Vec2& b = graph.position(full.to);
    bool touched = false;
    double f = 1.0;
    for (const std::size_t r : zones) {
      if (!touches_zone(rules.rules[r], bounds[r], a, b)) continue;
      f = touched ? std::min(f, rules.rules[r].speed_factor) : rules.rules[r].speed_factor;
      touched = true;
    }
    if (touched) out[static_cast<std::size_t>(m)] = f;
  }
  return out;
}

}  // namespace

std::vector<double> slow_speed_factors(const LatticeGraph& graph, const RuleSet& rules) {
  return zone_factors(graph, rules, rule_bounds(rules));
}

std::optional<LatticeGraph> speed_zone_graph(const LatticeGraph& graph, const RuleSet& rules) {
  // only a zone of another factor can change an edge
  const bool other = std::any_of(rules.rules.begin(), rules.rules.end(), [](const Rule& r) {
    return r.type == RuleType::kSpeedLimit && r.speed_factor != kSlowFactor;
  });
  if (!other) return std::nullopt;
  const std::vector<double> factors = slow_speed_factors(graph, rules);
  if (std::all_of(factors.begin(), factors.end(), [](double f) { return f == kSlowFactor; })) return std::nullopt;
  return with_slow_factors(graph, factors);
}

const char* to_string(ConstraintKind kind) { return kind == ConstraintKind::kPenalty ? "penalty" : "reward"; }

int ConstraintSet::find(const std::string& id) const {
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    if (constraints_[k].id == id) return static_cast<int>(k);
  }
  return -1;
}

Weights ConstraintSet::lower_bounds() const {
  Weights l(size());
  for (int k = 0; k < size(); ++k) l[k] = (*this)[k].lower;
  return l;
}

Weights ConstraintSet::upper_bounds() const {
  Weights u(size());
  for (int k = 0; k < size(); ++k) u[k] = (*this)[k].upper;
  return u;
}

Weights ConstraintSet::initial_weights() const {
  Weights w(size());
  for (int k = 0; k < size(); ++k) w[k] = (*this)[k].kind == ConstraintKind::kPenalty ? (*this)[k].upper : (*this)[k].lower;
  return w;
}

std::vector<double> ConstraintSet::edge_weights(const Weights& w) const {
  if (w.size() != size()) {
    APLNAV_FAIL("edge_weights: " + std::to_string(w.size()) + " weights for " +
                                std::to_string(constraints_.size()) + " constraints");
  }
  std::vector<double> out(static_cast<std::size_t>(num_edges()), 0.0);
  for (std::size_t e = 0; e < out.size(); ++e) {
    double sum = 0.0;
    for (int k = edge_offset_[e]; k < edge_offset_[e + 1]; ++k) {
      sum += w[edge_constraints_[static_cast<std::size_t>(k)]];
    }
    out[e] = sum;
  }
  return out;
}

std::vector<int> ConstraintSet::phi(std::span<const int> edges) const {
  std::vector<int> counts(constraints_.size(), 0);
  for (const int e : edges) {
    for (const int k : constraints_of_edge(e)) ++counts[static_cast<std::size_t>(k)];
  }
  return counts;
}

std::vector<ConstraintSet::RuleViolation> ConstraintSet::rule_violations(const LatticeGraph& graph,
                                                                         std::span<const int> edges) const {
  std::vector<RuleViolation> out;
  const auto entry = [&out](const std::string& rule_id) -> RuleViolation& {
    for (RuleViolation& v : out) {
      if (v.rule_id == rule_id) return v;
    }
    return out.emplace_back(RuleViolation{rule_id});
  };
  // in constraint order: the rules as the first penalty constraint touched orders them
  const std::vector<int> counts = phi(edges);
  for (std::size_t k = 0; k < constraints_.size(); ++k) {
    if (constraints_[k].kind == ConstraintKind::kPenalty && counts[k] > 0) entry(constraints_[k].rule_id).edges += counts[k];
  }
  // the edges in any penalty constraint of the rule, once per rule
  std::vector<const std::string*> rules_of_edge;
  for (const int e : edges) {
    rules_of_edge.clear();
    for (const int k : constraints_of_edge(e)) {
      const Constraint& c = constraints_[static_cast<std::size_t>(k)];
      if (c.kind != ConstraintKind::kPenalty) continue;
      if (std::find_if(rules_of_edge.begin(), rules_of_edge.end(), [&](const std::string* r) { return *r == c.rule_id; }) !=
          rules_of_edge.end()) {
        continue;
      }
      rules_of_edge.push_back(&c.rule_id);
      RuleViolation& v = entry(c.rule_id);
      v.length_m += graph.edge(e).length_m;
      v.time_s += graph.edge(e).time_s;
    }
  }
  return out;
}

ConstraintSet make_constraints(int num_edges, std::vector<Constraint> constraints) {
  ConstraintSet set;
  std::vector<std::vector<int>> of_edge(static_cast<std::size_t>(num_edges));
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    Constraint& c = constraints[k];
    std::sort(c.edges.begin(), c.edges.end());
    c.edges.erase(std::unique(c.edges.begin(), c.edges.end()), c.edges.end());
    for (const int e : c.edges) {
      if (e < 0 || e >= num_edges) {
        APLNAV_FAIL("make_constraints: constraint '" + c.id + "' names edge " + std::to_string(e) +
                                    " outside [0, " + std::to_string(num_edges) + ")");
      }
      of_edge[static_cast<std::size_t>(e)].push_back(static_cast<int>(k));
    }
  }
  set.edge_offset_.assign(static_cast<std::size_t>(num_edges) + 1, 0);
  for (int e = 0; e < num_edges; ++e) {
    const auto& list = of_edge[static_cast<std::size_t>(e)];
    set.edge_offset_[static_cast<std::size_t>(e) + 1] = set.edge_offset_[static_cast<std::size_t>(e)] + static_cast<int>(list.size());
    set.edge_constraints_.insert(set.edge_constraints_.end(), list.begin(), list.end());
  }
  set.constraints_ = std::move(constraints);
  return set;
}

ConstraintSet build_constraints(const LatticeGraph& graph, const RuleSet& rules, const ConstraintOptions& options) {
  if (!(options.eps > 0.0 && options.eps < 1.0)) {
    throw InputError("eps " + fmt(options.eps) + " is outside (0, 1); use a small positive number such as 0.01");
  }
  // a reward edge's cost t(e) + w(e) is at least eps t(e): below about 1e-9 it rounds to zero next to t(e)
  if (options.eps < kMinEps) {
    throw InputError("eps " + fmt(options.eps) + " is below " + fmt(kMinEps) +
                     ", where the cost eps t(e) left on a rewarded edge rounds to zero; use a small positive number "
                     "such as 0.01");
  }
  const double v_max = graph.options().v_max_mps;

  // every rule polygon must lie on the map
  check_rules_on_map(rules, graph.map_rect());

  // draft constraints and lanes, in rule order
  std::vector<Constraint> draft;
  std::vector<Lane> lanes;
  std::vector<std::vector<int>> rule_drafts(rules.rules.size());
  auto add_draft = [&](int r, const std::string& id, ConstraintKind kind, bool road) {
    Constraint c;
    c.id = id;
    c.rule = r;
    c.rule_id = rules.rules[static_cast<std::size_t>(r)].id;
    c.kind = kind;
    c.road = road;
    draft.push_back(std::move(c));
    rule_drafts[static_cast<std::size_t>(r)].push_back(static_cast<int>(draft.size()) - 1);
    return static_cast<int>(draft.size()) - 1;
  };
  std::vector<int> zone_constraint(rules.rules.size(), -1);
  for (std::size_t r = 0; r < rules.rules.size(); ++r) {
    const Rule& rule = rules.rules[r];
    const int ri = static_cast<int>(r);
    if (rule.type == RuleType::kOneWayRoad || rule.type == RuleType::kTwoWayRoad) {
      const bool two_way = rule.type == RuleType::kTwoWayRoad;
      const Vec2 centre = rule.polygon.centroid();
      for (int side : two_way ? std::vector<int>{+1, -1} : std::vector<int>{0}) {
        Lane lane;
        lane.rule = ri;
        lane.prefix = rule.id + (side == 0 ? "" : side > 0 ? ".fwd" : ".back");
        lane.direction = side < 0 ? Vec2(-rule.direction) : rule.direction;
        lane.side = side;
        lane.centre = centre;
        lane.axis = rule.direction;
        lane.reward = add_draft(ri, lane.prefix + ".reward", ConstraintKind::kReward, true);
        lane.penalty = add_draft(ri, lane.prefix + ".penalty", ConstraintKind::kPenalty, true);
        lanes.push_back(lane);
      }
    } else {
      zone_constraint[r] = add_draft(ri, rule.id + ".penalty", ConstraintKind::kPenalty, false);
    }
  }
  const std::vector<Bounds> bounds = rule_bounds(rules);

  // assign the moves' edges; both parallel edges share the geometry
  for (int m = 0; m < graph.num_moves(); ++m) {
    const Edge& full = graph.edge(2 * m);
    const Vec2& a = graph.position(full.from);
    const Vec2& b = graph.position(full.to);
    const Vec2 mid = 0.5 * (a + b);
    const Vec2 heading = (b - a).normalized();

    // roads: the edge's lane memberships; the reward goes to the best-aligned lane only
    int best_lane = -1;
    double best_cos = -2.0;
    for (std::size_t li = 0; li < lanes.size(); ++li) {
      const Lane& lane = lanes[li];
      const Rule& rule = rules.rules[static_cast<std::size_t>(lane.rule)];
      if (!bounds[static_cast<std::size_t>(lane.rule)].overlaps(mid, mid) || !rule.polygon.contains(mid)) continue;
      if (lane.side != 0) {
        // right of the axis: cross(axis, mid - centre) <= 0 (axis a unit vector, so cross is the distance
        // from the centre line); the centre line itself, within kOnLineTol, belongs to the forward lane
        const Vec2 rel = mid - lane.centre;
        const double cross = lane.axis.x() * rel.y() - lane.axis.y() * rel.x();
        const bool right = cross <= kOnLineTol;
        if ((lane.side > 0) != right) continue;
      }
      const double c = heading.dot(lane.direction);
      if (c > kCos45 + kAngleTol) {
        if (c > best_cos + 1e-12) {
          best_cos = c;
          best_lane = static_cast<int>(li);
        }
      } else if (c < -kCos45 - kAngleTol) {
        draft[static_cast<std::size_t>(lane.penalty)].edges.push_back(2 * m);
        draft[static_cast<std::size_t>(lane.penalty)].edges.push_back(2 * m + 1);
      }
    }
    if (best_lane >= 0) {
      auto& edges = draft[static_cast<std::size_t>(lanes[static_cast<std::size_t>(best_lane)].reward)].edges;
      edges.push_back(2 * m);
      edges.push_back(2 * m + 1);
    }

    // zones: every edge whose segment touches the polygon
    bool in_speed_zone = false;
    double slowest = 1.0;
    for (std::size_t r = 0; r < rules.rules.size(); ++r) {
      if (zone_constraint[r] < 0) continue;
      const Rule& rule = rules.rules[r];
      if (!touches_zone(rule, bounds[r], a, b)) continue;
      if (rule.type == RuleType::kSpeedLimit) {
        slowest = in_speed_zone ? std::min(slowest, rule.speed_factor) : rule.speed_factor;
        in_speed_zone = true;
      }
      auto& edges = draft[static_cast<std::size_t>(zone_constraint[r])].edges;
      for (int e = 2 * m; e <= 2 * m + 1; ++e) {
        if (rule.type == RuleType::kSpeedLimit) {
          // only edges faster than the limit violate it (not the slow edge, which runs at the smallest
          // factor of the zones the move touches)
          if (graph.edge(e).speed_mps <= rule.speed_factor * v_max * (1.0 + 1e-12)) continue;
        }
        edges.push_back(e);
      }
    }
    // the graph must be timed for the speed zones (speed_zone_graph): the slow edge at the slowest
    // factor the move touches
    const double slow_speed = graph.edge(2 * m + 1).speed_mps;
    if (in_speed_zone && slowest != kSlowFactor && slow_speed != slowest * v_max) {
      APLNAV_FAIL("build_constraints: the slow edge of move " + std::to_string(m) + " runs at " + fmt(slow_speed) +
                  " m/s, but the speed zones it touches allow " + fmt(slowest * v_max) +
                  " m/s: build the constraints on speed_zone_graph(graph, rules)");
    }
  }

  // drop empty constraints, warn about them, set the bounds
  std::vector<Constraint> kept;
  std::vector<std::string> warnings;
  for (std::size_t r = 0; r < rules.rules.size(); ++r) {
    const Rule& rule = rules.rules[r];
    bool any = false;
    for (const int k : rule_drafts[r]) any = any || !draft[static_cast<std::size_t>(k)].edges.empty();
    if (!any) {
      warnings.push_back(rule.source + ": rule '" + rule.id + "' covers no edge of the graph and has no effect" +
                         " (it lies in an obstacle or is narrower than the lattice)");
      continue;
    }
    for (const int k : rule_drafts[r]) {
      Constraint& c = draft[static_cast<std::size_t>(k)];
      if (c.edges.empty()) {
        warnings.push_back(rule.source + ": constraint '" + c.id + "' of rule '" + rule.id +
                           "' contains no edge and is left out");
        continue;
      }
      std::sort(c.edges.begin(), c.edges.end());
      c.t_min_s = graph.edge(c.edges.front()).time_s;
      for (const int e : c.edges) c.t_min_s = std::min(c.t_min_s, graph.edge(e).time_s);
      if (c.kind == ConstraintKind::kPenalty) {
        c.lower = 0.0;
        c.upper = graph.total_time_s();
      } else {
        c.lower = -(1.0 - options.eps) * c.t_min_s;
        c.upper = 0.0;
      }
      kept.push_back(std::move(c));
    }
  }
  ConstraintSet set = make_constraints(graph.num_edges(), std::move(kept));
  set.warnings_ = std::move(warnings);
  set.eps_ = options.eps;

  // the guarantee of constraints.h: at most one reward constraint per edge
  for (int e = 0; e < set.num_edges(); ++e) {
    int rewards = 0;
    for (const int k : set.constraints_of_edge(e)) rewards += set[k].kind == ConstraintKind::kReward;
    APLNAV_DEMAND(rewards <= 1);
  }
  return set;
}

Weights weights_from_spec(const ConstraintSet& constraints, const std::string& spec) {
  if (spec == "initial") return constraints.initial_weights();
  if (spec == "base") return constraints.base_weights();

  // a weights file
  reject_non_regular_file(spec, "weights file");
  std::ifstream in(spec);
  if (!in) {
    throw InputError(spec + ": cannot open the weights file; give 'initial', 'base' or the path of a JSON file "
                            "{\"weights\": {\"<constraint id>\": value}}");
  }
  nlohmann::json doc;
  try {
    in >> doc;
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(spec + ": invalid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("weights") || !doc["weights"].is_object()) {
    throw InputError(spec + ": expected an object {\"weights\": {\"<constraint id>\": value, ...}}");
  }
  Weights w = Weights::Zero(constraints.size());
  std::vector<bool> seen(static_cast<std::size_t>(w.size()), false);
  for (const auto& [id, value] : doc["weights"].items()) {
    const int k = constraints.find(id);
    if (k < 0) {
      throw InputError(spec + ": weight for unknown constraint '" + id +
                       "'; the rules give constraints such as '" +
                       (constraints.size() ? constraints[0].id : std::string("(none)")) + "' (see aplnav graph export)");
    }
    if (!value.is_number()) throw InputError(spec + ": weight of constraint '" + id + "' must be a number");
    const double x = value.get<double>();
    const Constraint& c = constraints[k];
    const double slack = 1e-9 * std::max(1.0, std::abs(c.upper - c.lower));
    if (!std::isfinite(x) || x < c.lower - slack || x > c.upper + slack) {
      throw InputError(spec + ": weight " + fmt(x) + " of " + to_string(c.kind) + " constraint '" + id +
                       "' lies outside its bounds [" + fmt(c.lower) + ", " + fmt(c.upper) + "]");
    }
    w[k] = std::clamp(x, c.lower, c.upper);
    seen[static_cast<std::size_t>(k)] = true;
  }
  std::string missing;
  int n_missing = 0;
  for (int k = 0; k < constraints.size(); ++k) {
    if (seen[static_cast<std::size_t>(k)]) continue;
    if (n_missing++ < 5) missing += (missing.empty() ? "" : ", ") + std::string("'") + constraints[k].id + "'";
  }
  if (n_missing > 0) {
    throw InputError(spec + ": no weight for " + std::to_string(n_missing) + " constraint" + (n_missing == 1 ? "" : "s") +
                     " (" + missing + (n_missing > 5 ? ", ..." : "") + "); list every constraint once");
  }
  return w;
}

void write_weights_file(const ConstraintSet& constraints, const Weights& w, const std::string& path) {
  if (w.size() != constraints.size()) {
    APLNAV_FAIL("write_weights_file: weight count differs from the constraint count");
  }
  nlohmann::ordered_json weights = nlohmann::ordered_json::object();
  for (int k = 0; k < constraints.size(); ++k) weights[constraints[k].id] = w[k];
  nlohmann::ordered_json doc;
  doc["weights"] = weights;
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the weights file");
  out << doc.dump(2) << "\n";
  if (!out) throw InputError(path + ": writing the weights file failed");
}

}  // namespace aplnav::planner
