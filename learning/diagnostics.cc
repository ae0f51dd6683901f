// Per-iteration diagnostics (see diagnostics.h).
#include "learning/diagnostics.h"

#include <cmath>
#include <algorithm>
#include <random>
#include <set>

#include "learning/posterior.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace {

// c_k = scale / (u_k - l_k): a direction in normalised coordinates (a zero-width bound counts as 1).
planner::Weights normalised(const FeasibleSpace& space, const Eigen::VectorXd& z) {
  planner::Weights c(space.dim());
  for (int k = 0; k < space.dim(); ++k) {
    const double width = space.upper()[k] - space.lower()[k];
    c[k] = z[k] / (width > 0 ? width : 1.0);
  }
  return c;
}

double mean_time(const std::vector<PathInfo>& paths) {
  double sum = 0.0;
  for (const PathInfo& p : paths) sum += p.time_s;
  return paths.empty() ? 0.0 : sum / static_cast<double>(paths.size());
}

}  // namespace

nlohmann::json diagnostics_json(const Diagnostics& d) {
  return {{"iteration", d.iteration},
          {"regret", std::isfinite(d.regret) ? nlohmann::json(d.regret) : nlohmann::json(nullptr)},
          {"time_ratio_task", d.time_ratio_task},
          {"alpha_all", d.alpha_all},
          {"width", d.width},
          {"distinct_paths", d.distinct_paths}};
}

double normalised_width(const FeasibleSpace& space) {
  if (space.dim() == 0) return 0.0;
  // a copy: the LPs change the space's GLPK state
  FeasibleSpace f(space.lower(), space.upper(), space.rows());
  const planner::Weights c = normalised(f, Eigen::VectorXd::Ones(f.dim()));
  const auto hi = f.maximize(c);
  const auto lo = f.minimize(c);
  APLNAV_DEMAND_MSG(hi && lo, "the feasible space of a session is never empty");
  return (c.dot(hi->w) - c.dot(lo->w)) / static_cast<double>(f.dim());
}

double distinct_optimal_paths(const std::vector<planner::Weights>& weights, const Problem& problem,
                              const std::vector<int>& tasks) {
  if (tasks.empty() || weights.empty()) return 0.0;
  double sum = 0.0;
  for (const int t : tasks) {
    std::set<std::vector<int>> paths;
    for (const planner::Weights& w : weights) paths.insert(problem.optimal_path(t, w).edges);
    sum += static_cast<double>(paths.size());
  }
  return sum / static_cast<double>(tasks.size());
}

double distinct_optimal_paths(const FeasibleSpace& space, const Problem& problem, const std::vector<int>& tasks,
                              int samples, std::uint64_t seed) {
  if (tasks.empty() || samples < 1) return 0.0;
  if (space.dim() == 0) return 1.0;
  // vertices minimising seeded random objectives in normalised coordinates
  FeasibleSpace f(space.lower(), space.upper(), space.rows());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<planner::Weights> weights;
  for (int i = 0; i < samples; ++i) {
    Eigen::VectorXd z(f.dim());
    for (int k = 0; k < f.dim(); ++k) z[k] = normal(rng);
    if (const auto v = f.minimize(normalised(f, z))) weights.push_back(v->w);
  }
  APLNAV_DEMAND_MSG(!weights.empty(), "the feasible space of a session is never empty");
  return distinct_optimal_paths(weights, problem, tasks);
}

DiagnosticsProbe::DiagnosticsProbe(const Problem& problem, RegretFn regret, int samples, int jobs)
    : problem_(problem), regret_(std::move(regret)), samples_(samples), jobs_(jobs) {
  base_mean_time_s_ = mean_time(all_optimal_paths(problem_, planner::Weights::Zero(problem_.dim()), jobs_));
}

Diagnostics DiagnosticsProbe::measure(Session& session, const std::vector<int>& evaluated, std::uint64_t seed) const {
  Diagnostics d;
  d.iteration = session.iteration();
  d.alpha_all = session.alpha_all();

  // the specification if the session stopped now, and its paths
  const planner::Weights w_t = session.current_weights();
  const std::vector<PathInfo> paths = all_optimal_paths(problem_, w_t, jobs_);
  d.time_ratio_task = base_mean_time_s_ > 0 ? mean_time(paths) / base_mean_time_s_ : 0.0;
  if (regret_) d.regret = regret_(paths);

  // what is still open: F's width, or the posterior's spread; the distinct paths of a sample of F's
  // vertices, or of evenly spaced posterior samples
  d.width = session.remaining_size();
  if (const Posterior* post = session.posterior()) {
    std::vector<planner::Weights> weights;
    const int n = std::min(samples_, post->size());
    for (int i = 0; i < n; ++i) weights.push_back(post->samples().row(i * post->size() / n).transpose());
    d.distinct_paths = distinct_optimal_paths(weights, problem_, evaluated);
  } else {
    d.distinct_paths = distinct_optimal_paths(session.space(), problem_, evaluated, samples_, seed);
  }
  return d;
}

}  // namespace aplnav::learning
