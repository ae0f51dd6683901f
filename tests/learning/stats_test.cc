// Tests of the study statistics (learning/stats.h) against hand computations and numerical
// integration of the densities (independent of Boost).
#include "learning/stats.h"

#include <cmath>

#include <catch2/catch.hpp>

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
