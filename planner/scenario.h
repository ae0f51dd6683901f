// The problem description (STYLE.md: one owner per description, as Drake builds a Diagram once): a
// world, a rule set, the lattice options and eps, with the lattice graph (section 3.1) and the
// constraints (section 3.3) built from them once, and the warnings of both. Every command, the
// synthetic study, the study interface and the pictures get their graph and constraints from a
// Scenario: nothing else calls build_lattice_graph or build_constraints but the readiness check
// (planner/readiness.h), which judges graphs of several spacings of one world before a Scenario exists.
//
// Immutable after construction, safe to share between threads and cheap to copy (the parts are
// shared): a study keeps one world and one graph for all its participants and gives each their own
// rules with with_rules(). The graph is built without rules, its slow edges at half speed; rules with
// a speed zone of another factor plan on a copy whose slow edges in the zones run at the zones' factors
// (planner::speed_zone_graph), which graph() then returns, so that every consumer of the edge times
// (search, metrics, learning, simulation, pictures, exports) sees the times the constraints were built
// on.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/search.h"
#include "planner/weights.h"
#include "worlds/rules.h"
#include "worlds/world.h"

namespace aplnav::planner {

// What a scenario is built from.
struct ScenarioOptions {
  std::string world;          // world folder, world.yaml or bare map.yaml; "" = the embedded facility
  WorldOptions world_options;
  // The rules: a rules.yaml file; "" = the world's default (default_rules_file, none if it has none);
  // "none" = no rules (the base specification). With rules_yaml set, its text is the rules and
  // rules_path only names it in messages and logs.
  std::string rules_path;
  std::optional<std::string> rules_yaml;
  LatticeOptions lattice;     // spacing, radius, v_max, connectivity and the snap tolerance of endpoints
  double eps = 0.01;          // reward lower bound -(1 - eps) t_min, in (0, 1)
};

class Scenario {
 public:
  // Loads the world and the rules and builds the graph and the constraints.
  // @throws InputError naming the file, line, rule or flag for a bad world, rules, lattice option or eps.
  static Scenario load(const ScenarioOptions& options);

  // The same world and graph with other rules (read from `rules_yaml`, named `rules_path`): their
  // constraints are built on the rule-independent graph, or on its copy timed for their speed zones.
  // @throws InputError for rules that do not parse or do not lie on the map.
  Scenario with_rules(const std::string& rules_yaml, const std::string& rules_path) const;

  const World& world() const { return *world_; }
  // The world as given, absolute and normalised, so that logs can be resumed from any folder.
  const std::string& world_path() const { return world_path_; }
  const RuleSet& rules() const { return rules_->rules; }
  // The rules file (as given or the world's default), or the name of rules given as text; "" for none.
  const std::string& rules_path() const { return rules_->path; }
  // The text the rules were read from ("" for none).
  const std::string& rules_yaml() const { return rules_->yaml; }
  // The graph the rules plan on (see the top of this file).
  const LatticeGraph& graph() const { return *graph_; }
  const ConstraintSet& constraints() const { return rules_->constraints; }
  const LatticeOptions& lattice() const { return graph_->options(); }
  double eps() const { return rules_->constraints.eps(); }

  // Everything worth telling the user about the build, in order: the graph's warnings (dropped
  // vertices), a missing default rules file, the constraints' (rules covering no edge).
  std::vector<std::string> warnings() const;

  // The weights named by spec: "initial", "base" or a weights JSON file (planner::weights_from_spec).
  // @throws InputError as weights_from_spec.
  Weights weights(const std::string& spec) const { return weights_from_spec(constraints(), spec); }

  // A command-line endpoint (an area id or a point "x,y" [m], map frame) and the vertex it snaps to.
  struct Endpoint {
    std::string area;               // the area id, or "" for a point
    Vec2 requested = Vec2::Zero();  // the point asked for: the area's point of interest, or x,y
    int vertex = -1;                // the graph vertex it snaps to
    Vec2 snapped = Vec2::Zero();    // that vertex's position
    double snap_m = 0.0;            // |requested - snapped|
  };

  // The endpoint `spec` names. A point must be two finite numbers, lie on the map, in free space (not
  // in an obstacle, an unknown-as-obstacle cell or an impassable area), and within the snap tolerance
  // (snap_limit_m(lattice()): --snap-tolerance, 0 = two lattice steps) of its nearest vertex, as an
  // area's point of interest must be.
  // @throws InputError naming `flag` (e.g. "--from"), the point and what is wrong, with the distances.
  Endpoint endpoint(const std::string& spec, const std::string& flag) const;

  // The vertex of endpoint(spec, flag).
  int vertex(const std::string& spec, const std::string& flag) const { return endpoint(spec, flag).vertex; }

  // The point a command-line endpoint names [m]: an area id's snapped vertex, or the point "x,y" itself
  // (which need not be a vertex: a teleoperated robot starts there), which must lie on the map and keep
  // `clearance_m` from every obstacle cell and impassable area.
  // @throws InputError as vertex() for an area, or for a malformed point, one off the map or in (or
  //   closer than clearance_m to) an obstacle.
  Vec2 point(const std::string& spec, const std::string& flag, double clearance_m = 0.0) const;

  // The optimal path from source to target for weights w (the graph is strongly connected, so there is
  // always one).
  Path plan(const Weights& w, int source, int target, SearchWorkspace& workspace) const;
  Path plan(const Weights& w, int source, int target) const;

  // A route between two points as a polyline with the planned speed of each segment: the leg from
  // `from` to its nearest vertex, the optimal lattice path for w to the vertex nearest `to`, and the leg
  // to `to`. The legs run at the speed of the path's first and last edge (v_max without edges).
  struct Route {
    std::vector<Vec2> points;       // [m]
    std::vector<double> speed_mps;  // per point: of the segment starting there; 0 on the last
  };
  Route route(const Weights& w, const Vec2& from, const Vec2& to) const;

 private:
  struct Rules {
    RuleSet rules;
    std::string path;
    std::string yaml;
    std::shared_ptr<const LatticeGraph> graph;  // base_graph_, or its copy timed for the speed zones
    ConstraintSet constraints;
    std::vector<std::string> warnings;
  };
  Scenario() = default;
  std::shared_ptr<const Rules> make_rules(RuleSet rules, std::string path, std::string yaml, double eps,
                                          std::vector<std::string> warnings) const;

  std::shared_ptr<const World> world_;
  std::string world_path_;
  std::shared_ptr<const LatticeGraph> base_graph_;  // built without rules: slow edges at half speed
  std::shared_ptr<const LatticeGraph> graph_;       // rules_->graph
  std::shared_ptr<const Rules> rules_;
};

}  // namespace aplnav::planner
