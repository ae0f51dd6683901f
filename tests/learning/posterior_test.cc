// Tests of the Bayesian learner's posterior (learning/posterior.h): the prior's marginals, a 2-D
// posterior against one computed on a grid, the predictions the policies score by, determinism and
// answers that contradict each other.
#include "learning/posterior.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "worlds/errors.h"

using namespace aplnav::learning;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

PathInfo path(std::vector<int> phi, double time_s, int id) {
  PathInfo p;
  p.phi = std::move(phi);
  p.time_s = time_s;
  p.edges = {id};
  p.hash = hash_edges(p.edges);
  return p;
}

// Kolmogorov-Smirnov distance between the sample `x` and a CDF.
template <typename Cdf>
double ks(std::vector<double> x, const Cdf& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, std::abs(f - i / n), std::abs((i + 1) / n - f)});
  }
  return d;
}

// The 0.1% critical value of the one-sample KS statistic for n draws (asymptotic, 1.949 / sqrt(n)).
double ks_critical(double n) { return 1.949 / std::sqrt(n); }

// The posterior of the 2-D problem below on a g x g grid of cells in normalised coordinates z (the
// sampler's, where the prior is uniform), computed here independently of learning/posterior.cc from
// the map z -> w that posterior.h documents: penalty w_0 in [0, 50], reward w_1 in [-1, 0].
struct Grid {
  int g;
  std::vector<double> p;  // cell probabilities, row-major: index i * g + j for z0 cell i, z1 cell j
};

double w0_of(double z, Prior prior, double s0) {
  return prior == Prior::kLogUniform ? s0 * std::expm1(z * std::log1p(50.0 / s0)) : 50.0 * z;
}

Grid grid_posterior(const std::vector<HalfSpace>& answers, double beta, Prior prior, double s0, int g) {
  Grid grid{g, std::vector<double>(static_cast<std::size_t>(g * g))};
  double total = 0.0;
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const Eigen::Vector2d w(w0_of((i + 0.5) / g, prior, s0), -1.0 + (j + 0.5) / g);
      double l = 0.0;
      for (const HalfSpace& h : answers) l += log_sigmoid(beta * (h.b - h.a.dot(w)));
      grid.p[static_cast<std::size_t>(i * g + j)] = std::exp(l);
      total += std::exp(l);
    }
  }
  for (double& v : grid.p) v /= total;
  return grid;
}

// The grid's probabilities summed into b x b bins.
std::vector<double> binned(const Grid& grid, int b) {
  std::vector<double> out(static_cast<std::size_t>(b * b), 0.0);
  for (int i = 0; i < grid.g; ++i) {
    for (int j = 0; j < grid.g; ++j) out[static_cast<std::size_t>((i * b / grid.g) * b + j * b / grid.g)] += grid.p[static_cast<std::size_t>(i * grid.g + j)];
  }
  return out;
}

// Three answers on a penalty (w_0) and a reward (w_1), in the form eq. 2 gives them.
std::vector<HalfSpace> three_answers() {
  return {
      // took a path with 2 more penalty edges and 3 more road edges that saved 4 s: 2 w0 + 3 w1 <= 4
      HalfSpace{vec({2, 3}), 4.0},
      // kept the current path over one that broke the rule once to save 3 s: w0 >= 3
      HalfSpace{vec({-1, 0}), -3.0},
      // took a path 2 s longer with 4 more road edges: 4 w1 <= -2
      HalfSpace{vec({0, 4}), -2.0},
  };
}

}  // namespace

TEST_CASE("posterior: before any answer the samples are the prior: log-uniform penalties, uniform rewards") {
  const Eigen::VectorXd lower = vec({0.0, -0.8, 0.0, 5.0}), upper = vec({2e5, 0.0, 30.0, 5.0});
  for (const Prior prior : {Prior::kLogUniform, Prior::kUniform}) {
    INFO("prior " << to_string(prior));
    PosteriorOptions o;
    o.samples = 4000;
    o.prior = prior;
    const Posterior post(lower, upper, o, 3);
    REQUIRE(post.free_dims() == std::vector<int>{0, 1, 2});  // the fixed weight is not sampled
    const double s0 = o.penalty_scale_s;
    for (const int k : {0, 2}) {
      std::vector<double> x;
      for (int i = 0; i < post.size(); ++i) x.push_back(post.samples()(i, k));
      const double u = upper[k];
      const double d = prior == Prior::kLogUniform ? ks(x, [&](double w) { return std::log1p(w / s0) / std::log1p(u / s0); })
                                                   : ks(x, [&](double w) { return w / u; });
      CHECK(d < ks_critical(post.size()));
    }
    std::vector<double> r;
    for (int i = 0; i < post.size(); ++i) r.push_back(post.samples()(i, 1));
    CHECK(ks(r, [](double w) { return (w + 0.8) / 0.8; }) < ks_critical(post.size()));
    for (int i = 0; i < post.size(); ++i) CHECK(post.samples()(i, 3) == 5.0);
    // the prior's spread is 1 within its sampling error
    CHECK(post.spread() == Approx(1.0).margin(0.05));
  }
  // with s0 = 0.01 s, a penalty bounded by 2e5 s lies below 100 s with prior probability ~0.55
  CHECK(std::log1p(100 / 0.01) / std::log1p(2e5 / 0.01) == Approx(0.547).margin(0.01));
}

TEST_CASE("posterior: z and w map onto each other, corners onto the bounds") {
  PosteriorOptions o;
  const Posterior post(vec({0.0, -0.5, 2.0}), vec({1e5, 0.0, 9.0}), o, 1);
  for (const double z : {0.0, 0.1, 0.5, 0.93, 1.0}) {
    const Eigen::VectorXd w = post.to_weights(Eigen::Vector3d(z, z, z));
    CHECK(post.to_unit(w).isApprox(Eigen::Vector3d(z, z, z), 1e-12));
  }
  CHECK(post.to_weights(Eigen::Vector3d(0, 0, 0)) == vec({0.0, -0.5, 2.0}));
  CHECK(post.to_weights(Eigen::Vector3d(1, 1, 1)) == vec({1e5, 0.0, 9.0}));
}

TEST_CASE("posterior: on a 2-D problem with three answers the samples match the posterior computed on a grid") {
  const std::vector<HalfSpace> answers = three_answers();
  for (const Prior prior : {Prior::kLogUniform, Prior::kUniform}) {
    for (const double beta : {0.5, 2.0}) {
      INFO("prior " << to_string(prior) << ", beta " << beta);
      PosteriorOptions o;
      o.samples = 4000;
      o.prior = prior;
      o.beta = beta;
      Posterior post(vec({0.0, -1.0}), vec({50.0, 0.0}), o, 11);
      for (const HalfSpace& h : answers) post.add(h);
      const double m = post.size();

      // the samples in the grid's normalised coordinates, binned 10 x 10
      const int b = 10;
      const Grid grid = grid_posterior(answers, beta, prior, o.penalty_scale_s, 400);
      const std::vector<double> p = binned(grid, b);
      std::vector<double> q(p.size(), 0.0);
      std::vector<double> z0, z1;
      for (int i = 0; i < post.size(); ++i) {
        const Eigen::VectorXd z = post.to_unit(post.sample(i));
        z0.push_back(z[0]);
        z1.push_back(z[1]);
        const int bi = std::min(b - 1, static_cast<int>(z[0] * b)), bj = std::min(b - 1, static_cast<int>(z[1] * b));
        q[static_cast<std::size_t>(bi * b + bj)] += 1.0 / m;
      }

      // total variation distance against what M_eff = M/2 independent draws would give: the tempering
      // keeps every stage's ESS >= M/2, so the samples count as at least M/2 independent ones. The expected
      // TV of n draws is sum_k sqrt(2 p_k (1 - p_k) / (pi n)) / 2; over 100 bins its standard deviation is
      // below 10% of that, so 1.5 times it is more than 5 standard deviations above it
      double tv = 0.0, expected = 0.0;
      for (std::size_t k = 0; k < p.size(); ++k) {
        tv += 0.5 * std::abs(q[k] - p[k]);
        expected += 0.5 * std::sqrt(2.0 * p[k] * (1.0 - p[k]) / (M_PI * m / 2.0));
      }
      INFO("TV " << tv << ", expected for M/2 independent draws " << expected);
      CHECK(tv <= 1.5 * expected);

      // the marginals by Kolmogorov-Smirnov against the grid's (0.1% level, M/2 draws)
      std::vector<double> cdf0(static_cast<std::size_t>(grid.g + 1), 0.0), cdf1(static_cast<std::size_t>(grid.g + 1), 0.0);
      for (int i = 0; i < grid.g; ++i) {
        for (int j = 0; j < grid.g; ++j) {
          cdf0[static_cast<std::size_t>(i + 1)] += grid.p[static_cast<std::size_t>(i * grid.g + j)];
          cdf1[static_cast<std::size_t>(j + 1)] += grid.p[static_cast<std::size_t>(i * grid.g + j)];
        }
      }
      for (int i = 0; i < grid.g; ++i) {
        cdf0[static_cast<std::size_t>(i + 1)] += cdf0[static_cast<std::size_t>(i)];
        cdf1[static_cast<std::size_t>(i + 1)] += cdf1[static_cast<std::size_t>(i)];
      }
      auto interp = [&](const std::vector<double>& c) {
        return [&c, g = grid.g](double z) {
          const double x = std::min(1.0, std::max(0.0, z)) * g;
          const int i = std::min(g - 1, static_cast<int>(x));
          return c[static_cast<std::size_t>(i)] + (x - i) * (c[static_cast<std::size_t>(i + 1)] - c[static_cast<std::size_t>(i)]);
        };
      };
      CHECK(ks(z0, interp(cdf0)) < ks_critical(m / 2.0));
      CHECK(ks(z1, interp(cdf1)) < ks_critical(m / 2.0));

      // the check has power: the posterior under the other prior (a wrong map z -> w) is further away
      const Prior other = prior == Prior::kLogUniform ? Prior::kUniform : Prior::kLogUniform;
      const Grid wrong = grid_posterior(answers, beta, other, o.penalty_scale_s, 400);
      const std::vector<double> p_wrong = binned(wrong, b);
      double tv_wrong = 0.0;
      for (std::size_t k = 0; k < p.size(); ++k) tv_wrong += 0.5 * std::abs(p_wrong[k] - p[k]);
      INFO("TV to the other prior's posterior " << tv_wrong);
      CHECK(tv_wrong > 3.0 * 1.5 * expected);
    }
  }
}

TEST_CASE("posterior: the samples depend on the seed and the answers only, not on the threads") {
  PosteriorOptions o;
  o.samples = 300;
  auto run = [&](std::uint64_t seed, int jobs) {
    Posterior post(vec({0.0, -1.0, 0.0}), vec({50.0, 0.0, 400.0}), o, seed);
    for (const HalfSpace& h : three_answers()) post.add(HalfSpace{vec({h.a[0], h.a[1], 1.0}), h.b}, jobs);
    return post.samples();
  };
  const Eigen::MatrixXd a = run(5, 1);
  CHECK(a == run(5, 1));
  CHECK(a == run(5, 2));
  CHECK(a == run(5, 3));
  CHECK(a != run(6, 1));
}

TEST_CASE("posterior: answers that contradict each other leave a proper posterior between them") {
  PosteriorOptions o;
  o.samples = 500;
  o.beta = 2.0;
  Posterior post(vec({0.0}), vec({100.0}), o, 9);
  // w <= 2 and w >= 5, each with a margin of several 1/beta: no w satisfies both
  const PosteriorUpdate first = post.add(HalfSpace{vec({1.0}), 2.0});
  const PosteriorUpdate second = post.add(HalfSpace{vec({-1.0}), -5.0});
  CHECK(first.stages >= 1);
  CHECK(second.ess_min > 0.0);
  CHECK(post.samples().allFinite());
  CHECK(post.samples().minCoeff() >= 0.0);
  CHECK(post.samples().maxCoeff() <= 100.0);
  // the posterior mean and sd integrated on a fine grid: likelihood sigma(2 (2 - w)) sigma(2 (w - 5)), which
  // peaks at 3.5, times the log-uniform prior's density 1 / (w + s0)
  double z = 0.0, m1 = 0.0, m2 = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double w = 100.0 * (i + 0.5) / 200000;
    const double p = std::exp(log_sigmoid(2.0 * (2.0 - w)) + log_sigmoid(2.0 * (w - 5.0))) / (w + o.penalty_scale_s);
    z += p;
    m1 += p * w;
    m2 += p * w * w;
  }
  const double mean = m1 / z, sd = std::sqrt(m2 / z - mean * mean);
  // M = 500 samples, counted as M/2 independent ones (see the grid test), 4.5 standard errors
  CHECK(std::abs(post.mean()[0] - mean) <= 4.5 * sd / std::sqrt(post.size() / 2.0));
  CHECK(post.sd()[0] == Approx(sd).epsilon(0.2));
}

TEST_CASE("posterior: informative answers concentrate the samples and lower the spread") {
  PosteriorOptions o;
  o.samples = 400;
  o.beta = 4.0;
  Posterior post(vec({0.0, -1.0}), vec({1000.0, 0.0}), o, 2);
  const double before = post.spread();
  // w0 between 2 and 3: kept the path over one that broke the rule once for 2 s, took one that did for 3 s
  post.add(HalfSpace{vec({-1.0, 0.0}), -2.0});
  const PosteriorUpdate u = post.add(HalfSpace{vec({1.0, 0.0}), 3.0});
  CHECK(post.spread() < before);
  CHECK(post.mean()[0] == Approx(2.5).margin(0.3));
  CHECK(u.ess <= post.size());
  CHECK(u.unique <= post.size());
  CHECK(u.sampler.steps == static_cast<std::int64_t>(u.stages) * o.moves * o.samples);
  // the best-explaining sample satisfies both answers
  const Eigen::VectorXd best = post.sample(post.best_sample());
  CHECK(best[0] >= 2.0);
  CHECK(best[0] <= 3.0);
  CHECK(post.log_likelihood(best) == post.log_likelihoods().maxCoeff());
}

TEST_CASE("posterior: predictions are the samples' mean answer probability, volume and information gain") {
  PosteriorOptions o;
  o.samples = 64;
  o.beta = 0.7;
  Posterior post(vec({0.0, -1.0}), vec({20.0, 0.0}), o, 4);
  post.add(HalfSpace{vec({-1.0, 0.0}), -1.0});
  const PathInfo best = path({0, 2}, 10.0, 1);
  const PathInfo alt = path({2, 5}, 7.0, 2);
  const QueryPrediction q = post.predict(best, alt);

  // by hand from the samples: P(alt | w) = sigma(beta (C_w(best) - C_w(alt))); the information gain as
  // Biyik et al. (2019) estimate it from M samples, (1/M) sum_q sum_s p_qs log2(M p_qs / sum_s' p_qs')
  std::vector<double> p;
  for (int s = 0; s < post.size(); ++s) {
    const Eigen::VectorXd w = post.sample(s);
    p.push_back(1.0 / (1.0 + std::exp(-o.beta * (path_cost(best, w) - path_cost(alt, w)))));
  }
  double p_bar = 0.0;
  for (const double x : p) p_bar += x / post.size();
  double ig = 0.0;
  for (const double x : p) {
    ig += x * std::log2(x / p_bar) / post.size();
    ig += (1 - x) * std::log2((1 - x) / (1 - p_bar)) / post.size();
  }
  CHECK(q.p_alternative == Approx(p_bar).epsilon(1e-12));
  CHECK(q.volume == Approx(std::min(p_bar, 1 - p_bar)).epsilon(1e-12));
  CHECK(q.info_gain_bits == Approx(ig).epsilon(1e-9));
  CHECK_FALSE(q.exact_tie);

  // the same features and time: an exact tie, every answer a coin flip, nothing to gain
  const QueryPrediction tie = post.predict(best, path({0, 2}, 10.0, 3));
  CHECK(tie.exact_tie);
  CHECK(tie.near_tie);
  CHECK(tie.p_alternative == Approx(0.5));
  CHECK(tie.info_gain_bits == Approx(0.0).margin(1e-12));
  // a difference far beyond 1/beta for every sample is no near-tie and no volume
  const QueryPrediction clear = post.predict(best, path({0, 2}, 500.0, 4));
  CHECK_FALSE(clear.near_tie);
  CHECK(clear.volume < 1e-12);
}

TEST_CASE("posterior: an answer on fixed weights only moves no sample and shifts every log-likelihood alike") {
  PosteriorOptions o;
  o.samples = 30;
  Posterior post(vec({0.0, 2.0}), vec({10.0, 2.0}), o, 3);
  post.add(HalfSpace{vec({1.0, 0.0}), 4.0});
  const Eigen::MatrixXd before = post.samples();
  const PosteriorUpdate u = post.add(HalfSpace{vec({0.0, 1.0}), 1.0});  // 2 <= 1 on the fixed weight: always "wrong"
  CHECK(u.stages == 0);
  CHECK(post.samples() == before);
  for (int i = 0; i < post.size(); ++i) CHECK(post.log_likelihoods()[i] == Approx(post.log_likelihood(post.sample(i))));
}

TEST_CASE("posterior: huge cost gaps keep the log-likelihood finite") {
  CHECK(log_sigmoid(800.0) == 0.0);
  CHECK(log_sigmoid(-800.0) == -800.0);
  CHECK(log_sigmoid(0.0) == Approx(-std::log(2.0)));
  PosteriorOptions o;
  o.samples = 50;
  o.beta = 10.0;
  Posterior post(vec({0.0}), vec({2e5}), o, 1);
  post.add(HalfSpace{vec({3.0}), 1.0});  // w <= 1/3 with a penalty bound of 2e5 s
  CHECK(post.log_likelihoods().allFinite());
  CHECK(post.samples().maxCoeff() < 2.0);
}

TEST_CASE("posterior: bad options are input errors naming the option") {
  const Eigen::VectorXd l = vec({0.0}), u = vec({1.0});
  PosteriorOptions o;
  o.beta = 0.0;
  CHECK_THROWS_WITH(Posterior(l, u, o, 1), Catch::Contains("beta"));
  o = PosteriorOptions();
  o.samples = 1;
  CHECK_THROWS_WITH(Posterior(l, u, o, 1), Catch::Contains("samples"));
  o = PosteriorOptions();
  o.moves = 0;
  CHECK_THROWS_WITH(Posterior(l, u, o, 1), Catch::Contains("move"));
  CHECK_THROWS_AS(Posterior(vec({1.0}), vec({0.0}), PosteriorOptions(), 1), aplnav::InputError);
  CHECK_THROWS_WITH(parse_prior("flat", "--learner-prior"), Catch::Contains("--learner-prior flat") && Catch::Contains("loguniform"));
}
