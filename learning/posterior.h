// The Bayesian learner's belief over the weights w (issue 12): a posterior inside the bounds [l, u]
// under a Boltzmann likelihood of each answer, held as M equally weighted samples.
//
// Likelihood. An answer's half-space (eq. 2) a . w <= b, with a = phi(preferred) - phi(other) and
// b = t(other) - t(preferred), gives P(answer | w) = sigma(beta (b - a . w)) = sigma(beta (C_w(other) -
// C_w(preferred))), costs in seconds, beta in 1/s; log sigma is evaluated in forms that neither overflow
// nor lose the tail (log_sigmoid below). A wrong answer is one more factor, never an empty set.
//
// Prior and coordinates. The bounds differ by orders of magnitude (penalties up to the sum of all edge
// times, ~2e5 s on the facility; rewards below one edge time), so the sampler works in normalised
// coordinates z in [0, 1] per weight, and the prior is uniform in z. The map z -> w decides the prior:
//  - Prior::kLogUniform (the default) for a weight with l_k >= 0 (a penalty):
//      w_k = l_k + s0 * expm1(z_k * log1p((u_k - l_k) / s0)),  density in w proportional to 1 / (w_k - l_k + s0),
//    i.e. log-uniform in the magnitude above s0 = penalty_scale_s (default 0.01 s per edge), flat below
//    it, so w_k = 0 stays possible. Rewards (u_k <= 0, below one edge time) stay uniform.
//  - Prior::kUniform, the literal reading of "uniform in the box": w_k = l_k + z_k (u_k - l_k) for all.
//  Why log-uniform: a uniform prior on [0, 2e5] s says a penalty is below 100 s per edge with probability
//  5e-4, i.e. it assumes before any answer that rules are practically never worth breaking; the hidden
//  weights of the study's participants (0.01-80 s per edge) would sit in the prior's far tail. Log-uniform
//  gives every order of magnitude between 0.01 s and u_k the same mass (with u = 2e5 s: about 55% below
//  100 s), a scale-free statement of ignorance about how much a rule matters. Fixed weights (l_k = u_k)
//  are not sampled.
//
// Sampler: resample-move sequential Monte Carlo with adaptive tempering. The initial samples are
// independent draws from the prior (exact, so no burn-in). After each answer the samples are warm-started
// from the previous ones: the new factor is brought in in stages gamma_0 = 0 < gamma_1 < ... = 1, each as
// large as keeps the Kish effective sample size (sum w)^2 / sum w^2 of the incremental weights
// exp((gamma_j - gamma_{j-1}) loglik_new) at least ess_target * M (at most max_stages stages; the last
// then takes the rest); after each stage the samples are resampled (systematic resampling) and each is
// moved `moves` steps of hit-and-run with slice sampling (learning/hit_and_run.h) targeting the tempered
// posterior. Weights that no answer mentions do not enter the likelihood: their posterior is their prior,
// so they are redrawn exactly from it at every stage and hit-and-run runs only on the weights the answers
// couple (the block structure of the posterior; it makes mixing independent of how many constraints no
// answer touched). The samples are thus always M equally weighted draws (thinning: `moves` steps between
// a sample's resampling and its use). Reported per update (PosteriorUpdate): the ESS of the first stage
// (how surprising the answer was to the samples), the smallest ESS of any stage, the stages, the distinct
// ancestors kept by the last resampling, and the sampler's counters.
//
// Determinism. Update j draws from derive_seed(seed, j); stage s and sample i from seeds derived from
// that, so the samples depend on the seed and the answers only, not on the thread count nor on which
// policy asked the queries (the session seeds its posterior from its own seed, learning/session.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learning/feasible_space.h"
#include "learning/hit_and_run.h"
#include "learning/problem.h"
#include "planner/weights.h"

namespace aplnav::learning {

// log sigma(x) = -log(1 + exp(-x)) without overflow for any x.
inline double log_sigmoid(double x) { return x >= 0.0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x)); }

// The prior over w (see the file comment).
enum class Prior { kLogUniform, kUniform };
const char* to_string(Prior p);  // "loguniform" | "uniform"
// @throws InputError naming `what` (e.g. "--learner-prior") if `name` is neither.
Prior parse_prior(const std::string& name, const std::string& what);

struct PosteriorOptions {
  double beta = 1.0;              // the likelihood's rationality [1/s]
  Prior prior = Prior::kLogUniform;
  double penalty_scale_s = 0.01;  // s0 of the log-uniform prior [s per edge]
  int samples = 200;              // M
  int moves = 10;                 // hit-and-run steps per sample after each resampling
  double ess_target = 0.5;        // each tempering stage keeps ESS >= ess_target * M
  int max_stages = 12;            // tempering stages per answer at most

  bool operator==(const PosteriorOptions& o) const {
    return beta == o.beta && prior == o.prior && penalty_scale_s == o.penalty_scale_s && samples == o.samples &&
           moves == o.moves && ess_target == o.ess_target && max_stages == o.max_stages;
  }
  bool operator!=(const PosteriorOptions& o) const { return !(*this == o); }
};

// What one answer did to the samples.
struct PosteriorUpdate {
  double ess = 0.0;      // Kish ESS of the first stage's weights (M: the answer told the samples nothing new)
  double ess_min = 0.0;  // the smallest ESS of any stage
  int stages = 0;        // tempering stages (1: the answer was taken in at once)
  int unique = 0;        // distinct ancestors kept by the last resampling
  SamplerStats sampler;  // hit-and-run steps, density evaluations, stuck steps
};

// What the posterior predicts of a query (the current best path against an alternative): the pieces
// of the volume removal and information gain objectives (learning/policy_volume.cc, policy_infogain.cc).
struct QueryPrediction {
  double p_alternative = 0.0;   // mean over the samples of P(alternative | w_s)
  double volume = 0.0;          // min(p, 1 - p): the probability mass the less likely answer removes
  double info_gain_bits = 0.0;  // H(mean_s p_s) - mean_s H(p_s): mutual information of answer and w [bit]
  bool near_tie = false;        // |P(alternative | w_s) - 1/2| < kNearTie for every sample
  bool exact_tie = false;       // both paths have the same phi and time: no answer can teach anything
};

// A query is a near-tie when every sample gives its answer a probability within this of 1/2: the user's
// answer is close to a coin flip whatever w is (the queries volume removal is drawn to, NOTES-research.md).
inline constexpr double kNearTie = 0.1;

// True if two paths have the same features and (within 1e-9 s relative) the same time.
bool same_features(const PathInfo& a, const PathInfo& b);

class Posterior {
 public:
  // The prior on the box [lower, upper], with M samples drawn from it by `seed`.
  // @throws InputError for sizes that differ, bounds that are not finite or l_k > u_k, beta <= 0 or not
  //   finite, samples < 2, moves < 1, penalty_scale_s <= 0, ess_target outside (0, 1], max_stages < 1.
  Posterior(planner::Weights lower, planner::Weights upper, const PosteriorOptions& options, std::uint64_t seed);

  int dim() const { return static_cast<int>(lower_.size()); }
  int size() const { return options_.samples; }
  const PosteriorOptions& options() const { return options_; }
  double beta() const { return options_.beta; }
  const planner::Weights& lower() const { return lower_; }
  const planner::Weights& upper() const { return upper_; }
  // The answers' half-spaces taken in, in order.
  const std::vector<HalfSpace>& answers() const { return answers_; }

  // Takes in one answer's half-space a . w <= b (see the file comment), on `jobs` threads.
  // @throws InternalError if h has the wrong size or a non-finite entry.
  PosteriorUpdate add(const HalfSpace& h, int jobs = 1);

  // The samples, M x d: row i is w_i.
  const Eigen::MatrixXd& samples() const { return w_; }
  Eigen::VectorXd sample(int i) const { return w_.row(i).transpose(); }
  // Log-likelihood of all answers for each sample (M).
  const Eigen::VectorXd& log_likelihoods() const { return loglik_; }
  // The sample that explains the answers best (highest log-likelihood; the first of equals). With the
  // prior uniform in z, that is the sample of highest posterior density in the sampler's coordinates.
  int best_sample() const;

  // Mean and standard deviation of w over the samples [s].
  Eigen::VectorXd mean() const;
  Eigen::VectorXd sd() const;
  // A size of what is still possible: the mean over the sampled weights of sd(z_k) * sqrt(12), the
  // samples' spread in normalised coordinates relative to the prior's (1 before any answer, towards 0 as
  // the posterior concentrates; with the log-uniform prior z is a log-magnitude, so this is relative
  // uncertainty in orders of magnitude). 0 if no weight is sampled.
  double spread() const;

  // Log-likelihood of all answers at w.
  double log_likelihood(const planner::Weights& w) const;
  // What the samples predict of asking `best` against `alternative`.
  QueryPrediction predict(const PathInfo& best, const PathInfo& alternative) const;

  // The prior's map between the normalised coordinates of the sampled weights and w.
  planner::Weights to_weights(const Eigen::VectorXd& z) const;
  Eigen::VectorXd to_unit(const planner::Weights& w) const;
  // The indices of the sampled weights (l_k < u_k), in order; z has one coordinate per entry.
  const std::vector<int>& free_dims() const { return free_; }

 private:
  // One answer: its non-zero coefficients on sampled weights and b less the fixed weights' part.
  struct Term {
    std::vector<int> dims;      // weight indices
    std::vector<double> coef;   // a_k
    double b = 0.0;
  };
  double term_loglik(const Term& t, const planner::Weights& w) const;
  double weight_of(int k, double z) const;
  void refresh_samples();

  planner::Weights lower_;
  planner::Weights upper_;
  PosteriorOptions options_;
  std::uint64_t seed_;
  std::vector<int> free_;       // sampled weight indices
  std::vector<bool> log_dim_;   // per weight: log-uniform map
  Eigen::VectorXd log_range_;   // per weight: log1p((u - l) / s0) for log dims
  std::vector<HalfSpace> answers_;
  std::vector<Term> terms_;
  Eigen::MatrixXd z_;           // M x |free|
  Eigen::MatrixXd w_;           // M x d
  Eigen::VectorXd loglik_;      // M
  int updates_ = 0;
};

}  // namespace aplnav::learning
