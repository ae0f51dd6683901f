// The statistics of the study's results (paper section 5.3): means and standard deviations, the paired
// one-sided t-test, the F-test on two variances, Pearson and Spearman correlations, and the shapes of
// the plots (confidence ellipses, kernel density estimates). For comparing methods (issue 12): the
// paired Wilcoxon signed-rank test, Holm's step-down correction, Cohen's d_z, the Pitman-Morgan test of
// equal variances of paired measures, confidence intervals of a mean (t and bootstrap), and the
// permutation null of the correlation between an initial value and its change.
//
// Distributions come from Boost.Math; the exact null of the signed-rank statistic, which Boost.Math does
// not have, is counted (every sign pattern of the ranks, by dynamic programming). A statistic that is
// undefined for the data (too few values, zero variance) is NaN: a test of a sample without spread
// (every value equal, or every paired difference equal for the t-test) has no statistic and no p, and
// the tables print it as n/a, never as significant. The signed-rank test is the exception by its own
// definition: with every difference zero no rank is used and every p is 1. Paired functions take (before, after)
// and look at after - before, as paired_t_test does.
#pragma once

#include <cstdint>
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
// Two-sample F-test for equal variances; NaN (f and p) when either sample has zero variance.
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

// ---- comparing methods (issue 12) ----------------------------------------------------------------

// How the signed-rank test treats differences that are exactly 0. kWilcoxon drops them before ranking
// (Wilcoxon 1945; R's wilcox.test, SciPy's default). kPratt ranks them with the others and then drops
// their ranks (Pratt 1959), so that many zeros do not make small non-zero differences look large.
enum class ZeroMethod { kWilcoxon, kPratt };

struct WilcoxonTest {
  int n = 0;           // pairs
  int zeros = 0;       // differences exactly 0
  int used = 0;        // n - zeros: the signed ranks
  bool ties = false;   // some non-zero |differences| are equal (mid-ranks)
  bool exact = false;  // p from the exact null; else the normal approximation
  double w_plus = 0.0;   // sum of the ranks of positive differences (V of R's wilcox.test)
  double w_minus = 0.0;  // sum of the ranks of negative differences
  double z = 0.0;        // (w_plus - mean) / sd with the two-sided continuity correction; NaN when exact
  double p_two_sided = 0.0;
  double p_less = 0.0;     // H1: after < before (differences tend to be negative)
  double p_greater = 0.0;  // H1: after > before
};
// The paired Wilcoxon signed-rank test on after - before. Zeros as `zeros` says. The null distribution
// of w_plus is exact (conditional on the observed ranks, so mid-ranks of ties and Pratt's ranks are
// exact too) when at most `exact_max` ranks are used; otherwise normal with mean sum(r) / 2, variance
// sum(r^2) / 4 (which is the usual tie correction, and Pratt's) and a continuity correction of 1/2.
// One-sided p are P(W+ <= w_plus) and P(W+ >= w_plus); two-sided is twice the smaller, at most 1. With
// no rank used, every p is 1 and z is 0. Differences count as zero or tied only when exactly equal.
// @pre before.size() == after.size().
WilcoxonTest wilcoxon_signed_rank(const std::vector<double>& before, const std::vector<double>& after,
                                  ZeroMethod zeros = ZeroMethod::kWilcoxon, int exact_max = 25);

// Holm's step-down adjustment of several p-values (Holm 1979), in their order: the i-th smallest of m
// becomes max over j <= i of min(1, (m - j + 1) p_(j)). Reject H_i at level alpha when its adjusted p
// <= alpha; this holds the family-wise error rate at alpha. NaN entries stay NaN and do not count in m.
std::vector<double> holm_adjust(const std::vector<double>& p);

// Cohen's d_z for paired data: mean(after - before) / sd(after - before) (sample sd, n - 1).
double cohens_dz(const std::vector<double>& before, const std::vector<double>& after);

struct PitmanMorganTest {
  double variance_ratio = 0.0;  // var(a) / var(b)
  double r = 0.0;               // corr(a + b, a - b): > 0 when var(a) > var(b)
  double t = 0.0;               // r sqrt(n - 2) / sqrt(1 - r^2)
  double df = 0.0;              // n - 2
  double p = 0.0;               // two-sided
};
// The Pitman-Morgan test of equal variances of two paired measures (Pitman 1939, Morgan 1939), which
// unlike f_test accounts for their correlation: equal variances if and only if a + b and a - b are
// uncorrelated. Needs n >= 3 and both measures with spread (else r, t and p are NaN).
// @pre a.size() == b.size().
PitmanMorganTest pitman_morgan(const std::vector<double>& a, const std::vector<double>& b);

struct MeanInterval {
  int n = 0;
  double mean = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  double level = 0.95;
};
// The t-interval of the mean: mean -+ t_{(1 + level) / 2, n - 1} sd / sqrt(n). NaN bounds for n < 2.
MeanInterval mean_t_interval(const std::vector<double>& x, double level = 0.95);
// The percentile bootstrap interval of the mean: `resamples` resamples of size n with replacement from
// a generator seeded with `seed` (learning/random.h's portable draws, so the same everywhere); the
// bounds are the ceil(B (1 - level) / 2)-th and ceil(B (1 + level) / 2)-th smallest resampled means.
// NaN bounds for an empty x.
MeanInterval mean_bootstrap_interval(const std::vector<double>& x, double level = 0.95, int resamples = 10000,
                                     std::uint64_t seed = 1);

struct ChangeCorrelation {
  double r = 0.0;           // Pearson(initial, final - initial), as the paper reports it
  double null_mean = 0.0;   // mean of r over the permutations
  double null_lower = 0.0;  // its 2.5% and 97.5% points (inverse empirical distribution)
  double null_upper = 0.0;
  double p_less = 0.0;  // share of permuted r <= r, (count + 1) / (B + 1) when drawn, exact when enumerated
  double p_two_sided = 0.0;  // twice the smaller tail, at most 1
  int permutations = 0;      // pairings evaluated
  bool exact = false;        // every pairing enumerated
};
// The correlation between initial values and their change with its permutation null. Pearson(x, y - x)
// is negative by construction when y does not depend on x (about -sd(x) / sqrt(var(x) + var(y))), so
// the null keeps x and the values of y and pairs them at random: r is remarkable only against that
// null. All n! pairings when n! <= `permutations` (the observed one among them), else `permutations`
// random ones from `seed`; pairings whose change has no spread have no r and are left out.
// @pre initial.size() == final_values.size().
ChangeCorrelation change_correlation(const std::vector<double>& initial, const std::vector<double>& final_values,
                                     int permutations = 10000, std::uint64_t seed = 1);

}  // namespace aplnav::learning
