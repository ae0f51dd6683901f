// Hit-and-run with slice sampling along the line: a Markov chain on the unit cube [0, 1]^n, optionally
// cut by hard half-spaces g . y <= h, whose stationary density is proportional to exp(log_f(y)) for any
// log-density the caller gives (the Bayesian learner's posterior, learning/posterior.h; a uniform
// density on a box or a simplex in the tests).
//
// One step from y: a direction d uniform on the unit sphere; the chord {y + t d} of the region through
// y, [t_lo, t_hi] (exact, from the cube's faces and the hard rows); a slice level
// log_f(y) - Exp(1); then Neal's (2003) shrinkage: t uniform in [L, R], accepted if log_f(y + t d) is
// above the level, else [L, R] shrunk to the side of 0 that t was not on. The whole chord is the
// initial interval, so no stepping out is needed and every step moves (unless the slice is so narrow
// that kMaxShrinks halvings cannot find it; then y stays, which keeps the chain valid, and the step
// counts as stuck). Smith (1984) for hit-and-run, Neal (2003) "Slice sampling" for the line.
//
// Draws come from the caller's std::mt19937_64 through learning/random.h, so a seed gives the same
// chain on every platform.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "learning/feasible_space.h"
#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {

// Counters of a sampler's work.
struct SamplerStats {
  std::int64_t steps = 0;
  std::int64_t evaluations = 0;  // log-density evaluations
  std::int64_t stuck = 0;        // steps that gave up shrinking and stayed
};

class HitAndRun {
 public:
  // Shrinkage halvings before a step gives up (the interval is then ~1e-30 of the chord).
  static constexpr int kMaxShrinks = 100;

  // The region: [0, 1]^n intersected with `hard` (each row g . y <= h in the sampler's coordinates).
  // @throws InternalError if a row has the wrong size.
  explicit HitAndRun(int n, std::vector<HalfSpace> hard = {}) : n_(n), hard_(std::move(hard)) {
    for (const HalfSpace& h : hard_) APLNAV_DEMAND_MSG(h.a.size() == n_, "hit-and-run: a hard row of the wrong size");
  }

  int dim() const { return n_; }

  // One step from y (in the region), in place; log_f holds log_density(y) on entry and on return.
  // `log_density` maps a point of the region to its log-density (-infinity allowed off the support).
  template <typename LogDensity>
  void step(Eigen::VectorXd& y, double& log_f, const LogDensity& log_density, std::mt19937_64& rng,
            SamplerStats* stats = nullptr) const {
    if (stats) ++stats->steps;
    if (n_ == 0) return;

    // a direction uniform on the sphere
    Eigen::VectorXd d(n_);
    double norm2 = 0.0;
    while (norm2 == 0.0) {
      for (int i = 0; i < n_; ++i) d[i] = standard_normal(rng);
      norm2 = d.squaredNorm();
    }
    d /= std::sqrt(norm2);

    // the chord through y: the cube's faces, then the hard rows
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n_; ++i) {
      if (d[i] > 0.0) {
        lo = std::max(lo, -y[i] / d[i]);
        hi = std::min(hi, (1.0 - y[i]) / d[i]);
      } else if (d[i] < 0.0) {
        lo = std::max(lo, (1.0 - y[i]) / d[i]);
        hi = std::min(hi, -y[i] / d[i]);
      }
    }
    for (const HalfSpace& h : hard_) {
      const double gd = h.a.dot(d);
      const double slack = std::max(0.0, h.b - h.a.dot(y));
      if (gd > 0.0) hi = std::min(hi, slack / gd);
      else if (gd < 0.0) lo = std::max(lo, slack / gd);
    }
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
    if (!(hi > lo)) return;

    // the slice level, then shrink [lo, hi] towards 0 until a point above it is drawn
    const double level = log_f - (-std::log(1.0 - uniform01(rng)));
    Eigen::VectorXd x(n_);
    for (int shrink = 0; shrink < kMaxShrinks; ++shrink) {
      const double t = uniform_real(rng, lo, hi);
      x = y + t * d;
      // rounding may put a coordinate a hair outside the cube
      for (int i = 0; i < n_; ++i) x[i] = std::min(1.0, std::max(0.0, x[i]));
      const double fx = log_density(x);
      if (stats) ++stats->evaluations;
      if (fx > level) {
        y = x;
        log_f = fx;
        return;
      }
      if (t < 0.0) lo = t;
      else hi = t;
    }
    if (stats) ++stats->stuck;
  }

 private:
  int n_;
  std::vector<HalfSpace> hard_;
};

}  // namespace aplnav::learning
