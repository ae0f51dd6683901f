// The learner's problem on the planner, with per-thread shortest-path trees (see planner_problem.h).
#include "learning/planner_problem.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>

#include "worlds/errors.h"
#include "worlds/rules.h"

namespace aplnav::learning {
namespace {

std::atomic<std::uint64_t> next_serial{1};

// Edge costs and start trees for one weight vector of one problem.
struct CostEntry {
  std::uint64_t owner = 0;
  planner::Weights w;
  planner::EdgeCosts costs;
  std::vector<std::pair<int, std::vector<int>>> trees;  // (source, parent edge per vertex; -1 at source)
  std::uint64_t last_use = 0;
};

// weight vectors kept per thread: the posterior policies try the same 16 sample weights on every task of
// L', so fewer entries would rebuild their costs for each task (about 2.4 MB an entry on the facility)
constexpr std::size_t kEntries = 20;
constexpr std::size_t kTrees = 32;    // start trees kept per weight vector

// bumped by forget_thread_cache(); a thread whose cache is older clears it at its next lookup
std::atomic<std::uint64_t> cache_generation{0};

struct ThreadCache {
  std::uint64_t generation = 0;
  std::vector<std::unique_ptr<CostEntry>> entries;
  planner::SearchWorkspace ws;
  std::uint64_t clock = 0;
};

thread_local ThreadCache cache;

// Forgets what the entries hold but keeps their memory, as replacing an entry does (so that a "cold"
// cache in a benchmark costs the searches, not the operating system's page faults of fresh memory).
void invalidate(ThreadCache& c) {
  for (auto& e : c.entries) {
    e->owner = 0;
    e->w.resize(0);
    e->trees.clear();
    e->last_use = 0;
  }
}

CostEntry& entry_for(std::uint64_t owner, const planner::LatticeGraph& graph, const planner::ConstraintSet& constraints,
                     const Eigen::VectorXd& w) {
  if (const std::uint64_t g = cache_generation.load(std::memory_order_acquire); g != cache.generation) {
    invalidate(cache);
    cache.generation = g;
  }
  ++cache.clock;
  for (auto& e : cache.entries) {
    if (e->owner == owner && e->w.size() == w.size() && e->w == w) {
      e->last_use = cache.clock;
      return *e;
    }
  }
  // a new entry, in place of the least recently used one
  if (cache.entries.size() < kEntries) cache.entries.push_back(std::make_unique<CostEntry>());
  auto victim = std::min_element(cache.entries.begin(), cache.entries.end(),
                                 [](const auto& a, const auto& b) { return a->last_use < b->last_use; });
  CostEntry& e = **victim;
  e.owner = owner;
  e.w = w;
  e.costs.assign(graph, constraints, e.w);
  e.trees.clear();
  e.last_use = cache.clock;
  return e;
}

const std::vector<int>& tree_for(CostEntry& e, const planner::LatticeGraph& graph, int source) {
  for (auto& [s, parents] : e.trees) {
    if (s == source) return parents;
  }
  if (e.trees.size() >= kTrees) e.trees.erase(e.trees.begin());
  planner::shortest_path_tree(graph, e.costs, source, cache.ws);
  std::vector<int> parents(static_cast<std::size_t>(graph.num_vertices()), -2);  // -2: unreached
  for (const int v : cache.ws.settled()) parents[static_cast<std::size_t>(v)] = cache.ws.parent_edge(v);
  e.trees.emplace_back(source, std::move(parents));
  return e.trees.back().second;
}

}  // namespace

void PlannerProblem::forget_thread_cache() {
  cache_generation.fetch_add(1, std::memory_order_acq_rel);
  invalidate(cache);
}

PathInfo to_path_info(const planner::Path& path) {
  PathInfo p;
  p.edges = path.edges;
  p.vertices = path.vertices;
  p.time_s = path.time_s;
  p.phi = path.phi;
  p.hash = hash_edges(p.edges);
  return p;
}

PlannerProblem::PlannerProblem(planner::Scenario scenario, const planner::MetricsBaseline& baseline,
                               planner::MetricsOptions metrics)
    : scenario_(std::move(scenario)),
      graph_(scenario_.graph()),
      constraints_(scenario_.constraints()),
      baseline_(baseline),
      metrics_options_(metrics),
      serial_(next_serial++) {
  for (const planner::Constraint& c : constraints_.constraints()) {
    ConstraintInfo info;
    info.id = c.id;
    info.rule_id = c.rule_id;
    info.penalty = c.kind == planner::ConstraintKind::kPenalty;
    info.lower = c.lower;
    info.upper = c.upper;
    APLNAV_DEMAND(c.rule >= 0 && c.rule < static_cast<int>(scenario_.rules().rules.size()));
    info.rule_kind = aplnav::to_string(scenario_.rules().rules[static_cast<std::size_t>(c.rule)].type);
    info_.push_back(std::move(info));
  }
}

planner::Path PlannerProblem::planner_path(int task, const planner::Weights& w) const {
  const planner::GraphTask& t = graph_.tasks()[static_cast<std::size_t>(task)];
  CostEntry& e = entry_for(serial_, graph_, constraints_, w);
  const std::vector<int>& parents = tree_for(e, graph_, t.source);
  if (parents[static_cast<std::size_t>(t.target)] == -2)
    APLNAV_FAIL("planner problem: task " + t.name + " has no path (the graph is not strongly connected)");

  // walk the tree back from the target
  planner::Path path;
  for (int v = t.target; v != t.source;) {
    const int edge = parents[static_cast<std::size_t>(v)];
    path.edges.push_back(edge);
    v = graph_.edge(edge).from;
  }
  std::reverse(path.edges.begin(), path.edges.end());
  path.vertices.push_back(t.source);
  for (const int edge : path.edges) path.vertices.push_back(graph_.edge(edge).to);
  planner::describe_path(constraints_, e.costs, graph_, path);
  return path;
}

PathInfo PlannerProblem::optimal_path(int task, const planner::Weights& w) const {
  return to_path_info(planner_path(task, w));
}

SpecMetrics PlannerProblem::metrics(const planner::Weights& w) const {
  const planner::Metrics m = planner::compute_metrics(graph_, constraints_, w, baseline_, metrics_options_);
  SpecMetrics out;
  out.time_ratio_task = m.time_ratio_task;
  out.time_ratio_global = metrics_options_.global ? m.time_ratio_global : std::numeric_limits<double>::quiet_NaN();
  out.entropy_ratio = m.entropy_ratio;
  return out;
}

}  // namespace aplnav::learning
