// The statistics of the study's results (paper section 5.3): means and standard deviations, the paired
// one-sided t-test, the F-test on two variances, Pearson and Spearman correlations, and the shapes of
// the plots (confidence ellipses, kernel density estimates). Distributions come from Boost.Math.
// A statistic that is undefined for the data (too few values, zero variance) is NaN.
#pragma once

#include <utility>
#include <vector>

namespace aplnav::learning {

struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n - 1)
  double min = 0.0;
  double max = 0.0;
  double median = 0.0;
};
Summary summarize(const std::vector<double>& x);

// Which way a one-sided test looks: H1 "after < before" (kLess) or "after > before" (kGreater).
enum class Tail { kLess, kGreater };

struct TTest {
  double t = 0.0;   // mean(after - before) / (sd / sqrt(n))
  double df = 0.0;
  double p = 0.0;   // one-sided
};
// Paired-samples one-sided t-test on after - before.
// @pre before.size() == after.size().
TTest paired_t_test(const std::vector<double>& before, const std::vector<double>& after, Tail tail);

struct FTest {
  double f = 0.0;  // var(a) / var(b)
  double df1 = 0.0;
  double df2 = 0.0;
  double p = 0.0;  // two-sided
};
// Two-sample F-test for equal variances.
FTest f_test(const std::vector<double>& a, const std::vector<double>& b);

struct Correlation {
  double r = 0.0;
  double p = 0.0;  // two-sided, from t = r sqrt((n - 2) / (1 - r^2)) with n - 2 degrees of freedom
};
Correlation pearson(const std::vector<double>& x, const std::vector<double>& y);
// Spearman's rank correlation (Pearson on mid-ranks), p as for Pearson.
Correlation spearman(const std::vector<double>& x, const std::vector<double>& y);

// Points on the ellipse that holds `level` of a bivariate normal fitted to (x, y) (mean and sample
// covariance; radius from the chi-squared quantile with 2 degrees of freedom). Empty for n < 3.
std::vector<std::pair<double, double>> confidence_ellipse(const std::vector<double>& x, const std::vector<double>& y,
                                                          double level = 0.95, int points = 72);

// A Gaussian kernel density estimate of x (Silverman's bandwidth) at `points` positions spanning
// [min - 2h, max + 2h]: (position, density). Empty for n < 2 or zero spread.
std::vector<std::pair<double, double>> kernel_density(const std::vector<double>& x, int points = 60);

}  // namespace aplnav::learning
