// The Bayesian learner's posterior over w by resample-move SMC with hit-and-run slice moves (see
// posterior.h).
#include "learning/posterior.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>

#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace {

// Kish effective sample size of the weights exp(delta * l_i).
double kish_ess(const Eigen::VectorXd& l, double delta) {
  const double top = (delta * l.array()).maxCoeff();
  double s = 0.0, s2 = 0.0;
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    const double v = std::exp(delta * l[i] - top);
    s += v;
    s2 += v * v;
  }
  return s2 > 0.0 ? s * s / s2 : 0.0;
}

// Systematic resampling of M indices by the weights exp(delta * l_i), one uniform; ascending.
std::vector<int> systematic(const Eigen::VectorXd& l, double delta, double u) {
  const int m = static_cast<int>(l.size());
  const double top = (delta * l.array()).maxCoeff();
  std::vector<double> cum(static_cast<std::size_t>(m));
  double total = 0.0;
  for (int i = 0; i < m; ++i) {
    total += std::exp(delta * l[i] - top);
    cum[static_cast<std::size_t>(i)] = total;
  }
  std::vector<int> out(static_cast<std::size_t>(m));
  int i = 0;
  for (int j = 0; j < m; ++j) {
    const double target = (u + j) / m * total;
    while (i < m - 1 && cum[static_cast<std::size_t>(i)] <= target) ++i;
    out[static_cast<std::size_t>(j)] = i;
  }
  return out;
}

// Runs body(begin, end) over [0, n) in `jobs` contiguous blocks, the first on the calling thread.
template <typename Body>
void in_blocks(int n, int jobs, const Body& body) {
  jobs = std::max(1, std::min(jobs, n));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(jobs));
  auto run = [&](int worker) {
    try {
      body(n * worker / jobs, n * (worker + 1) / jobs);
    } catch (...) {
      errors[static_cast<std::size_t>(worker)] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int worker = 1; worker < jobs; ++worker) threads.emplace_back(run, worker);
  run(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace

const char* to_string(Prior p) { return p == Prior::kLogUniform ? "loguniform" : "uniform"; }

Prior parse_prior(const std::string& name, const std::string& what) {
  if (name == "loguniform") return Prior::kLogUniform;
  if (name == "uniform") return Prior::kUniform;
  throw InputError(what + " " + name + ": expected loguniform (penalties log-uniform in magnitude, the default) or "
                   "uniform (uniform in the box)");
}

bool same_features(const PathInfo& a, const PathInfo& b) {
  return a.phi == b.phi && std::abs(a.time_s - b.time_s) <= 1e-9 * (1.0 + std::abs(a.time_s) + std::abs(b.time_s));
}

Posterior::Posterior(planner::Weights lower, planner::Weights upper, const PosteriorOptions& options, std::uint64_t seed)
    : lower_(std::move(lower)), upper_(std::move(upper)), options_(options), seed_(seed) {
  // the options and the box
  const PosteriorOptions& o = options_;
  if (!(o.beta > 0.0) || !std::isfinite(o.beta))
    throw InputError("posterior: beta must be a positive number [1/s], not " + std::to_string(o.beta));
  if (o.samples < 2) throw InputError("posterior: at least 2 samples are needed, not " + std::to_string(o.samples));
  if (o.moves < 1) throw InputError("posterior: at least 1 move per sample is needed, not " + std::to_string(o.moves));
  if (!(o.penalty_scale_s > 0.0) || !std::isfinite(o.penalty_scale_s))
    throw InputError("posterior: the log-uniform prior's scale must be positive [s], not " + std::to_string(o.penalty_scale_s));
  if (!(o.ess_target > 0.0 && o.ess_target <= 1.0))
    throw InputError("posterior: the tempering ESS target must lie in (0, 1], not " + std::to_string(o.ess_target));
  if (o.max_stages < 1) throw InputError("posterior: at least 1 tempering stage is needed");
  if (lower_.size() != upper_.size())
    throw InputError("posterior: " + std::to_string(lower_.size()) + " lower bounds but " + std::to_string(upper_.size()) +
                     " upper bounds; give one of each per constraint");
  const int d = dim();
  log_dim_.assign(static_cast<std::size_t>(d), false);
  log_range_ = Eigen::VectorXd::Zero(d);
  for (int k = 0; k < d; ++k) {
    if (!std::isfinite(lower_[k]) || !std::isfinite(upper_[k]) || lower_[k] > upper_[k])
      throw InputError("posterior: constraint " + std::to_string(k) + " has bounds [" + std::to_string(lower_[k]) + ", " +
                       std::to_string(upper_[k]) + "]; bounds must be finite with lower <= upper");
    if (upper_[k] == lower_[k]) continue;
    free_.push_back(k);
    if (o.prior == Prior::kLogUniform && lower_[k] >= 0.0) {
      log_dim_[static_cast<std::size_t>(k)] = true;
      log_range_[k] = std::log1p((upper_[k] - lower_[k]) / o.penalty_scale_s);
    }
  }

  // M independent draws from the prior: uniform in z
  const int m = o.samples;
  const int n = static_cast<int>(free_.size());
  z_.resize(m, n);
  std::mt19937_64 rng(derive_seed(seed_, 0));
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) z_(i, j) = uniform01(rng);
  }
  refresh_samples();
}

double Posterior::weight_of(int k, double z) const {
  const double range = upper_[k] - lower_[k];
  if (log_dim_[static_cast<std::size_t>(k)]) {
    // z = 1 must give u exactly, whatever expm1 rounds to
    if (z >= 1.0) return upper_[k];
    return std::min(upper_[k], lower_[k] + options_.penalty_scale_s * std::expm1(z * log_range_[k]));
  }
  if (z >= 1.0) return upper_[k];
  return lower_[k] + z * range;
}

planner::Weights Posterior::to_weights(const Eigen::VectorXd& z) const {
  APLNAV_DEMAND(z.size() == static_cast<Eigen::Index>(free_.size()));
  planner::Weights w = lower_;
  for (std::size_t j = 0; j < free_.size(); ++j) w[free_[j]] = weight_of(free_[j], z[static_cast<Eigen::Index>(j)]);
  return w;
}

Eigen::VectorXd Posterior::to_unit(const planner::Weights& w) const {
  APLNAV_DEMAND(w.size() == dim());
  Eigen::VectorXd z(static_cast<Eigen::Index>(free_.size()));
  for (std::size_t j = 0; j < free_.size(); ++j) {
    const int k = free_[j];
    const double x = std::min(upper_[k], std::max(lower_[k], w[k]));
    z[static_cast<Eigen::Index>(j)] = log_dim_[static_cast<std::size_t>(k)]
                                          ? std::log1p((x - lower_[k]) / options_.penalty_scale_s) / log_range_[k]
                                          : (x - lower_[k]) / (upper_[k] - lower_[k]);
  }
  return z;
}

double Posterior::term_loglik(const Term& t, const planner::Weights& w) const {
  double aw = 0.0;
  for (std::size_t j = 0; j < t.dims.size(); ++j) aw += t.coef[j] * w[t.dims[j]];
  return log_sigmoid(options_.beta * (t.b - aw));
}

double Posterior::log_likelihood(const planner::Weights& w) const {
  APLNAV_DEMAND(w.size() == dim());
  double sum = 0.0;
  for (const Term& t : terms_) sum += term_loglik(t, w);
  return sum;
}

void Posterior::refresh_samples() {
  const int m = options_.samples;
  w_.resize(m, dim());
  loglik_.resize(m);
  for (int i = 0; i < m; ++i) {
    const planner::Weights w = to_weights(z_.row(i).transpose());
    w_.row(i) = w.transpose();
    loglik_[i] = log_likelihood(w);
  }
}

PosteriorUpdate Posterior::add(const HalfSpace& h, int jobs) {
  APLNAV_DEMAND_MSG(h.a.size() == dim(), "posterior: half-space of the wrong size");
  APLNAV_DEMAND_MSG(h.a.allFinite() && std::isfinite(h.b), "posterior: non-finite half-space");
  const int m = options_.samples;
  const std::uint64_t update_seed = derive_seed(seed_, 1 + static_cast<std::uint64_t>(updates_++));
  answers_.push_back(h);

  // the answer as a term over the sampled weights; the fixed ones move into b
  Term term;
  term.b = h.b;
  std::vector<int> free_pos(static_cast<std::size_t>(dim()), -1);
  for (std::size_t j = 0; j < free_.size(); ++j) free_pos[static_cast<std::size_t>(free_[j])] = static_cast<int>(j);
  for (int k = 0; k < dim(); ++k) {
    if (h.a[k] == 0.0) continue;
    if (free_pos[static_cast<std::size_t>(k)] < 0) {
      term.b -= h.a[k] * lower_[k];
    } else {
      term.dims.push_back(k);
      term.coef.push_back(h.a[k]);
    }
  }
  terms_.push_back(term);

  PosteriorUpdate out;
  out.ess = out.ess_min = m;
  out.unique = m;
  // a factor that no sampled weight changes tells nothing (it only shifts every log-likelihood alike)
  if (term.dims.empty()) {
    loglik_.array() += log_sigmoid(options_.beta * term.b);
    return out;
  }

  // the weights the answers couple (positions in z), and each term over them
  std::vector<int> coupled;
  for (const Term& t : terms_) {
    for (const int k : t.dims) coupled.push_back(free_pos[static_cast<std::size_t>(k)]);
  }
  std::sort(coupled.begin(), coupled.end());
  coupled.erase(std::unique(coupled.begin(), coupled.end()), coupled.end());
  std::vector<int> at(free_.size(), -1);  // position in `coupled`
  for (std::size_t j = 0; j < coupled.size(); ++j) at[static_cast<std::size_t>(coupled[j])] = static_cast<int>(j);
  struct Local {
    std::vector<int> pos;
    std::vector<double> coef;
    double b;
  };
  std::vector<Local> local;
  for (const Term& t : terms_) {
    Local l{{}, t.coef, t.b};
    for (const int k : t.dims) l.pos.push_back(at[static_cast<std::size_t>(free_pos[static_cast<std::size_t>(k)])]);
    local.push_back(std::move(l));
  }
  const int nc = static_cast<int>(coupled.size());
  std::vector<int> coupled_dim(static_cast<std::size_t>(nc));
  for (int j = 0; j < nc; ++j) coupled_dim[static_cast<std::size_t>(j)] = free_[static_cast<std::size_t>(coupled[static_cast<std::size_t>(j)])];
  const double beta = options_.beta;

  // log-likelihood of the old answers and of the new one at a point y of the coupled weights
  auto split_loglik = [&](const Eigen::VectorXd& y, double& old_l, double& new_l) {
    Eigen::VectorXd w(nc);
    for (int j = 0; j < nc; ++j) w[j] = weight_of(coupled_dim[static_cast<std::size_t>(j)], y[j]);
    old_l = 0.0;
    for (std::size_t t = 0; t + 1 < local.size(); ++t) {
      double aw = 0.0;
      for (std::size_t j = 0; j < local[t].pos.size(); ++j) aw += local[t].coef[j] * w[local[t].pos[j]];
      old_l += log_sigmoid(beta * (local[t].b - aw));
    }
    const Local& last = local.back();
    double aw = 0.0;
    for (std::size_t j = 0; j < last.pos.size(); ++j) aw += last.coef[j] * w[last.pos[j]];
    new_l = log_sigmoid(beta * (last.b - aw));
  };
  auto coupled_of = [&](int i) {
    Eigen::VectorXd y(nc);
    for (int j = 0; j < nc; ++j) y[j] = z_(i, coupled[static_cast<std::size_t>(j)]);
    return y;
  };

  // the new factor at every sample
  Eigen::VectorXd new_l(m);
  for (int i = 0; i < m; ++i) {
    double o = 0.0;
    split_loglik(coupled_of(i), o, new_l[i]);
  }

  // tempering stages until the new factor is taken in whole
  const HitAndRun sampler(nc);
  const double target = options_.ess_target * m;
  double gamma = 0.0;
  for (int stage = 0; gamma < 1.0; ++stage) {
    // the largest step that keeps the ESS at the target (all of it in the last stage allowed)
    double step = 1.0 - gamma;
    double ess = kish_ess(new_l, step);
    if (ess < target && stage + 1 < options_.max_stages) {
      double lo = 0.0, hi = step;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (kish_ess(new_l, mid) >= target) lo = mid;
        else hi = mid;
      }
      step = lo > 0.0 ? lo : hi;
      ess = kish_ess(new_l, step);
    }
    if (stage == 0) out.ess = ess;
    out.ess_min = std::min(out.ess_min, ess);
    ++out.stages;
    gamma = stage + 1 < options_.max_stages && gamma + step < 1.0 ? gamma + step : 1.0;

    // resample
    const std::uint64_t stage_seed = derive_seed(update_seed, static_cast<std::uint64_t>(stage));
    std::mt19937_64 pick(derive_seed(stage_seed, 0));
    const std::vector<int> parents = systematic(new_l, step, uniform01(pick));
    {
      std::vector<int> distinct = parents;  // ascending already
      out.unique = static_cast<int>(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
    }
    Eigen::MatrixXd next(m, z_.cols());
    Eigen::VectorXd next_l(m);
    for (int i = 0; i < m; ++i) {
      next.row(i) = z_.row(parents[static_cast<std::size_t>(i)]);
      next_l[i] = new_l[parents[static_cast<std::size_t>(i)]];
    }
    z_ = std::move(next);
    new_l = std::move(next_l);

    // move every sample: uncoupled weights from the prior, coupled ones by hit-and-run
    const double g = gamma;
    std::vector<SamplerStats> stats(static_cast<std::size_t>(m));
    in_blocks(m, jobs, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) {
        std::mt19937_64 rng(derive_seed(stage_seed, 1 + static_cast<std::uint64_t>(i)));
        for (Eigen::Index j = 0; j < z_.cols(); ++j) {
          if (at[static_cast<std::size_t>(j)] < 0) z_(i, j) = uniform01(rng);
        }
        Eigen::VectorXd y = coupled_of(i);
        auto log_density = [&](const Eigen::VectorXd& x) {
          double o = 0.0, n = 0.0;
          split_loglik(x, o, n);
          return o + g * n;
        };
        double f = log_density(y);
        for (int s = 0; s < options_.moves; ++s) sampler.step(y, f, log_density, rng, &stats[static_cast<std::size_t>(i)]);
        for (int j = 0; j < nc; ++j) z_(i, coupled[static_cast<std::size_t>(j)]) = y[j];
        double o = 0.0;
        split_loglik(y, o, new_l[i]);
      }
    });
    for (const SamplerStats& s : stats) {
      out.sampler.steps += s.steps;
      out.sampler.evaluations += s.evaluations;
      out.sampler.stuck += s.stuck;
    }
  }
  refresh_samples();
  return out;
}

int Posterior::best_sample() const {
  int best = 0;
  for (int i = 1; i < size(); ++i) {
    if (loglik_[i] > loglik_[best]) best = i;
  }
  return best;
}

Eigen::VectorXd Posterior::mean() const { return w_.colwise().mean().transpose(); }

Eigen::VectorXd Posterior::sd() const {
  const Eigen::RowVectorXd mu = w_.colwise().mean();
  const Eigen::MatrixXd c = w_.rowwise() - mu;
  return (c.array().square().colwise().sum() / (size() - 1)).sqrt().transpose();
}

double Posterior::spread() const {
  if (free_.empty()) return 0.0;
  const Eigen::RowVectorXd mu = z_.colwise().mean();
  const Eigen::MatrixXd c = z_.rowwise() - mu;
  const Eigen::RowVectorXd sd = (c.array().square().colwise().sum() / (size() - 1)).sqrt();
  return sd.mean() * std::sqrt(12.0);
}

QueryPrediction Posterior::predict(const PathInfo& best, const PathInfo& alternative) const {
  APLNAV_DEMAND(static_cast<int>(best.phi.size()) == dim() && static_cast<int>(alternative.phi.size()) == dim());
  QueryPrediction q;
  q.exact_tie = same_features(best, alternative);

  // x_s = beta (C_s(best) - C_s(alternative)), so that P(alternative | w_s) = sigma(x_s)
  Eigen::VectorXd x = Eigen::VectorXd::Constant(size(), best.time_s - alternative.time_s);
  for (int k = 0; k < dim(); ++k) {
    const int diff = best.phi[static_cast<std::size_t>(k)] - alternative.phi[static_cast<std::size_t>(k)];
    if (diff != 0) x += diff * w_.col(k);
  }
  x *= options_.beta;

  // the mean answer probabilities, the mean entropy of the answer given w, the largest departure from 1/2
  double p_sum = 0.0, q_sum = 0.0, h_sum = 0.0, dev = 0.0;
  for (int s = 0; s < size(); ++s) {
    const double lp = log_sigmoid(x[s]), lq = log_sigmoid(-x[s]);
    const double p = std::exp(lp), r = std::exp(lq);
    p_sum += p;
    q_sum += r;
    h_sum -= p * lp + r * lq;
    dev = std::max(dev, std::abs(p - 0.5));
  }
  const double p_bar = p_sum / size(), q_bar = q_sum / size();
  const double h_bar = (p_bar > 0.0 ? -p_bar * std::log(p_bar) : 0.0) + (q_bar > 0.0 ? -q_bar * std::log(q_bar) : 0.0);
  q.p_alternative = p_bar;
  q.volume = std::min(p_bar, q_bar);
  q.info_gain_bits = std::max(0.0, (h_bar - h_sum / size()) / std::log(2.0));
  q.near_tie = dev < kNearTie;
  return q;
}

}  // namespace aplnav::learning
