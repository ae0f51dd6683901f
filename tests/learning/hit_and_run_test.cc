// Tests of the hit-and-run slice sampler (learning/hit_and_run.h): on regions and densities whose
// moments are known exactly, N independent chains (each burnt in, its last state kept) give N
// independent draws, so every tolerance below is a number of standard errors for N draws.
#include "learning/hit_and_run.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/random.h"

using aplnav::learning::HalfSpace;
using aplnav::learning::HitAndRun;
using aplnav::learning::SamplerStats;
using aplnav::learning::derive_seed;

namespace {

constexpr int kChains = 4000;
constexpr int kBurnIn = 60;
// Standard errors allowed: with the checks of one test case (at most ~30), the chance that a correct
// sampler fails one is below 30 * P(|Z| > 4.5) = 2e-4.
constexpr double kZ = 4.5;

// The last state of each of kChains chains of kBurnIn steps from `start`, chain i seeded derive_seed(seed, i).
template <typename LogDensity>
std::vector<Eigen::VectorXd> draws(const HitAndRun& sampler, const Eigen::VectorXd& start, const LogDensity& f,
                                   std::uint64_t seed, SamplerStats* stats = nullptr) {
  std::vector<Eigen::VectorXd> out;
  for (int c = 0; c < kChains; ++c) {
    std::mt19937_64 rng(derive_seed(seed, static_cast<std::uint64_t>(c)));
    Eigen::VectorXd y = start;
    double lf = f(y);
    for (int s = 0; s < kBurnIn; ++s) sampler.step(y, lf, f, rng, stats);
    out.push_back(y);
  }
  return out;
}

double mean_of(const std::vector<Eigen::VectorXd>& v, int k) {
  double s = 0.0;
  for (const auto& x : v) s += x[k];
  return s / static_cast<double>(v.size());
}

// Sample covariance of coordinates i and j, and the standard error of it (from the sample itself).
std::pair<double, double> cov_of(const std::vector<Eigen::VectorXd>& v, int i, int j) {
  const double mi = mean_of(v, i), mj = mean_of(v, j);
  const double n = static_cast<double>(v.size());
  double s = 0.0, s2 = 0.0;
  for (const auto& x : v) {
    const double p = (x[i] - mi) * (x[j] - mj);
    s += p;
    s2 += p * p;
  }
  const double c = s / (n - 1.0);
  const double var_p = s2 / n - (s / n) * (s / n);
  return {c, std::sqrt(var_p / n)};
}

// Central moments of Beta(1, b) from its raw moments E X^n = prod_{r<n} (1 + r) / (1 + b + r).
struct Moments {
  double mean, var, m4;
};
Moments beta1(double b) {
  double raw[5] = {1, 0, 0, 0, 0};
  for (int n = 1; n <= 4; ++n) raw[n] = raw[n - 1] * n / (b + n);
  const double mu = raw[1];
  const double var = raw[2] - mu * mu;
  const double m4 = raw[4] - 4 * mu * raw[3] + 6 * mu * mu * raw[2] - 3 * mu * mu * mu * mu;
  return {mu, var, m4};
}

}  // namespace

TEST_CASE("hit-and-run: uniform on a box, the sample means, variances and covariances are the exact ones") {
  const int n = 5;
  const HitAndRun sampler(n);
  const auto flat = [](const Eigen::VectorXd&) { return 0.0; };
  SamplerStats stats;
  const auto v = draws(sampler, Eigen::VectorXd::Constant(n, 0.02), flat, 1, &stats);
  const double N = kChains;
  // uniform on [0, 1]: mean 1/2, variance 1/12, central 4th moment 1/80
  for (int k = 0; k < n; ++k) {
    INFO("coordinate " << k);
    for (const auto& x : v) {
      REQUIRE(x[k] >= 0.0);
      REQUIRE(x[k] <= 1.0);
    }
    CHECK(std::abs(mean_of(v, k) - 0.5) <= kZ * std::sqrt(1.0 / 12.0 / N));
    const auto [var, var_se] = cov_of(v, k, k);
    CHECK(std::abs(var - 1.0 / 12.0) <= kZ * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / N));
    for (int j = 0; j < k; ++j) {
      const auto [c, se] = cov_of(v, k, j);
      CHECK(std::abs(c) <= kZ * se);
    }
  }
  // the flat density never makes a step shrink for long, and no step gives up
  CHECK(stats.stuck == 0);
  CHECK(stats.evaluations == stats.steps);
}

TEST_CASE("hit-and-run: uniform on a simplex cut by a hard row, the moments are the Dirichlet(1, ..., 1) ones") {
  const int n = 4;
  // {y >= 0, sum y <= 1}: each coordinate is Beta(1, n), two coordinates covary by -1 / ((n+1)^2 (n+2))
  const HitAndRun sampler(n, {HalfSpace{Eigen::VectorXd::Ones(n), 1.0}});
  const auto flat = [](const Eigen::VectorXd&) { return 0.0; };
  const auto v = draws(sampler, Eigen::VectorXd::Constant(n, 0.01), flat, 2);
  const double N = kChains;
  const Moments m = beta1(n);
  const double cov = -1.0 / ((n + 1.0) * (n + 1.0) * (n + 2.0));
  for (int k = 0; k < n; ++k) {
    INFO("coordinate " << k);
    CHECK(std::abs(mean_of(v, k) - m.mean) <= kZ * std::sqrt(m.var / N));
    const auto [var, var_se] = cov_of(v, k, k);
    CHECK(std::abs(var - m.var) <= kZ * std::sqrt((m.m4 - m.var * m.var) / N));
    for (int j = 0; j < k; ++j) {
      const auto [c, se] = cov_of(v, k, j);
      CHECK(std::abs(c - cov) <= kZ * se);
    }
  }
  for (const auto& x : v) REQUIRE(x.sum() <= 1.0 + 1e-12);
}

TEST_CASE("hit-and-run: a narrow diagonal ridge is sampled with the moments integrated on a grid") {
  // density exp(-(y1 - y2)^2 / (2 s^2)) on the unit square, s = 0.05: the shape a few answers give
  const double s = 0.05;
  const auto ridge = [s](const Eigen::VectorXd& y) { return -0.5 * (y[0] - y[1]) * (y[0] - y[1]) / (s * s); };
  const HitAndRun sampler(2);
  const auto v = draws(sampler, Eigen::Vector2d(0.9, 0.1), ridge, 3);

  // the exact moments of d = y1 - y2 and of y1, by the midpoint rule on 1000 x 1000 cells
  const int g = 1000;
  double z = 0, e_d2 = 0, e_y1 = 0, e_y1sq = 0, e_d4 = 0;
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const double y1 = (i + 0.5) / g, y2 = (j + 0.5) / g, d = y1 - y2;
      const double p = std::exp(-0.5 * d * d / (s * s));
      z += p;
      e_d2 += p * d * d;
      e_d4 += p * d * d * d * d;
      e_y1 += p * y1;
      e_y1sq += p * y1 * y1;
    }
  }
  e_d2 /= z;
  e_d4 /= z;
  e_y1 /= z;
  const double var_y1 = e_y1sq / z - e_y1 * e_y1;
  double d2 = 0;
  for (const auto& x : v) d2 += (x[0] - x[1]) * (x[0] - x[1]);
  d2 /= kChains;
  CHECK(std::abs(d2 - e_d2) <= kZ * std::sqrt((e_d4 - e_d2 * e_d2) / kChains));
  CHECK(std::abs(mean_of(v, 0) - e_y1) <= kZ * std::sqrt(var_y1 / kChains));
}

TEST_CASE("hit-and-run: a truncated exponential in one dimension has its exact mean") {
  const double rate = 6.0;
  const auto f = [rate](const Eigen::VectorXd& y) { return -rate * y[0]; };
  const auto v = draws(HitAndRun(1), Eigen::VectorXd::Constant(1, 1.0), f, 4);
  // mean and variance of the exponential truncated to [0, 1]
  const double e = std::exp(-rate);
  const double mean = 1.0 / rate - e / (1.0 - e);
  const double second = (2.0 / (rate * rate) - e * (1.0 + 2.0 / rate + 2.0 / (rate * rate))) / (1.0 - e);
  CHECK(std::abs(mean_of(v, 0) - mean) <= kZ * std::sqrt((second - mean * mean) / kChains));
}

TEST_CASE("hit-and-run: a seed gives the same chain, another seed another one") {
  const HitAndRun sampler(3, {HalfSpace{Eigen::Vector3d(1, 1, 1), 1.5}});
  const auto f = [](const Eigen::VectorXd& y) { return -3.0 * y.squaredNorm(); };
  auto chain = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Eigen::VectorXd y = Eigen::Vector3d(0.2, 0.2, 0.2);
    double lf = f(y);
    std::vector<Eigen::VectorXd> out;
    for (int s = 0; s < 50; ++s) {
      sampler.step(y, lf, f, rng);
      out.push_back(y);
      CHECK(lf == f(y));
    }
    return out;
  };
  const auto a = chain(7), b = chain(7), c = chain(8);
  CHECK(a == b);
  CHECK(a != c);
}
