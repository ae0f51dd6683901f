// User rules mapped to constraints on the graph's edges (paper section 3.3): each constraint
// gamma_k = (E_k, w_k) is a set of edges E_k with one weight w_k, a penalty (w_k >= 0) or a reward
// (w_k <= 0), bounded by [l_k, u_k] (section 3.4). Immutable after construction; thread-safe to read.
//
// Mapping (an edge lies "inside" a polygon when its midpoint does, boundary included):
//  - one_way_road ID: reward `ID.reward` = edges inside whose heading is within 45 degrees of the
//    direction of travel (strictly: an edge at exactly 45 degrees follows neither way), penalty
//    `ID.penalty` = edges inside whose heading is within 45 degrees of the opposite direction;
//  - two_way_road ID: the polygon is split along the direction through its centroid into two adjacent
//    lanes, right-hand traffic: the lane right of the direction runs with it (`ID.fwd.*`), the lane
//    left of it runs against it (`ID.back.*`); each lane is a one-way road: four constraints;
//  - avoid ID: penalty `ID.penalty` = every edge whose segment touches the polygon;
//  - speed_limit ID: penalty `ID.penalty` = edges whose segment touches the polygon and whose speed
//    exceeds factor * v_max. On the graph the rules plan on (speed_zone_graph) the slow edge of a move
//    runs at the smallest factor of the zones it touches, so `ID.penalty` holds exactly the full-speed
//    edges touching the zone, and a path on the slow edges obeys every zone it crosses.
// Bounds: penalty [0, u] with u = sum of all t(e) of that graph (its slow edges as re-timed); reward [-(1 - eps) t_k^min, 0] with
// t_k^min the shortest edge time in E_k.
// Positive edge costs: an edge may follow several overlapping roads, but it joins the reward set of
// only one of them (the lane whose direction is closest to the edge's heading, ties to the earlier
// rule), so every edge lies in at most one reward constraint. Then for any weights within the bounds
//   t(e) + w(e) >= t(e) - (1 - eps) t_k^min >= eps * t(e) > 0,
// penalties being non-negative. Penalty membership is not exclusive (an edge in two avoid zones
// counts twice, as the paper's sum over constraints says).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "planner/lattice_graph.h"
#include "planner/weights.h"
#include "worlds/rules.h"

namespace aplnav::planner {

enum class ConstraintKind { kPenalty, kReward };
const char* to_string(ConstraintKind kind);  // "penalty" | "reward"

struct Constraint {
  std::string id;         // e.g. "aisle_east.reward"
  int rule = -1;          // index into the RuleSet
  std::string rule_id;
  ConstraintKind kind = ConstraintKind::kPenalty;
  double lower = 0.0;     // l_k
  double upper = 0.0;     // u_k
  double t_min_s = 0.0;   // t_k^min: shortest edge time in E_k [s]
  std::vector<int> edges; // E_k, ascending edge ids, never empty
  bool road = false;      // true for the constraints of roads
};

// The smallest eps accepted: a rewarded edge keeps the cost eps t(e), which must not round to zero.
inline constexpr double kMinEps = 1e-9;

struct ConstraintOptions {
  double eps = 0.01;  // reward lower bound -(1 - eps) t_min, kMinEps <= eps < 1
};

class ConstraintSet {
 public:
  ConstraintSet() = default;

  int size() const { return static_cast<int>(constraints_.size()); }  // d
  const Constraint& operator[](int k) const { return constraints_[static_cast<std::size_t>(k)]; }
  const std::vector<Constraint>& constraints() const { return constraints_; }
  // Index of the constraint with this id, or -1.
  int find(const std::string& id) const;

  // The constraints containing edge e, ascending (CSR).
  std::span<const int> constraints_of_edge(int e) const {
    return {edge_constraints_.data() + edge_offset_[static_cast<std::size_t>(e)],
            edge_constraints_.data() + edge_offset_[static_cast<std::size_t>(e) + 1]};
  }
  int num_edges() const { return static_cast<int>(edge_offset_.size()) - 1; }

  // l and u as vectors.
  Weights lower_bounds() const;
  Weights upper_bounds() const;
  // w^0 of section 3.4, the "initial" preset: penalties at u, rewards at l.
  Weights initial_weights() const;
  // The "base" preset: w = 0 (time only).
  Weights base_weights() const { return Weights::Zero(size()); }

  // w(e) for every edge: the sum of the weights of the constraints containing it.
  // @pre w.size() == size().
  std::vector<double> edge_weights(const Weights& w) const;
  // phi(P) (section 3.3.2): for each constraint, how many of the given edges lie in E_k (an edge listed
  // twice counts twice).
  std::vector<int> phi(std::span<const int> edges) const;

  // How much a path breaks each rule, as the features count it: for every rule with a penalty
  // constraint that the edges touch, in constraint order, the sum of those constraints' phi, and the
  // length and time t(e) of the path's edges in them (an edge counted once per rule). For an avoid
  // zone that is the distance driven inside, for a road the distance against its direction, for a
  // speed limit the time and distance driven above the limit (on full-speed edges).
  struct RuleViolation {
    std::string rule_id;
    int edges = 0;          // sum of phi over the rule's penalty constraints
    double length_m = 0.0;  // [m]
    double time_s = 0.0;    // [s]
  };
  std::vector<RuleViolation> rule_violations(const LatticeGraph& graph, std::span<const int> edges) const;

  // Warnings from construction: rules that cover no edge, constraints left empty.
  const std::vector<std::string>& warnings() const { return warnings_; }
  double eps() const { return eps_; }

 private:
  friend ConstraintSet build_constraints(const LatticeGraph&, const RuleSet&, const ConstraintOptions&);
  friend ConstraintSet make_constraints(int num_edges, std::vector<Constraint> constraints);

  std::vector<Constraint> constraints_;
  std::vector<int> edge_offset_;       // size num_edges + 1
  std::vector<int> edge_constraints_;  // constraint indices, grouped by edge
  std::vector<std::string> warnings_;
  double eps_ = 0.01;
};

// The share of v_max at which the slow edge of each move runs under `rules`: the smallest factor of the
// speed-limit rules whose polygon the move's segment touches (the test that puts the move's edges into
// the zone's constraint), kSlowFactor (half speed) for a move that touches none. One entry per move.
std::vector<double> slow_speed_factors(const LatticeGraph& graph, const RuleSet& rules);

// The graph `rules` plan on: `graph` (built by build_lattice_graph, slow edges at half speed) with the
// slow edge of every move at slow_speed_factors(graph, rules) (with_slow_factors), or nullopt when that
// changes no edge (no speed zone of a factor other than kSlowFactor touches a move): then `graph` itself
// is that graph, and sharing it between rule sets keeps everything as the paper's model has it.
std::optional<LatticeGraph> speed_zone_graph(const LatticeGraph& graph, const RuleSet& rules);

// Maps rules to constraints on the graph as described at the top of this file. The graph must be the
// one the rules plan on (speed_zone_graph, or the built graph when that gives nullopt): a move touching
// speed zones whose slow edge runs at another speed than the smallest factor is an internal error. Constraints that
// would be empty are left out (with a warning), so each constraint has at least one edge; a rule that
// covers no edge at all gives a warning naming it.
// @throws InputError naming the rule id if a rule polygon has a point outside the graph's map extent,
//   or if eps is not in (0, 1); InternalError for a graph not timed for the rules' speed zones.
ConstraintSet build_constraints(const LatticeGraph& graph, const RuleSet& rules,
                                const ConstraintOptions& options = {});

// Builds a constraint set from explicit edge lists, for tests and tools (bounds taken as given).
// @throws InternalError if an edge id is outside [0, num_edges).
ConstraintSet make_constraints(int num_edges, std::vector<Constraint> constraints);

// The weights named by `spec`: "initial", "base", or the path of a JSON file
// {"weights": {"<constraint id>": value, ...}} that lists every constraint once.
// @throws InputError naming the file and constraint id for an unreadable file, invalid JSON, a missing
//   or unknown constraint id, a non-numeric value, or a value outside [l_k, u_k].
Weights weights_from_spec(const ConstraintSet& constraints, const std::string& spec);

// Writes weights as such a JSON file.
// @throws InputError if the file cannot be written.
void write_weights_file(const ConstraintSet& constraints, const Weights& w, const std::string& path);

}  // namespace aplnav::planner
