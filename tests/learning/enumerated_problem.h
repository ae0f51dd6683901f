// A learning problem on a small grid graph whose simple paths are all enumerated: the tests' oracle.
// Optimal paths are found by comparing every simple path (cost t + phi . w, ties to fewer edges, then
// to the lexicographically smaller edge sequence), so nothing here shares code with the planner.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "learning/feasible_space.h"
#include "learning/problem.h"

namespace aplnav::learning::testing {

struct GridEdge {
  int from = -1;
  int to = -1;
  double time_s = 1.0;
};

class EnumeratedProblem : public Problem {
 public:
  // A w x h grid, 4-connected in both directions, edge times in [1, 2) from `seed`. Constraints: one
  // reward along the middle row (+x), its wrong-way penalty, and `penalties` avoid zones (random
  // boxes of edges). Tasks: the given (source, target) vertex pairs.
  EnumeratedProblem(int w, int h, std::uint64_t seed, int penalties, std::vector<std::pair<int, int>> tasks)
      : w_(w), h_(h), task_pairs_(std::move(tasks)) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> time(1.0, 2.0);
    auto id = [w](int x, int y) { return y * w + x; };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (x + 1 < w) add_pair(id(x, y), id(x + 1, y), time(rng));
        if (y + 1 < h) add_pair(id(x, y), id(x, y + 1), time(rng));
      }
    }
    double total = 0.0;
    for (const auto& e : edges_) total += e.time_s;

    // the road along the middle row: reward with it, penalty against it
    const int row = h / 2;
    std::vector<int> with, against;
    for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
      const GridEdge& g = edges_[static_cast<std::size_t>(e)];
      if (g.from / w != row || g.to / w != row) continue;
      (g.to == g.from + 1 ? with : against).push_back(e);
    }
    double t_min = 1e9;
    for (int e : with) t_min = std::min(t_min, edges_[static_cast<std::size_t>(e)].time_s);
    add_constraint("road.reward", "road", false, -(1.0 - 0.01) * t_min, 0.0, with);
    add_constraint("road.penalty", "road", true, 0.0, total, against);

    // avoid zones: boxes of vertices, every edge touching one
    std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1);
    for (int z = 0; z < penalties; ++z) {
      const int x0 = px(rng), y0 = py(rng);
      const int x1 = std::min(w - 1, x0 + 1), y1 = std::min(h - 1, y0 + (z % 2));
      std::vector<int> inside;
      for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
        const GridEdge& g = edges_[static_cast<std::size_t>(e)];
        auto in = [&](int v) { return v % w >= x0 && v % w <= x1 && v / w >= y0 && v / w <= y1; };
        if (in(g.from) || in(g.to)) inside.push_back(e);
      }
      const std::string name = "zone" + std::to_string(z);
      add_constraint(name + ".penalty", name, true, 0.0, total, inside);
    }

    // every simple path of every task
    for (const auto& [s, g] : task_pairs_) paths_.push_back(enumerate(s, g));
  }

  int num_tasks() const override { return static_cast<int>(task_pairs_.size()); }
  std::string task_name(int t) const override {
    return std::to_string(task_pairs_[static_cast<std::size_t>(t)].first) + "->" +
           std::to_string(task_pairs_[static_cast<std::size_t>(t)].second);
  }
  const std::vector<ConstraintInfo>& constraints() const override { return constraints_; }

  PathInfo optimal_path(int task, const Eigen::VectorXd& w) const override {
    const std::vector<PathInfo>& all = paths_[static_cast<std::size_t>(task)];
    const PathInfo* best = nullptr;
    double best_cost = 0.0;
    for (const PathInfo& p : all) {
      const double c = path_cost(p, w);
      if (!best || c < best_cost - 1e-9 ||
          (std::abs(c - best_cost) <= 1e-9 && (p.edges.size() < best->edges.size() ||
                                                (p.edges.size() == best->edges.size() && p.edges < best->edges)))) {
        best = &p;
        best_cost = c;
      }
    }
    return *best;
  }

  // Time ratio over the tasks; "global" over the tasks too (small graphs, no all-pairs here); entropy
  // ratio of eqs. 4-6 over the grid's vertices.
  SpecMetrics metrics(const Eigen::VectorXd& w) const override {
    SpecMetrics m;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dim());
    double with = 0.0, without = 0.0;
    for (int t = 0; t < num_tasks(); ++t) {
      with += optimal_path(t, w).time_s;
      without += optimal_path(t, zero).time_s;
    }
    m.time_ratio_task = with / without;
    m.time_ratio_global = m.time_ratio_task;
    m.entropy_ratio = entropy(w) / entropy(zero);
    return m;
  }

  // Every simple path of a task.
  const std::vector<PathInfo>& all_paths(int task) const { return paths_[static_cast<std::size_t>(task)]; }
  const std::vector<GridEdge>& edges() const { return edges_; }

 private:
  void add_pair(int a, int b, double t) {
    edges_.push_back({a, b, t});
    edges_.push_back({b, a, t});
  }

  void add_constraint(const std::string& id, const std::string& rule, bool penalty, double lo, double hi,
                      const std::vector<int>& edges) {
    ConstraintInfo c;
    c.id = id;
    c.rule_id = rule;
    c.penalty = penalty;
    c.lower = lo;
    c.upper = hi;
    constraints_.push_back(c);
    members_.push_back(std::set<int>(edges.begin(), edges.end()));
  }

  PathInfo make_path(const std::vector<int>& edges, int source) const {
    PathInfo p;
    p.edges = edges;
    p.vertices.push_back(source);
    p.phi.assign(constraints_.size(), 0);
    for (const int e : edges) {
      p.time_s += edges_[static_cast<std::size_t>(e)].time_s;
      p.vertices.push_back(edges_[static_cast<std::size_t>(e)].to);
      for (std::size_t k = 0; k < members_.size(); ++k) p.phi[k] += static_cast<int>(members_[k].count(e));
    }
    p.hash = hash_edges(p.edges);
    return p;
  }

  std::vector<PathInfo> enumerate(int s, int g) const {
    std::vector<PathInfo> out;
    std::vector<int> stack;
    std::vector<bool> on(static_cast<std::size_t>(w_ * h_), false);
    std::function<void(int)> dfs = [&](int v) {
      if (v == g) {
        out.push_back(make_path(stack, s));
        return;
      }
      on[static_cast<std::size_t>(v)] = true;
      for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
        const GridEdge& ge = edges_[static_cast<std::size_t>(e)];
        if (ge.from != v || on[static_cast<std::size_t>(ge.to)]) continue;
        stack.push_back(e);
        dfs(ge.to);
        stack.pop_back();
      }
      on[static_cast<std::size_t>(v)] = false;
    };
    dfs(s);
    return out;
  }

  double entropy(const Eigen::VectorXd& w) const {
    double h = 0.0;
    for (int v = 0; v < w_ * h_; ++v) {
      std::vector<double> inv;
      for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
        if (edges_[static_cast<std::size_t>(e)].from != v) continue;
        double c = edges_[static_cast<std::size_t>(e)].time_s;
        for (std::size_t k = 0; k < members_.size(); ++k) c += static_cast<double>(members_[k].count(e)) * w[static_cast<Eigen::Index>(k)];
        inv.push_back(1.0 / c);
      }
      double sum = 0.0;
      for (double x : inv) sum += x;
      for (double x : inv) h -= (x / sum) * std::log2(x / sum);
    }
    return h;
  }

  int w_, h_;
  std::vector<std::pair<int, int>> task_pairs_;
  std::vector<GridEdge> edges_;
  std::vector<ConstraintInfo> constraints_;
  std::vector<std::set<int>> members_;
  std::vector<std::vector<PathInfo>> paths_;
};

// A hidden weight strictly inside the bounds, drawn from `seed`: penalties log-uniform in [0.05, 5] s
// per edge, rewards a uniform share in (0.1, 0.9) of the lower bound.
inline Eigen::VectorXd hidden_weight(const Problem& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd w(p.dim());
  for (int k = 0; k < p.dim(); ++k) {
    const ConstraintInfo& c = p.constraints()[static_cast<std::size_t>(k)];
    w[k] = c.penalty ? 0.05 * std::pow(100.0, u(rng)) : c.lower * (0.1 + 0.8 * u(rng));
  }
  return w;
}

// All vertices of F by brute force (every choice of d tight constraints with a unique feasible
// solution). For small d only.
inline std::vector<Eigen::VectorXd> brute_force_vertices(const FeasibleSpace& f) {
  const int d = f.dim();
  std::vector<Eigen::VectorXd> normals;
  std::vector<double> offsets;
  for (int k = 0; k < d; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
    e[k] = 1.0;
    normals.push_back(e);
    offsets.push_back(f.lower()[k]);
    normals.push_back(e);
    offsets.push_back(f.upper()[k]);
  }
  for (const HalfSpace& hs : f.rows()) {
    normals.push_back(hs.a);
    offsets.push_back(hs.b);
  }
  const int n = static_cast<int>(normals.size());
  std::vector<Eigen::VectorXd> out;
  std::vector<bool> mask(static_cast<std::size_t>(n), false);
  std::fill(mask.begin(), mask.begin() + std::min(d, n), true);
  do {
    Eigen::MatrixXd a(d, d);
    Eigen::VectorXd b(d);
    int r = 0;
    for (int i = 0; i < n; ++i) {
      if (!mask[static_cast<std::size_t>(i)]) continue;
      a.row(r) = normals[static_cast<std::size_t>(i)].transpose();
      b[r] = offsets[static_cast<std::size_t>(i)];
      ++r;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
    if (lu.rank() < d) continue;
    const Eigen::VectorXd w = lu.solve(b);
    if (!f.contains(w)) continue;
    if (std::none_of(out.begin(), out.end(), [&](const Eigen::VectorXd& o) { return f.same_point(o, w); })) out.push_back(w);
  } while (std::prev_permutation(mask.begin(), mask.end()));
  return out;
}

}  // namespace aplnav::learning::testing
