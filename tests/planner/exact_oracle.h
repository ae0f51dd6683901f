// An independent reference for the planner's exact costs (planner/search.h), for the planner's and
// the learner's tests: exact rationals (Boost.Multiprecision's cpp_rational) built from the doubles the
// planner is given, with the documented rounding of tiny values, and a Bellman-Ford on (cost, edges)
// that also counts the optimal paths, so that tests can see the ties they exercise. It shares no code
// with the planner's search: it reads the graph's edge list and the constraints' edge lists only.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <vector>

#include <boost/multiprecision/cpp_int.hpp>

#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/weights.h"

namespace aplnav::testing::exact {

using Rational = boost::multiprecision::cpp_rational;
using BigInt = boost::multiprecision::cpp_int;

// 2^e as a rational, e of either sign.
inline Rational pow2(int e) {
  const BigInt one = 1;
  return e >= 0 ? Rational(BigInt(one << e)) : Rational(one, BigInt(one << -e));
}

// The double x as the exact rational it stands for.
inline Rational exact(double x) {
  if (x == 0.0) return Rational(0);
  int e = 0;
  const double m = std::frexp(x, &e);  // x = m 2^e, 0.5 <= |m| < 1
  const auto mantissa = static_cast<long long>(std::ldexp(m, 53));
  return Rational(BigInt(mantissa)) * pow2(e - 53);
}

// x as the planner takes it: the nearest multiple of 2^-60 s (planner/search.h; x itself for every
// |x| >= 2^-8 s). Halfway cases, which the tests do not produce, go up here.
inline Rational planner_value(double x) {
  const Rational scaled = exact(x) * pow2(60);
  const BigInt n = boost::multiprecision::numerator(scaled), d = boost::multiprecision::denominator(scaled);
  if (d == 1) return exact(x);
  // floor((2n + d) / 2d)
  const BigInt num = 2 * n + d, den = 2 * d;
  BigInt q = num / den;
  if (num % den != 0 && num < 0) q -= 1;
  return Rational(q) * pow2(-60);
}

// c(e) = t(e) + the weights of the constraints containing e, from the constraints' edge lists.
inline std::vector<Rational> edge_costs(const planner::LatticeGraph& g, const planner::ConstraintSet& set,
                                        const planner::Weights& w) {
  std::vector<Rational> c(static_cast<std::size_t>(g.num_edges()));
  for (int e = 0; e < g.num_edges(); ++e) c[static_cast<std::size_t>(e)] = planner_value(g.edge(e).time_s);
  for (int k = 0; k < set.size(); ++k) {
    const Rational wk = planner_value(w[k]);
    for (const int e : set[k].edges) c[static_cast<std::size_t>(e)] += wk;
  }
  return c;
}

// Per-edge weights: c(e) = t(e) + w(e).
inline std::vector<Rational> edge_costs(const planner::LatticeGraph& g, const std::vector<double>& edge_w) {
  std::vector<Rational> c(static_cast<std::size_t>(g.num_edges()));
  for (int e = 0; e < g.num_edges(); ++e) {
    c[static_cast<std::size_t>(e)] = planner_value(g.edge(e).time_s) + planner_value(edge_w[static_cast<std::size_t>(e)]);
  }
  return c;
}

// The exact cost of a path given by its edges.
inline Rational path_cost(const std::vector<Rational>& cost, const std::vector<int>& edges) {
  Rational sum = 0;
  for (const int e : edges) sum += cost[static_cast<std::size_t>(e)];
  return sum;
}

// Optimal (cost, edges) from a source to every vertex, and how many optimal paths reach each.
struct Reference {
  std::vector<bool> reached;
  std::vector<Rational> cost;
  std::vector<int> hops;
  std::vector<double> optimal_paths;  // paths of the optimal cost and edge count
};

// Bellman-Ford (queue-based) on lexicographic (cost, edges) over all edges of g.
inline Reference bellman_ford(const planner::LatticeGraph& g, const std::vector<Rational>& cost, int source) {
  const auto n = static_cast<std::size_t>(g.num_vertices());
  Reference r{std::vector<bool>(n, false), std::vector<Rational>(n), std::vector<int>(n, 0), std::vector<double>(n, 0.0)};
  std::vector<std::vector<int>> out(n);
  for (int e = 0; e < g.num_edges(); ++e) out[static_cast<std::size_t>(g.edge(e).from)].push_back(e);
  const auto s = static_cast<std::size_t>(source);
  r.reached[s] = true;
  std::deque<std::size_t> queue{s};
  std::vector<bool> queued(n, false);
  queued[s] = true;
  while (!queue.empty()) {
    const std::size_t u = queue.front();
    queue.pop_front();
    queued[u] = false;
    for (const int e : out[u]) {
      const auto v = static_cast<std::size_t>(g.edge(e).to);
      const Rational c = r.cost[u] + cost[static_cast<std::size_t>(e)];
      const int h = r.hops[u] + 1;
      if (!r.reached[v] || c < r.cost[v] || (c == r.cost[v] && h < r.hops[v])) {
        r.reached[v] = true;
        r.cost[v] = c;
        r.hops[v] = h;
        if (!queued[v]) {
          queued[v] = true;
          queue.push_back(v);
        }
      }
    }
  }
  // count the optimal paths: over the tight edges, in order of edge count (costs are positive, so
  // a tight edge adds one edge)
  std::vector<std::vector<std::size_t>> by_hops(n + 1);
  for (std::size_t v = 0; v < n; ++v) {
    if (r.reached[v]) by_hops[static_cast<std::size_t>(r.hops[v])].push_back(v);
  }
  r.optimal_paths[s] = 1.0;
  for (std::size_t h = 0; h < n; ++h) {
    for (const std::size_t u : by_hops[h]) {
      for (const int e : out[u]) {
        const auto v = static_cast<std::size_t>(g.edge(e).to);
        if (r.hops[v] == r.hops[u] + 1 && r.cost[u] + cost[static_cast<std::size_t>(e)] == r.cost[v]) {
          r.optimal_paths[v] += r.optimal_paths[u];
        }
      }
    }
  }
  return r;
}

}  // namespace aplnav::testing::exact
