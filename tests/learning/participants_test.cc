// Tests of the participant generator (learning/participants.h) on the embedded worlds.
#include "learning/participants.h"

#include <catch2/catch.hpp>

#include "learning/planner_problem.h"
#include "learning/stats.h"
#include "planner/constraints.h"
#include "planner/metrics.h"
#include "planner/scenario.h"
#include "worlds/rules.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::learning;

namespace {

// The largest share of traversable points on a line along a road's direction through its polygon,
// over lines 0.25 m apart across it.
double free_line_share(const World& world, const Rule& road) {
  const Vec2 lo = road.polygon.min_corner(), hi = road.polygon.max_corner();
  const int axis = std::abs(road.direction.x()) > 0.5 ? 0 : 1;
  double best = 0.0;
  for (double across = lo[1 - axis] + 0.01; across < hi[1 - axis]; across += 0.25) {
    int free = 0, n = 0;
    for (double along = lo[axis] + 0.1; along < hi[axis] - 0.1; along += 0.25, ++n) {
      Vec2 p;
      p[axis] = along;
      p[1 - axis] = across;
      free += world.traversable(p);
    }
    if (n > 0) best = std::max(best, static_cast<double>(free) / n);
  }
  return best;
}

// The length of a road along its direction [m].
double road_length(const Rule& road) {
  const Vec2 size = road.polygon.max_corner() - road.polygon.min_corner();
  return std::abs(road.direction.x()) > 0.5 ? size.x() : size.y();
}

}  // namespace

TEST_CASE("participants: rule counts have the spread of Table 1 and the rules are valid") {
  const World world = load_world(default_world_dir());
  const planner::LatticeGraph graph = planner::build_lattice_graph(world, {});
  std::vector<double> totals, avoid, speed, roads;
  for (int i = 0; i < 60; ++i) {
    const Participant p = generate_participant(world, 1000 + static_cast<std::uint64_t>(i), i);
    INFO("participant " << i << "\n" << p.rules_yaml);
    CHECK(p.rules() >= 10);
    CHECK(p.rules() <= 38);
    CHECK(p.roads() <= 40);
    CHECK(p.avoid_zones >= 1);
    CHECK(p.avoid_zones <= 9);
    CHECK(p.speed_zones <= 19);
    // the planner reads it, every polygon on the map
    const RuleSet rules = parse_rules(p.rules_yaml, "participant");
    CHECK(static_cast<int>(rules.rules.size()) == p.rules());
    const planner::ConstraintSet cs = planner::build_constraints(graph, rules);
    CHECK(cs.size() >= p.rules());
    totals.push_back(p.rules());
    avoid.push_back(p.avoid_zones);
    speed.push_back(p.speed_zones);
    roads.push_back(p.roads());
  }
  // the documented means (about 20.5 rules, 4 avoid zones), with sampling slack
  CHECK(summarize(totals).mean == Approx(20.5).margin(3.0));
  CHECK(summarize(avoid).mean == Approx(4.0).margin(1.0));
  CHECK(summarize(totals).min < 14);
  CHECK(summarize(totals).max > 30);
  CHECK(summarize(speed).max >= 12);
}

TEST_CASE("participants: roads lie along free space and zones over their areas") {
  const World world = load_world(default_world_dir());
  const Participant p = generate_participant(world, 77, 0);
  const RuleSet rules = parse_rules(p.rules_yaml, "participant");
  for (const Rule& r : rules.rules) {
    INFO(r.id);
    const Vec2 c = r.polygon.centroid();
    if (r.type == RuleType::kOneWayRoad || r.type == RuleType::kTwoWayRoad) {
      // a road lies along a free line (its seed's), its direction along an axis
      CHECK(free_line_share(world, r) == Approx(1.0).margin(0.05));
      CHECK((std::abs(r.direction.x()) == Approx(1.0) || std::abs(r.direction.y()) == Approx(1.0)));
    }
    if (r.type == RuleType::kAvoid) {
      bool over = false;
      for (const Area& a : world.areas) {
        const bool kind = a.kind == AreaKind::kHighPedestrianTraffic || a.kind == AreaKind::kHumanWorkArea ||
                          a.kind == AreaKind::kHumanBreakArea;
        over = over || (kind && a.polygon.contains(c));
      }
      CHECK(over);
    }
  }
}

TEST_CASE("participants: the same seed gives the same participant, another seed another one") {
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const Participant a = generate_participant(world, 5, 0), b = generate_participant(world, 5, 0);
  const Participant c = generate_participant(world, 6, 0);
  CHECK(a.rules_yaml == b.rules_yaml);
  CHECK(a.rules_yaml != c.rules_yaml);
  // the tiny world works too: every rule parses
  CHECK_NOTHROW(parse_rules(c.rules_yaml, "tiny participant"));
}

TEST_CASE("participants: hidden weights lie inside the bounds with the documented ranges") {
  std::vector<ConstraintInfo> cs;
  for (int k = 0; k < 200; ++k) {
    ConstraintInfo c;
    c.id = "c";
    c.id += std::to_string(k);
    c.penalty = k % 3 != 0;
    c.lower = c.penalty ? 0.0 : -0.99;
    c.upper = c.penalty ? 5000.0 : 0.0;
    cs.push_back(c);
  }
  const Eigen::VectorXd w = draw_hidden_weights(cs, 1.0, 42);
  for (int k = 0; k < 200; ++k) {
    const ConstraintInfo& c = cs[static_cast<std::size_t>(k)];
    CHECK(w[k] >= c.lower);
    CHECK(w[k] <= c.upper);
    if (c.penalty) {
      CHECK(w[k] >= 0.05);
      CHECK(w[k] <= 20.0);
    } else {
      CHECK(w[k] <= 0.05 * c.lower);
      CHECK(w[k] >= 0.95 * c.lower);
    }
  }
  // strictness scales the penalties
  const Eigen::VectorXd strict = draw_hidden_weights(cs, 2.0, 42);
  CHECK(strict[1] == Approx(2.0 * w[1]));
  CHECK(strict[0] == w[0]);
}

namespace {

// n rules of the given kinds in turn, each with a reward and a penalty constraint for roads and one
// penalty constraint otherwise.
std::vector<ConstraintInfo> rules_of_kinds(int n, const std::vector<std::string>& kinds) {
  std::vector<ConstraintInfo> cs;
  for (int r = 0; r < n; ++r) {
    const std::string kind = kinds[static_cast<std::size_t>(r) % kinds.size()];
    const bool road = kind == "one_way_road" || kind == "two_way_road";
    for (int lane = 0; lane < (kind == "two_way_road" ? 2 : 1); ++lane) {
      for (const bool penalty : {false, true}) {
        if (!road && !penalty) continue;
        ConstraintInfo c;
        c.rule_id = "r" + std::to_string(r);
        c.id = c.rule_id + (lane ? ".back" : "") + (penalty ? ".penalty" : ".reward");
        c.penalty = penalty;
        c.lower = penalty ? 0.0 : -0.99;
        c.upper = penalty ? 1e5 : 0.0;
        c.rule_kind = kind;
        cs.push_back(c);
      }
    }
  }
  return cs;
}

// The penalty weights of the rules of one kind.
std::vector<double> penalties_of(const std::vector<ConstraintInfo>& cs, const Eigen::VectorXd& w, const std::string& kind) {
  std::vector<double> out;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    if (cs[k].penalty && cs[k].rule_kind == kind) out.push_back(w[static_cast<Eigen::Index>(k)]);
  }
  return out;
}

std::vector<double> logs(const std::vector<double>& v) {
  std::vector<double> out;
  for (const double x : v) out.push_back(std::log(x));
  return out;
}

}  // namespace

TEST_CASE("participants: rule importances depend on the kind, the same for all of a rule's penalty constraints") {
  const auto cs = rules_of_kinds(300, {"avoid", "speed_limit", "one_way_road", "two_way_road"});
  const Eigen::VectorXd w = draw_rule_importances(cs, 1.0, 5);
  // medians in the order of the kinds' base importances (60, 30, 20 s)
  const double avoid = summarize(penalties_of(cs, w, "avoid")).median;
  const double road = summarize(penalties_of(cs, w, "one_way_road")).median;
  const double speed = summarize(penalties_of(cs, w, "speed_limit")).median;
  CHECK(avoid > road);
  CHECK(road > speed);
  // a two-way road's two wrong-way constraints are one rule, one importance; its rewards one share
  for (std::size_t k = 0; k + 2 < cs.size(); ++k) {
    if (cs[k].rule_kind != "two_way_road" || cs[k].rule_id != cs[k + 2].rule_id) continue;
    CHECK(w[static_cast<Eigen::Index>(k)] == w[static_cast<Eigen::Index>(k + 2)]);
  }
  // penalties positive, rewards negative; the same seed, the same weights
  for (std::size_t k = 0; k < cs.size(); ++k) CHECK((cs[k].penalty ? w[static_cast<Eigen::Index>(k)] > 0 : w[static_cast<Eigen::Index>(k)] < 0));
  CHECK(draw_rule_importances(cs, 1.0, 5) == w);
  CHECK(draw_rule_importances(cs, 1.0, 6) != w);
  // strictness scales the penalties only
  const Eigen::VectorXd strict = draw_rule_importances(cs, 3.0, 5);
  REQUIRE(!cs[2].penalty);  // the first road's reward
  CHECK(strict[1] == Approx(3.0 * w[1]));
  CHECK(strict[2] == w[2]);
}

TEST_CASE("participants: who draws more rules cares less about each and more unevenly") {
  const ImportanceModel m;
  // the mean log importance falls by gamma log(n2 / n1), the spread grows from sigma_few to sigma_many
  const auto few = rules_of_kinds(10, {"avoid"}), many = rules_of_kinds(38, {"avoid"});
  std::vector<double> few_logs, many_logs;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (const double x : logs(penalties_of(few, draw_rule_importances(few, 1.0, seed), "avoid"))) few_logs.push_back(x);
    for (const double x : logs(penalties_of(many, draw_rule_importances(many, 1.0, seed), "avoid"))) many_logs.push_back(x);
  }
  const Summary f = summarize(few_logs), g = summarize(many_logs);
  CHECK(f.mean - g.mean == Approx(m.gamma * std::log(38.0 / 10.0)).margin(0.05));
  CHECK(f.mean == Approx(std::log(m.base_avoid_s * std::pow(m.n_ref / 10.0, m.gamma))).margin(0.05));
  CHECK(f.sd == Approx(m.sigma_few).margin(0.03));
  CHECK(g.sd == Approx(m.sigma_many).margin(0.03));
  // rewards: a share c(n) [f_lo, f_hi] of l, beyond l (outside the learner's bounds) only for few rules
  const auto road_few = rules_of_kinds(10, {"one_way_road"}), road_many = rules_of_kinds(38, {"one_way_road"});
  int outside_few = 0, outside_many = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const Eigen::VectorXd a = draw_rule_importances(road_few, 1.0, seed), b = draw_rule_importances(road_many, 1.0, seed);
    for (std::size_t k = 0; k < road_few.size(); ++k) {
      if (road_few[k].penalty) continue;
      const double share = a[static_cast<Eigen::Index>(k)] / road_few[k].lower;
      CHECK(share >= std::pow(2.1, 0.5) * m.f_lo - 1e-12);
      CHECK(share <= std::pow(2.1, 0.5) * m.f_hi + 1e-12);
      outside_few += a[static_cast<Eigen::Index>(k)] < road_few[k].lower;
    }
    for (std::size_t k = 0; k < road_many.size(); ++k) {
      if (!road_many[k].penalty) outside_many += b[static_cast<Eigen::Index>(k)] < road_many[k].lower;
    }
  }
  CHECK(outside_few > 0);
  CHECK(outside_many == 0);
}

TEST_CASE("participants: roads form a network of long corridor roads with a sense of rotation") {
  const World world = load_world(default_world_dir());
  const Vec2 centre = 0.5 * (world.grid.origin() + world.grid.origin() + Vec2(world.grid.width_m(), world.grid.height_m()));
  std::vector<double> lengths;
  int roads = 0, apart = 0, joined = 0, circulating = 0, one_way_circulating = 0, one_way_with = 0;
  for (int i = 0; i < 12; ++i) {
    const Participant p = generate_participant(world, 500 + static_cast<std::uint64_t>(i), i);
    const RuleSet rules = parse_rules(p.rules_yaml, "participant");
    std::vector<const Rule*> earlier;
    circulating += p.circulation != 0;
    for (const Rule& r : rules.rules) {
      if (r.type != RuleType::kOneWayRoad && r.type != RuleType::kTwoWayRoad) continue;
      INFO("participant " << i << ", " << r.id);
      ++roads;
      lengths.push_back(road_length(r));
      // a road overlaps earlier roads little (25% of its area in the generator's first attempts)
      const Vec2 lo = r.polygon.min_corner(), hi = r.polygon.max_corner();
      double overlap = 0.0;
      bool touches = false;
      for (const Rule* e : earlier) {
        const Vec2 a = lo.cwiseMax(e->polygon.min_corner()), b = hi.cwiseMin(e->polygon.max_corner());
        if ((b - a).minCoeff() > 0) overlap += (b - a).prod();
        touches = touches || (b - a).minCoeff() > -1.6;  // within 1.6 m of an earlier road
      }
      apart += overlap <= 0.25 * (hi - lo).prod() + 1e-9;
      joined += !earlier.empty() && touches;
      earlier.push_back(&r);
      // one-way roads of a circulating participant run around the centre in its sense
      if (r.type == RuleType::kOneWayRoad && p.circulation != 0) {
        const Vec2 mid = 0.5 * (lo + hi);
        const Vec2 tangent(-(mid.y() - centre.y()), mid.x() - centre.x());
        ++one_way_circulating;
        one_way_with += tangent.dot(r.direction) * p.circulation > 0;
      }
    }
  }
  REQUIRE(roads > 40);
  // long: most span 20 m or more (a free run up to 40-80 m; obstacles cut some short)
  CHECK(summarize(lengths).median >= 20.0);
  CHECK(summarize(lengths).min >= 6.0 - 1e-9);
  // where there was no road yet, but for a few drawn after many attempts on a crowded map
  CHECK(apart >= roads * 8 / 10);
  // a network: most roads after a participant's first join an earlier one
  CHECK(joined >= (roads - 12) / 2);
  // most participants circulate, and then all their one-way roads do
  CHECK(circulating >= 6);
  CHECK(one_way_with == one_way_circulating);
}

TEST_CASE("participants: the roads are what makes an initial specification demanding") {
  // initial task time ratio of a participant's rules, and of the same rules without their roads
  const World world = load_world(default_world_dir());
  planner::ScenarioOptions so;
  so.world = default_world_dir();
  so.rules_path = "none";
  const planner::Scenario base = planner::Scenario::load(so);
  const planner::MetricsBaseline baseline = planner::compute_baseline(base.graph(), {1, false});
  auto ratio = [&](const std::string& yaml) {
    const planner::Scenario s = base.with_rules(yaml, "participant");
    const planner::ConstraintSet& c = s.constraints();
    return planner::compute_metrics(s.graph(), c, c.initial_weights(), baseline, {1, false}).time_ratio_task;
  };
  int demanding = 0, checked = 0;
  for (int i = 0; i < 6; ++i) {
    const Participant p = generate_participant(world, 900 + static_cast<std::uint64_t>(i), i);
    if (p.roads() < 6) continue;
    RuleSet rules = parse_rules(p.rules_yaml, "participant");
    RuleSet zones;
    for (const Rule& r : rules.rules) {
      if (r.type != RuleType::kOneWayRoad && r.type != RuleType::kTwoWayRoad) zones.rules.push_back(r);
    }
    const double with = ratio(p.rules_yaml), without = ratio(rules_yaml(zones));
    INFO("participant " << i << ": " << p.roads() << " roads, time ratio " << with << ", without roads " << without);
    ++checked;
    CHECK(with >= 1.0);
    demanding += with > without + 0.1;
  }
  REQUIRE(checked >= 3);
  CHECK(demanding == checked);
}
