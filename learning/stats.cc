// Study statistics on Boost.Math distributions (see stats.h).
#include "learning/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace aplnav::learning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& x) {
  return x.empty() ? kNaN : std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double variance_of(const std::vector<double>& x) {
  if (x.size() < 2) return kNaN;
  const double m = mean_of(x);
  double s = 0.0;
  for (const double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

// Two-sided p of a correlation r from n pairs.
double correlation_p(double r, std::size_t n) {
  if (n < 3 || !std::isfinite(r)) return kNaN;
  if (std::abs(r) >= 1.0) return 0.0;
  const double df = static_cast<double>(n) - 2.0;
  const double t = r * std::sqrt(df / (1.0 - r * r));
  const boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

std::vector<double> mid_ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> rank(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}

}  // namespace

Summary summarize(const std::vector<double>& x) {
  Summary s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) {
    s.mean = s.sd = s.min = s.max = s.median = kNaN;
    return s;
  }
  s.mean = mean_of(x);
  s.sd = std::sqrt(variance_of(x));
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  const std::size_t h = sorted.size() / 2;
  s.median = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
  return s;
}

TTest paired_t_test(const std::vector<double>& before, const std::vector<double>& after, Tail tail) {
  TTest r;
  const std::size_t n = std::min(before.size(), after.size());
  std::vector<double> diff(n);
  for (std::size_t i = 0; i < n; ++i) diff[i] = after[i] - before[i];
  r.df = static_cast<double>(n) - 1.0;
  const double sd = std::sqrt(variance_of(diff));
  if (n < 2 || !(sd > 0.0)) {
    r.t = r.p = kNaN;
    return r;
  }
  r.t = mean_of(diff) / (sd / std::sqrt(static_cast<double>(n)));
  const boost::math::students_t dist(r.df);
  r.p = tail == Tail::kLess ? boost::math::cdf(dist, r.t) : boost::math::cdf(boost::math::complement(dist, r.t));
  return r;
}

FTest f_test(const std::vector<double>& a, const std::vector<double>& b) {
  FTest r;
  r.df1 = static_cast<double>(a.size()) - 1.0;
  r.df2 = static_cast<double>(b.size()) - 1.0;
  const double va = variance_of(a), vb = variance_of(b);
  if (a.size() < 2 || b.size() < 2 || !(vb > 0.0) || !std::isfinite(va)) {
    r.f = r.p = kNaN;
    return r;
  }
  r.f = va / vb;
  const boost::math::fisher_f dist(r.df1, r.df2);
  const double lower = boost::math::cdf(dist, r.f);
  r.p = std::min(1.0, 2.0 * std::min(lower, 1.0 - lower));
  return r;
}

Correlation pearson(const std::vector<double>& x, const std::vector<double>& y) {
  Correlation c;
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return {kNaN, kNaN};
  const double mx = mean_of(std::vector<double>(x.begin(), x.begin() + static_cast<long>(n)));
  const double my = mean_of(std::vector<double>(y.begin(), y.begin() + static_cast<long>(n)));
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0) || !(syy > 0.0)) return {kNaN, kNaN};
  c.r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
  c.p = correlation_p(c.r, n);
  return c;
}

Correlation spearman(const std::vector<double>& x, const std::vector<double>& y) {
  return pearson(mid_ranks(x), mid_ranks(y));
}

std::vector<std::pair<double, double>> confidence_ellipse(const std::vector<double>& x, const std::vector<double>& y,
                                                          double level, int points) {
  std::vector<std::pair<double, double>> out;
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 3) return out;
  const double mx = mean_of(x), my = mean_of(y);
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double d = static_cast<double>(n - 1);
  sxx /= d;
  syy /= d;
  sxy /= d;

  // the covariance's eigen decomposition (2 x 2, closed form)
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double l1 = std::max(0.0, 0.5 * tr + disc), l2 = std::max(0.0, 0.5 * tr - disc);
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const double k = std::sqrt(boost::math::quantile(boost::math::chi_squared(2.0), level));
  const double a = k * std::sqrt(l1), b = k * std::sqrt(l2);
  for (int i = 0; i <= points; ++i) {
    const double t = 2.0 * M_PI * i / points;
    const double ex = a * std::cos(t), ey = b * std::sin(t);
    out.emplace_back(mx + ex * std::cos(angle) - ey * std::sin(angle), my + ex * std::sin(angle) + ey * std::cos(angle));
  }
  return out;
}

std::vector<std::pair<double, double>> kernel_density(const std::vector<double>& x, int points) {
  std::vector<std::pair<double, double>> out;
  if (x.size() < 2) return out;
  const Summary s = summarize(x);
  if (!(s.sd > 0.0)) return out;
  const double h = 1.06 * s.sd * std::pow(static_cast<double>(x.size()), -0.2);
  const double lo = s.min - 2.0 * h, hi = s.max + 2.0 * h;
  for (int i = 0; i < points; ++i) {
    const double at = lo + (hi - lo) * i / (points - 1);
    double density = 0.0;
    for (const double v : x) density += std::exp(-0.5 * ((at - v) / h) * ((at - v) / h));
    density /= static_cast<double>(x.size()) * h * std::sqrt(2.0 * M_PI);
    out.emplace_back(at, density);
  }
  return out;
}

}  // namespace aplnav::learning
