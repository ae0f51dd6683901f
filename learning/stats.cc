// Study statistics on Boost.Math distributions (see stats.h).
#include "learning/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "learning/random.h"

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

// Whether values differ by more than rounding: a sample whose range is within 1e-12 of its magnitude
// (constant data, or differences that are one constant up to floating-point noise) has no spread to
// test, and its tiny computed variance would make any statistic arbitrarily large.
bool has_spread(const std::vector<double>& x) {
  if (x.size() < 2) return false;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double scale = std::max({1.0, std::abs(*lo), std::abs(*hi)});
  return *hi - *lo > 1e-12 * scale;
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

// after - before, over the shorter of the two.
std::vector<double> differences(const std::vector<double>& before, const std::vector<double>& after) {
  const std::size_t n = std::min(before.size(), after.size());
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = after[i] - before[i];
  return d;
}

// The k-th smallest (1-based, clamped to [1, n]) of sorted values.
double kth_smallest(const std::vector<double>& sorted, double k) {
  const auto i = static_cast<std::size_t>(std::clamp(k, 1.0, static_cast<double>(sorted.size())));
  return sorted[i - 1];
}

// P(W+ = s / 2) for every s, W+ the sum of the ranks given a random sign each: counted over every sign
// pattern by dynamic programming on the doubled ranks (integers, also for mid-ranks).
std::vector<double> signed_rank_null(const std::vector<int>& doubled_ranks) {
  int total = 0;
  for (const int r : doubled_ranks) total += r;
  std::vector<double> p(static_cast<std::size_t>(total) + 1, 0.0);
  p[0] = 1.0;
  int reach = 0;
  for (const int r : doubled_ranks) {
    // each rank joins W+ or not, with probability 1/2 each
    for (int s = reach; s >= 0; --s) {
      const double here = p[static_cast<std::size_t>(s)];
      p[static_cast<std::size_t>(s)] = 0.5 * here;
      p[static_cast<std::size_t>(s + r)] += 0.5 * here;
    }
    reach += r;
  }
  return p;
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
  if (n < 2 || !(sd > 0.0) || !has_spread(diff)) {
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
  // a sample without spread has no variance to compare: F would be 0 or infinite and its p 0, a
  // "significant" difference that only says one sample is constant
  if (!has_spread(a) || !has_spread(b) || !(va > 0.0) || !(vb > 0.0) || !std::isfinite(va) || !std::isfinite(vb)) {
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
  if (!(sxx > 0.0) || !(syy > 0.0) || !has_spread(std::vector<double>(x.begin(), x.begin() + static_cast<long>(n))) ||
      !has_spread(std::vector<double>(y.begin(), y.begin() + static_cast<long>(n)))) {
    return {kNaN, kNaN};
  }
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

WilcoxonTest wilcoxon_signed_rank(const std::vector<double>& before, const std::vector<double>& after,
                                  ZeroMethod zeros, int exact_max) {
  WilcoxonTest r;
  const std::vector<double> d = differences(before, after);
  r.n = static_cast<int>(d.size());

  // ranks of |d|: without the zeros (Wilcoxon), or with them, their ranks then dropped (Pratt)
  std::vector<double> magnitude;
  for (const double v : d) {
    if (v == 0.0) ++r.zeros;
    if (v != 0.0 || zeros == ZeroMethod::kPratt) magnitude.push_back(std::abs(v));
  }
  const std::vector<double> all_ranks = mid_ranks(magnitude);
  std::vector<double> rank;
  std::vector<int> doubled;
  std::size_t m = 0;
  for (const double v : d) {
    if (v == 0.0 && zeros == ZeroMethod::kWilcoxon) continue;
    const double rk = all_ranks[m++];
    if (v == 0.0) continue;
    rank.push_back(rk);
    doubled.push_back(static_cast<int>(std::lround(2.0 * rk)));
    (v > 0.0 ? r.w_plus : r.w_minus) += rk;
  }
  r.used = static_cast<int>(rank.size());
  std::vector<double> sorted = rank;
  std::sort(sorted.begin(), sorted.end());
  r.ties = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
  if (r.used == 0) {
    r.p_two_sided = r.p_less = r.p_greater = 1.0;
    return r;
  }

  // exact: the distribution of W+ over every sign pattern of these ranks
  if (r.used <= exact_max) {
    r.exact = true;
    r.z = kNaN;
    const std::vector<double> null = signed_rank_null(doubled);
    const auto observed = static_cast<std::size_t>(std::lround(2.0 * r.w_plus));
    double less = 0.0, greater = 0.0;
    for (std::size_t s2 = 0; s2 < null.size(); ++s2) {
      if (s2 <= observed) less += null[s2];
      if (s2 >= observed) greater += null[s2];
    }
    r.p_less = std::min(1.0, less);
    r.p_greater = std::min(1.0, greater);
  } else {
    // normal: mean sum(r) / 2, variance sum(r^2) / 4, continuity correction 1/2
    double sum = 0.0, sum2 = 0.0;
    for (const double rk : rank) {
      sum += rk;
      sum2 += rk * rk;
    }
    const double mean = 0.5 * sum, sd = 0.5 * std::sqrt(sum2);
    const boost::math::normal unit;
    const double dev = r.w_plus - mean;
    r.z = (dev > 0.0 ? std::max(0.0, dev - 0.5) : std::min(0.0, dev + 0.5)) / sd;
    r.p_less = boost::math::cdf(unit, (dev + 0.5) / sd);
    r.p_greater = boost::math::cdf(boost::math::complement(unit, (dev - 0.5) / sd));
  }
  r.p_two_sided = std::min(1.0, 2.0 * std::min(r.p_less, r.p_greater));
  return r;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  // the finite p-values, smallest first
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isfinite(p[i])) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.size(), kNaN);

  // step down: (m - j + 1) p_(j), never below the one before, at most 1
  const double m = static_cast<double>(order.size());
  double running = 0.0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(j)) * p[order[j]]));
    out[order[j]] = running;
  }
  return out;
}

double cohens_dz(const std::vector<double>& before, const std::vector<double>& after) {
  const std::vector<double> d = differences(before, after);
  const double sd = std::sqrt(variance_of(d));
  if (d.size() < 2 || !(sd > 0.0) || !has_spread(d)) return kNaN;
  return mean_of(d) / sd;
}

PitmanMorganTest pitman_morgan(const std::vector<double>& a, const std::vector<double>& b) {
  PitmanMorganTest r;
  const std::size_t n = std::min(a.size(), b.size());
  r.df = static_cast<double>(n) - 2.0;
  const double va = variance_of(a), vb = variance_of(b);
  r.variance_ratio = vb > 0.0 ? va / vb : kNaN;

  // r = corr(a + b, a - b)
  std::vector<double> sum(n), diff(n);
  for (std::size_t i = 0; i < n; ++i) {
    sum[i] = a[i] + b[i];
    diff[i] = a[i] - b[i];
  }
  // a measure without spread: corr(a + b, a - b) is then -1 or 1 by construction (t infinite, p 0),
  // which tests nothing
  if (n < 3 || !has_spread(a) || !has_spread(b)) {
    r.r = r.t = r.p = kNaN;
    return r;
  }
  r.r = pearson(sum, diff).r;
  if (!std::isfinite(r.r)) {
    r.t = r.p = kNaN;
    return r;
  }

  // t with n - 2 degrees of freedom, two-sided
  if (std::abs(r.r) >= 1.0) {
    r.t = std::copysign(std::numeric_limits<double>::infinity(), r.r);
    r.p = 0.0;
    return r;
  }
  r.t = r.r * std::sqrt(r.df) / std::sqrt(1.0 - r.r * r.r);
  const boost::math::students_t dist(r.df);
  r.p = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t)));
  return r;
}

MeanInterval mean_t_interval(const std::vector<double>& x, double level) {
  MeanInterval r;
  r.n = static_cast<int>(x.size());
  r.level = level;
  r.mean = mean_of(x);
  if (x.size() < 2) {
    r.lower = r.upper = kNaN;
    return r;
  }
  const boost::math::students_t dist(static_cast<double>(x.size()) - 1.0);
  const double half = boost::math::quantile(dist, 0.5 * (1.0 + level)) * std::sqrt(variance_of(x)) /
                      std::sqrt(static_cast<double>(x.size()));
  r.lower = r.mean - half;
  r.upper = r.mean + half;
  return r;
}

MeanInterval mean_bootstrap_interval(const std::vector<double>& x, double level, int resamples, std::uint64_t seed) {
  MeanInterval r;
  r.n = static_cast<int>(x.size());
  r.level = level;
  r.mean = mean_of(x);
  if (x.empty() || resamples < 1) {
    r.lower = r.upper = kNaN;
    return r;
  }

  // the means of `resamples` resamples, each n draws with replacement
  std::mt19937_64 rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[uniform_index(rng, x.size())];
    m = s / static_cast<double>(x.size());
  }
  std::sort(means.begin(), means.end());

  // the percentile bounds
  const double b = static_cast<double>(resamples);
  r.lower = kth_smallest(means, std::ceil(b * 0.5 * (1.0 - level)));
  r.upper = kth_smallest(means, std::ceil(b * 0.5 * (1.0 + level)));
  return r;
}

ChangeCorrelation change_correlation(const std::vector<double>& initial, const std::vector<double>& final_values,
                                     int permutations, std::uint64_t seed) {
  ChangeCorrelation c;
  const std::size_t n = std::min(initial.size(), final_values.size());
  const std::vector<double> x(initial.begin(), initial.begin() + static_cast<long>(n));
  const std::vector<double> y(final_values.begin(), final_values.begin() + static_cast<long>(n));
  auto r_of = [&](const std::vector<double>& yy) { return pearson(x, differences(x, yy)).r; };
  c.r = r_of(y);
  if (!std::isfinite(c.r)) {
    c.null_mean = c.null_lower = c.null_upper = c.p_less = c.p_two_sided = kNaN;
    return c;
  }

  // the pairings: all n! when there are at most `permutations`, else random ones
  double pairings = 1.0;
  for (std::size_t i = 2; i <= n; ++i) pairings *= static_cast<double>(i);
  c.exact = pairings <= static_cast<double>(permutations);
  std::vector<double> null;
  std::vector<double> yy = y;
  if (c.exact) {
    std::vector<std::size_t> perm(n);
    for (std::size_t i = 0; i < n; ++i) perm[i] = i;
    do {
      for (std::size_t i = 0; i < n; ++i) yy[i] = y[perm[i]];
      null.push_back(r_of(yy));
    } while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    std::mt19937_64 rng(seed);
    for (int k = 0; k < permutations; ++k) {
      // Fisher-Yates on y
      yy = y;
      for (std::size_t i = n - 1; i > 0; --i) std::swap(yy[i], yy[uniform_index(rng, i + 1)]);
      null.push_back(r_of(yy));
    }
  }
  c.permutations = static_cast<int>(null.size());

  // where r lies in the null; a pairing without spread of change has no r and counts on neither side
  std::vector<double> finite;
  for (const double v : null) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) {
    c.null_mean = c.null_lower = c.null_upper = c.p_less = c.p_two_sided = kNaN;
    return c;
  }
  std::sort(finite.begin(), finite.end());
  const double b = static_cast<double>(finite.size());
  c.null_mean = mean_of(finite);
  c.null_lower = kth_smallest(finite, std::ceil(b * 0.025));
  c.null_upper = kth_smallest(finite, std::ceil(b * 0.975));
  const double tol = 1e-12;
  double below = 0.0, above = 0.0;
  for (const double v : finite) {
    below += v <= c.r + tol;
    above += v >= c.r - tol;
  }
  const double lo = c.exact ? below / b : (below + 1.0) / (b + 1.0);
  const double hi = c.exact ? above / b : (above + 1.0) / (b + 1.0);
  c.p_less = lo;
  c.p_two_sided = std::min(1.0, 2.0 * std::min(lo, hi));
  return c;
}

}  // namespace aplnav::learning
