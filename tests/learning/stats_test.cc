// Tests of the study statistics (learning/stats.h) against hand computations, published examples,
// enumerations (the signed-rank null, the pairings of a permutation null) and numerical integration of
// the densities (independent of Boost).
#include "learning/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "learning/random.h"

using namespace aplnav::learning;

namespace {

// Student's t density and its integral from -inf to x (Simpson on a finite range).
double t_pdf(double t, double df) {
  return std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) / std::sqrt(df * M_PI) *
         std::pow(1 + t * t / df, -(df + 1) / 2);
}
double t_cdf(double x, double df) {
  const double lo = -200.0;
  const int n = 200000;
  const double h = (x - lo) / n;
  double s = t_pdf(lo, df) + t_pdf(x, df);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * t_pdf(lo + i * h, df);
  return s * h / 3;
}
double f_pdf(double x, double d1, double d2) {
  if (x <= 0) return 0;
  const double lb = std::lgamma(d1 / 2) + std::lgamma(d2 / 2) - std::lgamma((d1 + d2) / 2);
  return std::exp(0.5 * d1 * std::log(d1 * x) + 0.5 * d2 * std::log(d2) - 0.5 * (d1 + d2) * std::log(d1 * x + d2) - lb) / x;
}
double f_cdf(double x, double d1, double d2) {
  const int n = 200000;
  const double lo = 1e-9, h = (x - lo) / n;
  double s = f_pdf(lo, d1, d2) + f_pdf(x, d1, d2);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * f_pdf(lo + i * h, d1, d2);
  return s * h / 3;
}

}  // namespace

TEST_CASE("stats: summary of a sample") {
  const Summary s = summarize({2, 4, 4, 4, 5, 5, 7, 9});
  CHECK(s.n == 8);
  CHECK(s.mean == Approx(5.0));
  CHECK(s.sd == Approx(std::sqrt(32.0 / 7.0)));
  CHECK(s.median == Approx(4.5));
  CHECK(s.min == 2);
  CHECK(s.max == 9);
  CHECK(std::isnan(summarize({}).mean));
}

TEST_CASE("stats: paired one-sided t-test matches the t distribution") {
  // differences -1, -2, -3, 0, -4: mean -2, sd sqrt(2.5), t = -2 sqrt(2)
  const std::vector<double> before{10, 10, 10, 10, 10};
  const std::vector<double> after{9, 8, 7, 10, 6};
  const TTest less = paired_t_test(before, after, Tail::kLess);
  CHECK(less.t == Approx(-2.0 * std::sqrt(2.0)));
  CHECK(less.df == 4);
  CHECK(less.p == Approx(t_cdf(less.t, 4)).epsilon(1e-4));
  CHECK(less.p < 0.05);
  const TTest greater = paired_t_test(before, after, Tail::kGreater);
  CHECK(greater.p == Approx(1.0 - less.p).epsilon(1e-9));
  // no spread: undefined
  CHECK(std::isnan(paired_t_test({1, 2}, {2, 3}, Tail::kLess).p));
}

TEST_CASE("stats: F-test on variances matches the F distribution") {
  const std::vector<double> a{1, 5, 2, 8, 3, 9, 4};
  const std::vector<double> b{4, 5, 4.5, 5.5, 5, 4.8, 5.1};
  const FTest f = f_test(a, b);
  const double va = summarize(a).sd * summarize(a).sd, vb = summarize(b).sd * summarize(b).sd;
  CHECK(f.f == Approx(va / vb));
  CHECK(f.df1 == 6);
  CHECK(f.df2 == 6);
  CHECK(f.p == Approx(2.0 * (1.0 - f_cdf(f.f, 6, 6))).epsilon(1e-3));
  // symmetric: swapping the samples gives the same two-sided p
  CHECK(f_test(b, a).p == Approx(f.p).epsilon(1e-9));
}

TEST_CASE("stats: Pearson and Spearman correlations") {
  const std::vector<double> x{1, 2, 3, 4, 5, 6};
  const std::vector<double> y{2, 4, 5, 4, 5, 7};
  const Correlation c = pearson(x, y);
  // hand computation: sxy = 13.5, sxx = 17.5, syy = 13.5 (means 3.5 and 4.5)
  CHECK(c.r == Approx(13.5 / std::sqrt(17.5 * 13.5)));
  const double t = c.r * std::sqrt(4.0 / (1.0 - c.r * c.r));
  CHECK(c.p == Approx(2.0 * (1.0 - t_cdf(t, 4))).epsilon(1e-3));
  CHECK(pearson(x, x).r == Approx(1.0));
  CHECK(pearson(x, {6, 5, 4, 3, 2, 1}).r == Approx(-1.0));
  // a monotone but non-linear relation has Spearman 1
  CHECK(spearman(x, {1, 8, 27, 64, 125, 216}).r == Approx(1.0));
  CHECK(std::isnan(pearson({1, 1, 1}, {1, 2, 3}).r));
}

TEST_CASE("stats: the 95% ellipse of uncorrelated data has the chi-squared radius") {
  // unit variance in x and y, no covariance: a circle of radius sqrt(-2 ln 0.05)
  const std::vector<double> x{1, -1, 1, -1, 0, 0};
  const std::vector<double> y{1, 1, -1, -1, 0, 0};
  const auto e = confidence_ellipse(x, y, 0.95, 36);
  REQUIRE(e.size() == 37);
  const double var = 4.0 / 5.0;  // sample variance of each coordinate
  for (const auto& [px, py] : e) CHECK(std::hypot(px, py) == Approx(std::sqrt(-2.0 * std::log(0.05) * var)));
}

TEST_CASE("stats: a kernel density integrates to about one") {
  const auto k = kernel_density({1.0, 1.2, 1.5, 2.0, 2.2, 3.0}, 200);
  REQUIRE(k.size() == 200);
  double area = 0.0;
  for (std::size_t i = 1; i < k.size(); ++i) area += 0.5 * (k[i].second + k[i - 1].second) * (k[i].first - k[i - 1].first);
  CHECK(area == Approx(1.0).epsilon(0.05));
}

// ---- comparing methods ----------------------------------------------------------------------------

namespace {

// Mid-ranks by counting (1 + number smaller + (number equal - 1) / 2), independent of stats.cc's sort.
std::vector<double> counted_ranks(const std::vector<double>& x) {
  std::vector<double> r;
  for (const double v : x) {
    double less = 0.0, equal = 0.0;
    for (const double u : x) {
      less += u < v;
      equal += u == v;
    }
    r.push_back(1.0 + less + 0.5 * (equal - 1.0));
  }
  return r;
}

// One-sided exact p of the signed-rank statistic by listing all 2^n sign patterns of the ranks.
std::pair<double, double> enumerated_signed_rank_p(const std::vector<double>& ranks, double w_plus) {
  const std::size_t n = ranks.size();
  double less = 0.0, greater = 0.0;
  for (std::uint64_t mask = 0; mask < (std::uint64_t{1} << n); ++mask) {
    double w = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (mask >> i & 1) w += ranks[i];
    }
    less += w <= w_plus + 1e-9;
    greater += w >= w_plus - 1e-9;
  }
  const double total = static_cast<double>(std::uint64_t{1} << n);
  return {less / total, greater / total};
}

double upper_normal_tail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

double hand_pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    syy += y[i] * y[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / std::sqrt((n * sxx - sx * sx) * (n * syy - sy * sy));
}

// The depression scores of Hollander and Wolfe (1973, p. 29), the example of R's wilcox.test: first
// (x) and second (y) visit of nine patients.
const std::vector<double> kFirstVisit{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
const std::vector<double> kSecondVisit{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};

}  // namespace

TEST_CASE("stats: Wilcoxon signed-rank test, exact, on Hollander and Wolfe's depression data") {
  // x - y: 2 negative differences of ranks 2 and 3, V = 40; P(V >= 40) = 10 / 512 (R: p-value = 0.01953)
  const WilcoxonTest w = wilcoxon_signed_rank(kSecondVisit, kFirstVisit);
  CHECK(w.n == 9);
  CHECK(w.used == 9);
  CHECK(w.zeros == 0);
  CHECK_FALSE(w.ties);
  CHECK(w.exact);
  CHECK(w.w_plus == 40.0);
  CHECK(w.w_minus == 5.0);
  CHECK(w.p_greater == Approx(10.0 / 512.0).epsilon(1e-12));
  CHECK(w.p_less == Approx(505.0 / 512.0).epsilon(1e-12));
  CHECK(w.p_two_sided == Approx(20.0 / 512.0).epsilon(1e-12));
  // the other direction mirrors it
  const WilcoxonTest back = wilcoxon_signed_rank(kFirstVisit, kSecondVisit);
  CHECK(back.w_plus == 5.0);
  CHECK(back.p_less == Approx(w.p_greater).epsilon(1e-12));
  CHECK(back.p_two_sided == Approx(w.p_two_sided).epsilon(1e-12));
}

TEST_CASE("stats: Wilcoxon's exact null equals the enumeration of all sign patterns, with ties and zeros") {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 12;
    std::vector<double> before(static_cast<std::size_t>(n)), after(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      before[static_cast<std::size_t>(i)] = 10.0;
      // integers from -3 to 3: zeros and ties in most trials
      after[static_cast<std::size_t>(i)] = 10.0 + static_cast<double>(static_cast<int>(rng() % 7) - 3);
    }
    for (const ZeroMethod zeros : {ZeroMethod::kWilcoxon, ZeroMethod::kPratt}) {
      INFO("trial " << trial << (zeros == ZeroMethod::kPratt ? ", Pratt" : ", Wilcoxon"));
      const WilcoxonTest w = wilcoxon_signed_rank(before, after, zeros);
      // the used ranks, by hand
      std::vector<double> d, magnitude;
      for (int i = 0; i < n; ++i) d.push_back(after[static_cast<std::size_t>(i)] - before[static_cast<std::size_t>(i)]);
      for (const double v : d) {
        if (v != 0.0 || zeros == ZeroMethod::kPratt) magnitude.push_back(std::abs(v));
      }
      const std::vector<double> ranks_all = counted_ranks(magnitude);
      std::vector<double> ranks;
      double w_plus = 0.0;
      std::size_t m = 0;
      for (const double v : d) {
        if (v == 0.0 && zeros == ZeroMethod::kWilcoxon) continue;
        const double r = ranks_all[m++];
        if (v == 0.0) continue;
        ranks.push_back(r);
        if (v > 0.0) w_plus += r;
      }
      REQUIRE(w.used == static_cast<int>(ranks.size()));
      CHECK(w.w_plus == Approx(w_plus));
      if (ranks.empty()) {
        CHECK(w.p_two_sided == 1.0);
        continue;
      }
      CHECK(w.exact);
      const auto [less, greater] = enumerated_signed_rank_p(ranks, w_plus);
      CHECK(w.p_less == Approx(less).epsilon(1e-12));
      CHECK(w.p_greater == Approx(greater).epsilon(1e-12));
      CHECK(w.p_two_sided == Approx(std::min(1.0, 2.0 * std::min(less, greater))).epsilon(1e-12));
    }
  }
}

TEST_CASE("stats: Wilcoxon's normal approximation with continuity and tie corrections, and both zero methods") {
  // the depression data without the exact null: z = (40 - 22.5 - 0.5) / sqrt(9 * 10 * 19 / 24)
  const WilcoxonTest hw = wilcoxon_signed_rank(kSecondVisit, kFirstVisit, ZeroMethod::kWilcoxon, 0);
  CHECK_FALSE(hw.exact);
  CHECK(hw.z == Approx(17.0 / std::sqrt(71.25)));
  CHECK(hw.p_greater == Approx(upper_normal_tail(17.0 / std::sqrt(71.25))).epsilon(1e-9));
  CHECK(hw.p_greater == Approx(0.0220).margin(5e-5));  // R: exact = FALSE gives p-value = 0.02201
  CHECK(hw.p_less == Approx(1.0 - upper_normal_tail(18.0 / std::sqrt(71.25))).epsilon(1e-9));

  // differences 0, 0, 1, -1, 2, 2, 2, -3, 4, 5
  const std::vector<double> before(10, 0.0);
  const std::vector<double> after{0, 0, 1, -1, 2, 2, 2, -3, 4, 5};
  // Wilcoxon: zeros dropped; ranks 1.5 1.5 4 4 4 6 7 8, W+ = 28.5, mean 18,
  // variance 8 * 9 * 17 / 24 - ((2^3 - 2) + (3^3 - 3)) / 48 = 50.375
  const WilcoxonTest w = wilcoxon_signed_rank(before, after, ZeroMethod::kWilcoxon, 0);
  CHECK(w.zeros == 2);
  CHECK(w.used == 8);
  CHECK(w.ties);
  CHECK(w.w_plus == 28.5);
  CHECK(w.w_minus == 7.5);
  CHECK(w.z == Approx(10.0 / std::sqrt(50.375)));
  CHECK(w.p_greater == Approx(upper_normal_tail(10.0 / std::sqrt(50.375))).epsilon(1e-9));
  CHECK(w.p_two_sided == Approx(2.0 * upper_normal_tail(10.0 / std::sqrt(50.375))).epsilon(1e-9));
  // Pratt: ranked with the zeros (1.5 1.5 3.5 3.5 6 6 6 8 9 10), theirs dropped: W+ = 40.5 of 52,
  // mean 26, variance sum(r^2) / 4 = 377.5 / 4
  const WilcoxonTest p = wilcoxon_signed_rank(before, after, ZeroMethod::kPratt, 0);
  CHECK(p.zeros == 2);
  CHECK(p.used == 8);
  CHECK(p.w_plus == 40.5);
  CHECK(p.w_minus == 11.5);
  CHECK(p.z == Approx(14.0 / std::sqrt(94.375)));
  CHECK(p.p_greater == Approx(upper_normal_tail(14.0 / std::sqrt(94.375))).epsilon(1e-9));

  // exact up to 25 ranks by default, normal beyond
  std::vector<double> zeros26(26, 0.0), up26;
  for (int i = 0; i < 26; ++i) up26.push_back(i % 3 == 0 ? -(i + 1.0) : i + 1.0);
  CHECK_FALSE(wilcoxon_signed_rank(zeros26, up26).exact);
  zeros26.pop_back();
  up26.pop_back();
  CHECK(wilcoxon_signed_rank(zeros26, up26).exact);

  // no difference at all: nothing to rank
  const WilcoxonTest none = wilcoxon_signed_rank({1, 2, 3}, {1, 2, 3});
  CHECK(none.used == 0);
  CHECK(none.p_two_sided == 1.0);
  CHECK(none.p_less == 1.0);
}

TEST_CASE("stats: Holm's step-down adjustment") {
  // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") is 0.03 0.06 0.06 0.02
  const std::vector<double> adj = holm_adjust({0.01, 0.04, 0.03, 0.005});
  REQUIRE(adj.size() == 4);
  CHECK(adj[0] == Approx(0.03));
  CHECK(adj[1] == Approx(0.06));
  CHECK(adj[2] == Approx(0.06));
  CHECK(adj[3] == Approx(0.02));
  // NaN stays NaN and does not count: m = 2
  const std::vector<double> with_nan = holm_adjust({0.01, std::nan(""), 0.04});
  CHECK(with_nan[0] == Approx(0.02));
  CHECK(std::isnan(with_nan[1]));
  CHECK(with_nan[2] == Approx(0.04));
  // capped at 1, and one p-value is left as it is
  CHECK(holm_adjust({0.6, 0.7})[0] == 1.0);
  CHECK(holm_adjust({0.3})[0] == 0.3);
  CHECK(holm_adjust({}).empty());
}

TEST_CASE("stats: Cohen's d_z is the mean difference over its standard deviation") {
  // differences 1, 2, 3, 4: mean 2.5, sd sqrt(5 / 3)
  CHECK(cohens_dz({0, 0, 0, 0}, {1, 2, 3, 4}) == Approx(2.5 / std::sqrt(5.0 / 3.0)));
  CHECK(cohens_dz({1, 2, 3, 4}, {0, 0, 0, 0}) == Approx(-2.5 / std::sqrt(5.0 / 3.0)));
  CHECK(std::isnan(cohens_dz({1, 2}, {2, 3})));  // no spread
}

TEST_CASE("stats: Pitman-Morgan test of equal variances of paired measures") {
  const std::vector<double> a{1.0, 3.5, 2.0, 6.0, 4.5, 2.5, 5.0, 3.0};
  const std::vector<double> b{2.0, 2.5, 2.2, 3.6, 3.1, 2.4, 3.3, 2.9};
  const PitmanMorganTest pm = pitman_morgan(a, b);
  // corr(a + b, a - b) = (var a - var b) / sqrt((var a + var b)^2 - 4 cov(a, b)^2)
  const Summary sa = summarize(a), sb = summarize(b);
  const double va = sa.sd * sa.sd, vb = sb.sd * sb.sd;
  double cov = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) cov += (a[i] - sa.mean) * (b[i] - sb.mean);
  cov /= 7.0;
  const double r = (va - vb) / std::sqrt((va + vb) * (va + vb) - 4.0 * cov * cov);
  CHECK(pm.variance_ratio == Approx(va / vb));
  CHECK(pm.r == Approx(r));
  CHECK(pm.df == 6.0);
  CHECK(pm.t == Approx(r * std::sqrt(6.0) / std::sqrt(1.0 - r * r)));
  CHECK(pm.p == Approx(2.0 * (1.0 - t_cdf(std::abs(pm.t), 6.0))).epsilon(1e-3));
  CHECK(pm.p < 0.05);
  // swapping the measures flips r, not p
  const PitmanMorganTest swapped = pitman_morgan(b, a);
  CHECK(swapped.r == Approx(-pm.r));
  CHECK(swapped.p == Approx(pm.p));
  // the same values in another order: equal variances, r = 0; a shift has no spread of a - b
  std::vector<double> reordered(a.rbegin(), a.rend());
  CHECK(pitman_morgan(a, reordered).r == Approx(0.0).margin(1e-12));
  CHECK(pitman_morgan(a, reordered).p == Approx(1.0));
  std::vector<double> shifted = a;
  for (double& v : shifted) v += 1.0;
  CHECK(std::isnan(pitman_morgan(a, shifted).p));
  CHECK(std::isnan(pitman_morgan({1, 2}, {2, 1}).p));
}

TEST_CASE("stats: t-interval of a mean") {
  // 1..5: mean 3, sd sqrt(2.5), t_{0.975, 4} = 2.776445 (tables)
  const MeanInterval ci = mean_t_interval({1, 2, 3, 4, 5});
  CHECK(ci.n == 5);
  CHECK(ci.mean == Approx(3.0));
  CHECK(ci.upper - ci.mean == Approx(2.776445 * std::sqrt(2.5) / std::sqrt(5.0)).epsilon(1e-6));
  CHECK(ci.mean - ci.lower == Approx(ci.upper - ci.mean));
  // 90%: t_{0.95, 9} = 1.833113
  std::vector<double> ten{2, 4, 4, 5, 6, 7, 7, 8, 9, 12};
  const MeanInterval ci90 = mean_t_interval(ten, 0.90);
  CHECK(ci90.upper - ci90.mean == Approx(1.833113 * summarize(ten).sd / std::sqrt(10.0)).epsilon(1e-6));
  CHECK(std::isnan(mean_t_interval({1.0}).lower));
}

TEST_CASE("stats: the bootstrap interval of a mean is reproducible and matches known cases") {
  // two values: resampled means 0, 1/2, 1 with probabilities 1/4, 1/2, 1/4, so the 95% interval is [0, 1]
  const MeanInterval two = mean_bootstrap_interval({0.0, 1.0}, 0.95, 4000, 3);
  CHECK(two.lower == 0.0);
  CHECK(two.upper == 1.0);
  // constant data: a point
  const MeanInterval flat = mean_bootstrap_interval({2.5, 2.5, 2.5}, 0.95, 500, 1);
  CHECK(flat.lower == 2.5);
  CHECK(flat.upper == 2.5);
  // the same seed, the same interval; near the t-interval for a symmetric sample of 40
  std::mt19937_64 rng(5);
  std::vector<double> x;
  for (int i = 0; i < 40; ++i) x.push_back(aplnav::learning::standard_normal(rng));
  const MeanInterval b1 = mean_bootstrap_interval(x, 0.95, 5000, 11), b2 = mean_bootstrap_interval(x, 0.95, 5000, 11);
  CHECK(b1.lower == b2.lower);
  CHECK(b1.upper == b2.upper);
  const MeanInterval t = mean_t_interval(x);
  const double ratio = (b1.upper - b1.lower) / (t.upper - t.lower);
  CHECK(ratio > 0.85);
  CHECK(ratio < 1.05);
  CHECK(std::isnan(mean_bootstrap_interval({}).lower));
}

TEST_CASE("stats: correlation of initial value and change, with its permutation null") {
  // five pairs: all 120 pairings, listed here by hand
  const std::vector<double> initial{1.2, 1.5, 1.9, 2.4, 1.7};
  const std::vector<double> final_v{1.1, 1.3, 1.4, 1.6, 1.2};
  const ChangeCorrelation c = change_correlation(initial, final_v);
  CHECK(c.exact);
  CHECK(c.permutations == 120);
  auto change_r = [&](const std::vector<double>& y) {
    std::vector<double> change;
    for (std::size_t i = 0; i < y.size(); ++i) change.push_back(y[i] - initial[i]);
    return hand_pearson(initial, change);
  };
  CHECK(c.r == Approx(change_r(final_v)));
  std::vector<std::size_t> perm{0, 1, 2, 3, 4};
  double below = 0.0, sum = 0.0;
  int count = 0;
  do {
    std::vector<double> y;
    for (const std::size_t i : perm) y.push_back(final_v[i]);
    const double r = change_r(y);
    below += r <= c.r + 1e-12;
    sum += r;
    ++count;
  } while (std::next_permutation(perm.begin(), perm.end()));
  CHECK(c.p_less == Approx(below / count));
  CHECK(c.null_mean == Approx(sum / count));
  CHECK(c.null_lower <= c.null_mean);
  CHECK(c.null_upper >= c.null_mean);

  // final values unrelated to the initial ones: the null sits near -sd(x) / sqrt(var(x) + var(y)),
  // here -1 / sqrt(2), and the observed r is unremarkable against it
  std::mt19937_64 rng(21);
  std::vector<double> x, y;
  for (int i = 0; i < 60; ++i) {
    x.push_back(aplnav::learning::standard_normal(rng));
    y.push_back(aplnav::learning::standard_normal(rng));
  }
  const ChangeCorrelation u = change_correlation(x, y, 4000, 8);
  CHECK_FALSE(u.exact);
  CHECK(u.permutations == 4000);
  CHECK(u.r < -0.4);  // "significantly negative" against 0
  CHECK(u.null_mean == Approx(-1.0 / std::sqrt(2.0)).margin(0.05));
  CHECK(u.p_two_sided > 0.05);
  // reproducible from its seed
  const ChangeCorrelation again = change_correlation(x, y, 4000, 8);
  CHECK(again.p_less == u.p_less);
  CHECK(again.null_lower == u.null_lower);
}

TEST_CASE("stats: a test of a sample without spread has no statistic, never a significant one") {
  const std::vector<double> constant = {0.5, 0.5, 0.5, 0.5, 0.5};
  const std::vector<double> varied = {0.4, 0.9, 0.6, 0.7, 0.55};
  // F: var 0 over var > 0 was F = 0 with p = 0, and the other way round a division by zero
  for (const FTest& f : {f_test(constant, varied), f_test(varied, constant), f_test(constant, constant)}) {
    CHECK(std::isnan(f.f));
    CHECK(std::isnan(f.p));
  }
  // Pitman-Morgan: corr(a + b, a - b) is -1 or 1 by construction when one measure is constant
  for (const PitmanMorganTest& pm : {pitman_morgan(constant, varied), pitman_morgan(varied, constant)}) {
    CHECK(std::isnan(pm.r));
    CHECK(std::isnan(pm.t));
    CHECK(std::isnan(pm.p));
  }
  // the paired t-test, the correlations and d_z of constant data or constant differences
  std::vector<double> shifted;
  for (const double v : varied) shifted.push_back(v + 0.1);
  CHECK(std::isnan(paired_t_test(varied, shifted, Tail::kLess).p));
  CHECK(std::isnan(paired_t_test(constant, constant, Tail::kGreater).t));
  CHECK(std::isnan(pearson(constant, varied).p));
  CHECK(std::isnan(spearman(varied, constant).p));
  CHECK(std::isnan(cohens_dz(varied, shifted)));
  CHECK(std::isnan(change_correlation(constant, varied).p_less));
  // the signed-rank test without a non-zero difference: no rank used, every p 1 (never significant)
  const WilcoxonTest w = wilcoxon_signed_rank(constant, constant);
  CHECK(w.used == 0);
  CHECK(w.p_two_sided == 1.0);
}
