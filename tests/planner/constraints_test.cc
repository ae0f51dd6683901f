// Tests of the rules-to-constraints mapping, the bounds, positivity and the weight presets and files.
#include "planner/constraints.h"
#include "planner/search.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>

#include "tests/planner/test_worlds.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;
using namespace aplnav::planner::testing;
using Catch::Matchers::Contains;

namespace {

bool in(const Constraint& c, int e) { return std::binary_search(c.edges.begin(), c.edges.end(), e); }

Vec2 mid(const LatticeGraph& g, int e) { return 0.5 * (g.position(g.edge(e).from) + g.position(g.edge(e).to)); }

double cos_to(const LatticeGraph& g, int e, const Vec2& d) {
  return (g.position(g.edge(e).to) - g.position(g.edge(e).from)).normalized().dot(d);
}

const Constraint& by_id(const ConstraintSet& set, const std::string& id) {
  const int k = set.find(id);
  REQUIRE(k >= 0);
  return set[k];
}

}  // namespace

TEST_CASE("constraints: a one-way road rewards edges within 45 degrees of its direction, penalizes the opposite") {
  const World world = box_world(12.0, 8.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  const RuleSet rules = parse_rules(
      "- {id: road, type: one_way_road, heading_deg: 30, polygon: [[2, 2], [9, 2], [9, 5], [2, 5]]}\n", "r.yaml");
  const ConstraintSet set = build_constraints(g, rules);
  REQUIRE(set.size() == 2);
  const Constraint& reward = by_id(set, "road.reward");
  const Constraint& penalty = by_id(set, "road.penalty");
  REQUIRE(reward.kind == ConstraintKind::kReward);
  REQUIRE(penalty.kind == ConstraintKind::kPenalty);
  REQUIRE(reward.rule_id == "road");
  REQUIRE(reward.road);
  const Vec2 d(std::cos(M_PI / 6), std::sin(M_PI / 6));
  const Polygon& poly = rules.rules[0].polygon;
  // brute-force recount
  int n_reward = 0, n_penalty = 0, n_neither = 0;
  for (int e = 0; e < g.num_edges(); ++e) {
    const bool inside = poly.contains(mid(g, e));
    const double c = cos_to(g, e, d);
    const bool follows = inside && c > std::cos(M_PI / 4) + 1e-9;
    const bool against = inside && c < -std::cos(M_PI / 4) - 1e-9;
    REQUIRE(in(reward, e) == follows);
    REQUIRE(in(penalty, e) == against);
    n_reward += follows;
    n_penalty += against;
    n_neither += inside && !follows && !against;
  }
  REQUIRE(n_reward > 0);
  REQUIRE(n_penalty == n_reward);  // the lattice is symmetric
  REQUIRE(n_neither > 0);          // perpendicular edges are in neither
}

TEST_CASE("constraints: an edge at exactly 45 degrees follows neither way") {
  const World world = box_world(8.0, 8.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: r, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [7, 1], [7, 7], [1, 7]]}\n", "r"));
  for (int e = 0; e < g.num_edges(); ++e) {
    const Vec2 step = g.position(g.edge(e).to) - g.position(g.edge(e).from);
    if (std::abs(std::abs(step.x()) - std::abs(step.y())) < 1e-9) REQUIRE(set.constraints_of_edge(e).empty());
  }
}

TEST_CASE("constraints: a two-way road gives two opposing lanes, four constraints, right-hand traffic") {
  const World world = box_world(12.0, 8.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: tw, type: two_way_road, heading_deg: 0, polygon: [[1, 2], [11, 2], [11, 6], [1, 6]]}\n", "r"));
  REQUIRE(set.size() == 4);
  const Constraint& fwd = by_id(set, "tw.fwd.reward");
  const Constraint& back = by_id(set, "tw.back.reward");
  const Constraint& fwd_pen = by_id(set, "tw.fwd.penalty");
  const Constraint& back_pen = by_id(set, "tw.back.penalty");
  // eastbound lane south of the centre line y = 4 (right of the direction), westbound north of it
  for (const int e : fwd.edges) {
    REQUIRE(mid(g, e).y() <= 4.0);
    REQUIRE(cos_to(g, e, Vec2(1, 0)) > 0.7);
  }
  for (const int e : back.edges) {
    REQUIRE(mid(g, e).y() > 4.0);
    REQUIRE(cos_to(g, e, Vec2(-1, 0)) > 0.7);
  }
  for (const int e : fwd_pen.edges) REQUIRE((mid(g, e).y() <= 4.0 && cos_to(g, e, Vec2(-1, 0)) > 0.7));
  for (const int e : back_pen.edges) REQUIRE((mid(g, e).y() > 4.0 && cos_to(g, e, Vec2(1, 0)) > 0.7));
  REQUIRE(!fwd.edges.empty());
  REQUIRE(!back.edges.empty());
}

TEST_CASE("constraints: avoid zones take every touching edge, speed limits the edges faster than allowed") {
  const World world = box_world(10.0, 6.0);
  const LatticeGraph base = build_lattice_graph(world, {});
  const RuleSet rules = parse_rules(
      "- {id: av, type: avoid, polygon: [[3.2, 1.2], [4.8, 1.2], [4.8, 2.8], [3.2, 2.8]]}\n"
      "- {id: sl, type: speed_limit, polygon: [[6.2, 1.2], [8.8, 1.2], [8.8, 4.8], [6.2, 4.8]]}\n"
      "- {id: sl4, type: speed_limit, factor: 0.4, polygon: [[6.2, 1.2], [8.8, 1.2], [8.8, 4.8], [6.2, 4.8]]}\n",
      "r");
  // the graph these rules plan on: the slow edges touching the zones at 0.4, the slower of the two
  const std::optional<LatticeGraph> timed = speed_zone_graph(base, rules);
  REQUIRE(timed.has_value());
  const LatticeGraph& g = *timed;
  const ConstraintSet set = build_constraints(g, rules);
  REQUIRE(set.size() == 3);
  const Constraint& av = by_id(set, "av.penalty");
  const Constraint& sl = by_id(set, "sl.penalty");
  const Constraint& sl4 = by_id(set, "sl4.penalty");
  for (int e = 0; e < g.num_edges(); ++e) {
    const Vec2 a = g.position(g.edge(e).from), b = g.position(g.edge(e).to);
    REQUIRE(in(av, e) == rules.rules[0].polygon.intersects_segment(a, b));
    const bool touches = rules.rules[1].polygon.intersects_segment(a, b);
    REQUIRE(in(sl, e) == (touches && g.edge(e).speed == Speed::kFull));
    REQUIRE(in(sl4, e) == (touches && g.edge(e).speed == Speed::kFull));
    if (g.edge(e).speed == Speed::kSlow) REQUIRE(g.edge(e).speed_mps == (touches ? 0.4 : 0.5));
  }
  REQUIRE(!av.edges.empty());
  REQUIRE(!sl.edges.empty());
  // the rule-independent graph runs those slow edges at half speed, too fast for the 0.4 zone
  REQUIRE_THROWS_AS(build_constraints(base, rules), InternalError);
  REQUIRE_THROWS_WITH(build_constraints(base, rules), Contains("speed_zone_graph") && Contains("0.4 m/s"));
}

TEST_CASE("constraints: the path that obeys a speed zone of any allowed factor breaks no rule and drives at the factor") {
  // a corridor 12 x 4 m, the zone across its whole width: every path from west to east crosses it
  const World world = box_world(12.0, 4.0);
  const LatticeGraph base = build_lattice_graph(world, {});
  const int from = base.nearest_vertex(Vec2(0.5, 2.5)), to = base.nearest_vertex(Vec2(11.5, 1.5));
  for (const double f : {kSpeedFactorMin, 0.3, 0.5, 0.7, 0.95}) {
    CAPTURE(f);
    const RuleSet rules = parse_rules("- {id: slow, type: speed_limit, factor: " + std::to_string(f) +
                                          ", polygon: [[4.2, 0.05], [7.8, 0.05], [7.8, 3.95], [4.2, 3.95]]}\n",
                                      "r");
    const std::optional<LatticeGraph> timed = speed_zone_graph(base, rules);
    REQUIRE(timed.has_value() == (rules.rules[0].speed_factor != 0.5));
    const LatticeGraph& g = timed ? *timed : base;
    const ConstraintSet set = build_constraints(g, rules);
    REQUIRE(set.size() == 1);
    SearchWorkspace ws;
    const std::optional<Path> p = shortest_path(g, set, set.initial_weights(), from, to, ws);
    REQUIRE(p.has_value());
    CHECK(p->violated.empty());
    CHECK(set.rule_violations(g, p->edges).empty());
    // inside the zone on slow edges at f v_max, t = length / (f v_max); outside at full speed
    int inside = 0;
    double expected_q = 0.0;
    for (const int e : p->edges) {
      const Edge& edge = g.edge(e);
      const bool touches = rules.rules[0].polygon.intersects_segment(g.position(edge.from), g.position(edge.to));
      inside += touches;
      REQUIRE(edge.speed == (touches ? Speed::kSlow : Speed::kFull));
      REQUIRE(edge.speed_mps == (touches ? rules.rules[0].speed_factor : 1.0));
      REQUIRE(edge.time_s == edge.length_m / edge.speed_mps);
      expected_q += edge.time_s;
    }
    CHECK(inside >= 4);
    CHECK(p->time_s == Approx(expected_q).epsilon(1e-15));
    // u, the penalty bound, is the sum of the times of the graph the rules plan on
    CHECK(set[0].upper == g.total_time_s());
  }
}

TEST_CASE("constraints: a move touching overlapping speed zones runs its slow edge at the slowest factor") {
  const World world = box_world(12.0, 4.0);
  const LatticeGraph base = build_lattice_graph(world, {});
  const RuleSet rules = parse_rules(
      "- {id: a, type: speed_limit, factor: 0.3, polygon: [[3.2, 0.05], [6.2, 0.05], [6.2, 3.95], [3.2, 3.95]]}\n"
      "- {id: b, type: speed_limit, factor: 0.7, polygon: [[5.2, 0.05], [8.8, 0.05], [8.8, 3.95], [5.2, 3.95]]}\n"
      "- {id: c, type: speed_limit, factor: 0.5, polygon: [[8.6, 0.05], [10.8, 0.05], [10.8, 3.95], [8.6, 3.95]]}\n",
      "r");
  const std::optional<LatticeGraph> timed = speed_zone_graph(base, rules);
  REQUIRE(timed.has_value());
  const LatticeGraph& g = *timed;
  const std::vector<double> factors = slow_speed_factors(base, rules);
  REQUIRE(factors.size() == static_cast<std::size_t>(g.num_moves()));
  int seen[4] = {0, 0, 0, 0};  // moves touching a only, b only, both a and b, b and c
  for (int m = 0; m < g.num_moves(); ++m) {
    const Vec2 a = g.position(g.edge(2 * m).from), b = g.position(g.edge(2 * m).to);
    double slowest = 1.0;
    bool any = false;
    bool touches[3];
    for (std::size_t r = 0; r < 3; ++r) {
      touches[r] = rules.rules[r].polygon.intersects_segment(a, b);
      if (touches[r]) slowest = std::min(slowest, rules.rules[r].speed_factor);
      any = any || touches[r];
    }
    const double expected = any ? slowest : 0.5;
    REQUIRE(factors[static_cast<std::size_t>(m)] == expected);
    REQUIRE(g.edge(2 * m + 1).speed_mps == expected);
    REQUIRE(g.edge(2 * m).speed_mps == 1.0);
    seen[0] += touches[0] && !touches[1];
    seen[1] += touches[1] && !touches[0] && !touches[2];
    seen[2] += touches[0] && touches[1];
    seen[3] += touches[1] && touches[2];
  }
  for (const int n : seen) CHECK(n > 0);
  // the obeying path across all three breaks none of them
  const ConstraintSet set = build_constraints(g, rules);
  SearchWorkspace ws;
  const std::optional<Path> p =
      shortest_path(g, set, set.initial_weights(), g.nearest_vertex(Vec2(0.5, 1.5)), g.nearest_vertex(Vec2(11.5, 2.5)), ws);
  REQUIRE(p.has_value());
  CHECK(p->violated.empty());
  // rules whose factors are all one half change no edge: the built graph is theirs
  CHECK_FALSE(speed_zone_graph(base, parse_rules("- {id: c, type: speed_limit, polygon: [[8.6, 0.05], [10.8, 0.05], "
                                                 "[10.8, 3.95], [8.6, 3.95]]}\n",
                                                 "r"))
                  .has_value());
  // nor does a zone of another factor that touches no move (inside the wall)
  CHECK_FALSE(speed_zone_graph(base, parse_rules("- {id: w, type: speed_limit, factor: 0.2, polygon: [[0, 0], [0.05, 0], "
                                                 "[0.05, 0.05]]}\n",
                                                 "r"))
                  .has_value());
}

TEST_CASE("constraints: bounds are 0 to the sum of t(e) for penalties and -(1 - eps) t_min to 0 for rewards") {
  const World world = box_world(10.0, 6.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  ConstraintOptions opt;
  opt.eps = 0.05;
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: r, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [9, 1], [9, 5], [1, 5]]}\n", "r"), opt);
  for (const Constraint& c : set.constraints()) {
    double t_min = 1e300;
    for (const int e : c.edges) t_min = std::min(t_min, g.edge(e).time_s);
    REQUIRE(c.t_min_s == t_min);
    if (c.kind == ConstraintKind::kPenalty) {
      REQUIRE(c.lower == 0.0);
      REQUIRE(c.upper == g.total_time_s());
    } else {
      REQUIRE(c.lower == Approx(-(1.0 - 0.05) * t_min));
      REQUIRE(c.upper == 0.0);
    }
  }
  const auto w0 = set.initial_weights();
  REQUIRE(w0[static_cast<std::size_t>(set.find("r.reward"))] == set[set.find("r.reward")].lower);
  REQUIRE(w0[static_cast<std::size_t>(set.find("r.penalty"))] == g.total_time_s());
  for (const double w : set.base_weights()) REQUIRE(w == 0.0);
  REQUIRE(set.lower_bounds().size() == 2);
}

TEST_CASE("constraints: with overlapping roads every edge cost stays positive for any weights within bounds") {
  const World world = box_world(12.0, 8.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  // three overlapping roads, two of them the same way, and a two-way road across them
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: a, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [11, 1], [11, 5], [1, 5]]}\n"
                     "- {id: b, type: one_way_road, heading_deg: 10, polygon: [[3, 2], [9, 2], [9, 7], [3, 7]]}\n"
                     "- {id: c, type: one_way_road, heading_deg: 0, polygon: [[2, 0.5], [10, 0.5], [10, 3], [2, 3]]}\n"
                     "- {id: d, type: two_way_road, heading_deg: 90, polygon: [[5, 0.5], [8, 0.5], [8, 7.5], [5, 7.5]]}\n",
                     "r"));
  // each edge is in at most one reward constraint, and overlaps exist
  int overlapping = 0;
  for (int e = 0; e < g.num_edges(); ++e) {
    int rewards = 0;
    for (const int k : set.constraints_of_edge(e)) rewards += set[k].kind == ConstraintKind::kReward;
    REQUIRE(rewards <= 1);
    overlapping += set.constraints_of_edge(e).size() >= 2;
  }
  REQUIRE(overlapping > 0);
  // the edge joins the lane it is best aligned with: an edge heading 0 inside a and b goes to a
  // (cos 1 against cos 10 degrees), an edge heading 26.6 degrees to b
  // random weights within bounds, and the extreme corner: every cost at least eps * t(e)
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    Weights w(set.size());
    for (int k = 0; k < set.size(); ++k) {
      std::uniform_real_distribution<double> u(set[k].lower, set[k].upper);
      w[k] = trial == 0 ? set[k].lower : u(rng);
    }
    const auto we = set.edge_weights(w);
    for (int e = 0; e < g.num_edges(); ++e) REQUIRE(g.edge(e).time_s + we[static_cast<std::size_t>(e)] >= set.eps() * g.edge(e).time_s * (1 - 1e-12));
  }
}

TEST_CASE("constraints: the reward of an edge in two roads goes to the better-aligned lane, ties to the first rule") {
  const World world = box_world(12.0, 8.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: a, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [11, 1], [11, 7], [1, 7]]}\n"
                     "- {id: b, type: one_way_road, heading_deg: 20, polygon: [[1, 1], [11, 1], [11, 7], [1, 7]]}\n"
                     "- {id: c, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [11, 1], [11, 7], [1, 7]]}\n",
                     "r"));
  const Constraint& a = by_id(set, "a.reward");
  const Constraint& b = by_id(set, "b.reward");
  REQUIRE(set.find("c.reward") < 0);  // every edge that follows c follows a equally well: left out, warned
  for (int e = 0; e < g.num_edges(); ++e) {
    const double ca = cos_to(g, e, Vec2(1, 0));
    const double cb = cos_to(g, e, Vec2(std::cos(M_PI / 9), std::sin(M_PI / 9)));
    if (in(a, e)) REQUIRE(ca >= cb);
    if (in(b, e)) REQUIRE(cb > ca);
  }
  REQUIRE(!b.edges.empty());
  bool warned = false;
  for (const auto& w : set.warnings()) warned = warned || w.find("'c.reward'") != std::string::npos;
  REQUIRE(warned);
}

TEST_CASE("constraints: a rule that covers no edge is a warning naming it, an off-map polygon an error") {
  const World world = box_world(10.0, 6.0, {{4.0, 2.0, 6.0, 4.0}});
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: hidden, type: avoid, polygon: [[4.6, 2.6], [5.4, 2.6], [5.4, 3.4]]}\n", "r.yaml"));
  REQUIRE(set.size() == 0);
  REQUIRE(set.warnings().size() == 1);
  REQUIRE_THAT(set.warnings()[0], Contains("rule 'hidden'") && Contains("covers no edge"));
  REQUIRE_THROWS_WITH(
      build_constraints(g, parse_rules("- {id: off, type: avoid, polygon: [[8, 2], [12, 2], [12, 4]]}\n", "r.yaml")),
      Contains("rule 'off'") && Contains("off the map") && Contains("(12, 2)"));
  ConstraintOptions bad;
  bad.eps = 0.0;
  REQUIRE_THROWS_WITH(build_constraints(g, RuleSet{}, bad), Contains("eps"));
}

TEST_CASE("constraints: phi counts the edges of a path in each constraint") {
  std::vector<Edge> edges;
  add_move_pair(edges, 0, 1, 1.0);
  add_move_pair(edges, 1, 2, 1.0);
  const LatticeGraph g = make_graph({{0, 0}, {1, 0}, {2, 0}}, edges);
  std::vector<Constraint> cs(2);
  cs[0].id = std::string("p");
  cs[0].edges = {0, 1, 4};  // both 0->1 edges and 1->2 full
  cs[1].id = std::string("q");
  cs[1].edges = {4};
  const ConstraintSet set = make_constraints(g.num_edges(), cs);
  REQUIRE(set.phi(std::vector<int>{0, 4}) == std::vector<int>{2, 1});
  REQUIRE(set.phi(std::vector<int>{1, 5}) == std::vector<int>{1, 0});
  const auto we = set.edge_weights(W({2.0, 3.0}));
  REQUIRE(we[4] == 5.0);
  REQUIRE(we[5] == 0.0);
}

TEST_CASE("constraints: the large facility rule set gives at least 60 constraints") {
  const World world = load_world(default_world_dir());
  const LatticeGraph g = build_lattice_graph(world, {});
  const RuleSet large_rules = load_rules(facility_rules("large"));
  const ConstraintSet large = build_constraints(zone_graph(g, large_rules), large_rules);
  REQUIRE(large.size() >= 60);
  for (const std::string name : {"small", "typical", "large"}) {
    const RuleSet rules = load_rules(facility_rules(name));
    const ConstraintSet set = build_constraints(zone_graph(g, rules), rules);
    REQUIRE(set.warnings().empty());
  }
}

TEST_CASE("weights: presets and files, with errors naming the constraint") {
  const World world = box_world(10.0, 6.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(
      g, parse_rules("- {id: r, type: one_way_road, heading_deg: 0, polygon: [[1, 1], [9, 1], [9, 5], [1, 5]]}\n", "r"));
  REQUIRE(weights_from_spec(set, "initial") == set.initial_weights());
  REQUIRE(weights_from_spec(set, "base") == set.base_weights());
  aplnav::test::TempDir dir;
  const Weights w = W({-0.5, 3.0});
  write_weights_file(set, w, dir.file("w.json"));
  REQUIRE(weights_from_spec(set, dir.file("w.json")) == w);
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("a.json", R"({"weights": {"r.reward": -0.5}})")),
                      Contains("no weight") && Contains("'r.penalty'"));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("b.json", R"({"weights": {"r.reward": -0.5, "r.penalty": 1, "x": 1}})")),
                      Contains("unknown constraint 'x'"));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("c.json", R"({"weights": {"r.reward": -5, "r.penalty": 1}})")),
                      Contains("'r.reward'") && Contains("outside its bounds"));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("d.json", R"({"weights": {"r.reward": -0.5, "r.penalty": -1}})")),
                      Contains("'r.penalty'") && Contains("outside its bounds"));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("e.json", "{nope")), Contains("invalid JSON"));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.write("f.json", R"({"w": 1})")), Contains("\"weights\""));
  REQUIRE_THROWS_WITH(weights_from_spec(set, dir.file("missing.json")), Contains("cannot open"));
}

TEST_CASE("constraints: rule_violations gives each broken rule's edges, length and time as the penalty features count them") {
  const World world = load_world(tiny_dir());
  const LatticeGraph g = build_lattice_graph(world, {});
  const RuleSet rules = load_rules(tiny_dir() + "/rules.yaml");
  const ConstraintSet set = build_constraints(g, rules);
  SearchWorkspace ws;
  int broken = 0;
  // time-only paths of every task break rules; each one recomputed from the constraints' own edge lists
  for (const GraphTask& task : g.tasks()) {
    const auto path = shortest_path(g, set, set.base_weights(), task.source, task.target, ws);
    REQUIRE(path);
    const auto violations = set.rule_violations(g, path->edges);
    std::vector<std::string> expected_rules;
    for (int k = 0; k < set.size(); ++k) {
      const Constraint& c = set[k];
      if (c.kind != ConstraintKind::kPenalty) continue;
      int edges = 0;
      for (const int e : path->edges) edges += in(c, e);
      if (edges > 0 && std::find(expected_rules.begin(), expected_rules.end(), c.rule_id) == expected_rules.end()) {
        expected_rules.push_back(c.rule_id);
      }
    }
    REQUIRE(violations.size() == expected_rules.size());
    for (std::size_t i = 0; i < violations.size(); ++i) {
      const auto& v = violations[i];
      CHECK(v.rule_id == expected_rules[i]);
      int phi_sum = 0;
      double length = 0, time = 0;
      for (const int e : path->edges) {
        bool counted = false;
        for (const Constraint& c : set.constraints()) {
          if (c.kind != ConstraintKind::kPenalty || c.rule_id != v.rule_id || !in(c, e)) continue;
          ++phi_sum;
          if (!counted) length += g.edge(e).length_m, time += g.edge(e).time_s, counted = true;
        }
      }
      CHECK(v.edges == phi_sum);
      CHECK(v.length_m == Approx(length).epsilon(1e-12));
      CHECK(v.time_s == Approx(time).epsilon(1e-12));
      CHECK(v.length_m > 0);
      ++broken;
    }
  }
  CHECK(broken > 0);
  // a path breaking nothing has no entry
  CHECK(set.rule_violations(g, {}).empty());
}
