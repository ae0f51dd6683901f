// Users who answer queries: the paper's deterministic linear user with hidden weights w*, a noisy
// Boltzmann-rational user, simulated participants who are not the learner (rule-level costs: a broken
// rule costs once per path; with minor violations ignored; with protected rules), and a person at a
// terminal. Every simulated user exposes its own cost of a path, the measure of regret, and
// user_best_paths() gives the reference paths regret is measured against.
//
// Simulated user models are registered by name (the "kind" their log record carries) in the table of
// learning/users.cc, which make_simulated_user(), user_from_json() and draw_simulated_user_weights()
// read; the study, `aplnav learn --user` and session resumption find them there. Adding a model: a
// User subclass here (or in its own file) with a factory, a reader of its describe() record and the
// drawer of its hidden weights, one line in that table; the battery of tests/learning/users_test.cc
// then runs over it.
//
// What w* means. sim and noisy: w*_k is the paper's weight of constraint k, seconds per edge of E_k
// (C(P) = phi(P) . w* + t(P)). The rule-level models (rule, threshold, lexicographic and their -noisy
// versions): a penalty constraint's w*_k is the importance of its rule in seconds per violation, paid
// once per path however many edges break it; a reward constraint's w*_k is, as for the linear user, a
// reward in seconds per edge driven along the road (a road's worth grows with the distance driven on
// it; a once-per-road reward would pay a path that touches a road for one edge as much as one that
// follows it). Hidden weights are kept as drawn, also outside the learner's bounds [l_k, u_k]: the
// user's cost is a function of a path's phi and t, evaluated, never searched, so a reward below
// -t(e) (an edge the user would pay to drive) leaves it well defined; only the planner's searches
// need positive edge costs, and they only ever see weights inside the bounds (see user_best_paths).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/problem.h"
#include "learning/session.h"
#include "planner/weights.h"

namespace aplnav::learning {

class User {
 public:
  virtual ~User() = default;
  // The user's answer to a query.
  virtual Choice choose(const Query& query, const Problem& problem) = 0;
  // True for simulated users: when a session log is resumed they are asked again (and must give the
  // logged answer, which also keeps a noisy user's generator in step); a person's logged answers are
  // taken as they are.
  virtual bool simulated() const = 0;
  // What the session log records about the user, e.g. {"kind": "sim", "w_star": [...]}.
  virtual nlohmann::json describe() const = 0;
  // The hidden weights, if the user has them (for evaluation only; the learner never sees them).
  virtual const planner::Weights* hidden_weights() const { return nullptr; }
  // The user's own cost of a path [s]: what a deterministic simulated user's answers minimise (a noisy
  // one's, on average), and the measure of regret. nullopt for a person, whose cost nobody knows.
  // @pre path.phi has one entry per constraint of `problem`.
  virtual std::optional<double> cost(const PathInfo& /*path*/, const Problem& /*problem*/) const {
    return std::nullopt;
  }
  // True if cost() is the learner's C(P) = phi(P) . w* + t(P) with w* = hidden_weights() (sim, noisy):
  // then the user's best path of a task is the planner's optimal path for w*.
  virtual bool linear_cost() const { return false; }
};

// What a simulated user model may take besides its hidden weights and seed. Each model reads the
// fields it names and records them in describe().
struct SimulatedUserParams {
  double beta = 1.0;                 // noisy models' rationality [1/s]: P(alt) = sigma(beta (C_best - C_alt))
  int minor_edges = 3;               // threshold: a violation of at most this many edges is minor
  double protect_above_s = 60.0;     // lexicographic: rules at least this important [s] are protected
  double protected_cost_s = 3600.0;  // lexicographic: what breaking a protected rule costs [s]
};

// The paper's user model (section 3.3.2): prefers the path of lower C(P) = phi(P) . w* + t(P); on a
// tie (within 1e-9 relative) keeps the current best path.
class LinearUser : public User {
 public:
  static constexpr const char* kName = "sim";
  explicit LinearUser(planner::Weights w_star) : w_star_(std::move(w_star)) {}
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return true; }
  nlohmann::json describe() const override;
  const planner::Weights* hidden_weights() const override { return &w_star_; }
  std::optional<double> cost(const PathInfo& path, const Problem& problem) const override;
  bool linear_cost() const override { return true; }

  // The registry's entry: the model (it takes no parameters and does not draw, so params and seed go
  // unused), and the model from its describe() record with the record's w_star.
  static std::unique_ptr<User> make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  static std::unique_ptr<User> from_record(const nlohmann::json& record, planner::Weights w_star);

 private:
  planner::Weights w_star_;
};

// A Boltzmann-rational user: chooses path i with probability sigma(beta (C_j - C_i)), C under w*,
// beta in 1/s (beta -> infinity is the linear user). One uniform draw per query from its own
// generator seeded with `seed`.
class BoltzmannUser : public User {
 public:
  static constexpr const char* kName = "noisy";
  // @throws InputError if beta is not a positive number.
  BoltzmannUser(planner::Weights w_star, double beta, std::uint64_t seed);
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return true; }
  nlohmann::json describe() const override;
  const planner::Weights* hidden_weights() const override { return &w_star_; }
  std::optional<double> cost(const PathInfo& path, const Problem& problem) const override;
  bool linear_cost() const override { return true; }
  // P(choose the alternative) for this query.
  double p_alternative(const Query& query) const;

  // The registry's entry: the model with params.beta and `seed`, and from its describe() record
  // (which must hold beta and seed) with the record's w_star.
  // @throws InputError for a bad beta or a record without beta and seed.
  static std::unique_ptr<User> make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  static std::unique_ptr<User> from_record(const nlohmann::json& record, planner::Weights w_star);

 private:
  planner::Weights w_star_;
  double beta_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
};

// The rule-level participants: they judge a path by the rules it breaks, not by the edges that break
// them. C(P) = t(P) + sum over reward constraints k of phi_k(P) w*_k (per edge, as the linear user)
//            + sum over the rules r that P violates of violation_cost(I_r, n_r(P)),
// where a rule is violated when P has an edge in one of its penalty constraints, n_r(P) is the number
// of such edges (summed over the rule's penalty constraints) and I_r the largest w*_k among its
// violated penalty constraints (drawn equal for all of a rule's penalty constraints, see
// learning/participants.h). The subclasses say what a violation costs. Deterministic ones prefer the
// path of lower C and keep the current best on a tie (within 1e-9 relative); the -noisy versions
// choose as the Boltzmann user does, on their own C: P(alternative) = sigma(beta (C_best - C_alt)),
// one uniform draw per query from their own generator seeded with `seed`.
class RuleLevelUser : public User {
 public:
  // @throws InputError if noisy and beta is not a positive number.
  RuleLevelUser(std::string kind, planner::Weights w_star, bool noisy, double beta, std::uint64_t seed);
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return true; }
  nlohmann::json describe() const override;
  const planner::Weights* hidden_weights() const override { return &w_star_; }
  std::optional<double> cost(const PathInfo& path, const Problem& problem) const override;
  // What breaking a rule of importance `importance_s` with `edges` edges costs [s].
  virtual double violation_cost(double importance_s, int edges) const = 0;
  // P(choose the alternative) for this query (1 or 0 for a deterministic user, 0 on a tie).
  double p_alternative(const Query& query, const Problem& problem) const;
  bool noisy() const { return noisy_; }

 protected:
  // The model's own parameters, added to describe().
  virtual void describe_params(nlohmann::json& record) const = 0;

 private:
  std::string kind_;
  planner::Weights w_star_;
  bool noisy_;
  double beta_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
};

// `rule`: a violated rule costs its importance once per path, however many edges break it.
class RuleUser : public RuleLevelUser {
 public:
  static constexpr const char* kName = "rule";
  static constexpr const char* kNoisyName = "rule-noisy";
  RuleUser(planner::Weights w_star, bool noisy, double beta, std::uint64_t seed)
      : RuleLevelUser(noisy ? kNoisyName : kName, std::move(w_star), noisy, beta, seed) {}
  double violation_cost(double importance_s, int /*edges*/) const override { return importance_s; }

  // The registry's entries: the model with params.beta (noisy) and `seed`, and from its describe()
  // record with the record's w_star.
  // @throws InputError for a bad beta or a noisy record without beta and seed.
  template <bool kNoisy>
  static std::unique_ptr<User> make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  template <bool kNoisy>
  static std::unique_ptr<User> from_record(const nlohmann::json& record, planner::Weights w_star);

 protected:
  void describe_params(nlohmann::json& /*record*/) const override {}
};

// `threshold` (after the paper's section 6.2: participants accepted a minor violation but not a major
// one): a violation with at most `minor_edges` edges in the rule's penalty constraints (the robot
// clips a zone's corner or edge; on the facility's 1 m lattice about minor_edges metres) is ignored,
// a larger one costs the rule's importance once per path.
class ThresholdUser : public RuleLevelUser {
 public:
  static constexpr const char* kName = "threshold";
  static constexpr const char* kNoisyName = "threshold-noisy";
  // @throws InputError for minor_edges < 0 or a bad beta.
  ThresholdUser(planner::Weights w_star, int minor_edges, bool noisy, double beta, std::uint64_t seed);
  double violation_cost(double importance_s, int edges) const override {
    return edges <= minor_edges_ ? 0.0 : importance_s;
  }
  int minor_edges() const { return minor_edges_; }

  // The registry's entries (params.minor_edges, params.beta; the record's minor_edges, beta, seed).
  // @throws InputError for bad parameters or a record without them.
  template <bool kNoisy>
  static std::unique_ptr<User> make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  template <bool kNoisy>
  static std::unique_ptr<User> from_record(const nlohmann::json& record, planner::Weights w_star);

 protected:
  void describe_params(nlohmann::json& record) const override { record["minor_edges"] = minor_edges_; }

 private:
  int minor_edges_;
};

// `lexicographic`: rules of importance at least `protect_above_s` are protected, never broken if a
// path that keeps them exists; the rest are traded against time as the rule user trades them. A broken
// protected rule costs `protected_cost_s` (once per path), a stand-in for "infinitely" that keeps
// costs and regret finite: with the default 3600 s and the facility's tasks (one to three minutes) no
// time saving comes near it, so the choices are lexicographic (fewest broken protected rules first,
// then the rest of C); a path that must cross a protected zone (a task ending inside it) pays it on
// every path and it cancels.
class LexicographicUser : public RuleLevelUser {
 public:
  static constexpr const char* kName = "lexicographic";
  static constexpr const char* kNoisyName = "lexicographic-noisy";
  // @throws InputError for a threshold or cost that is not a positive number, or a bad beta.
  LexicographicUser(planner::Weights w_star, double protect_above_s, double protected_cost_s, bool noisy, double beta,
                    std::uint64_t seed);
  double violation_cost(double importance_s, int /*edges*/) const override {
    return importance_s >= protect_above_s_ ? protected_cost_s_ : importance_s;
  }
  bool is_protected(double importance_s) const { return importance_s >= protect_above_s_; }

  // The registry's entries (params.protect_above_s, protected_cost_s, beta; the record's likewise).
  // @throws InputError for bad parameters or a record without them.
  template <bool kNoisy>
  static std::unique_ptr<User> make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  template <bool kNoisy>
  static std::unique_ptr<User> from_record(const nlohmann::json& record, planner::Weights w_star);

 protected:
  void describe_params(nlohmann::json& record) const override {
    record["protect_above_s"] = protect_above_s_;
    record["protected_cost_s"] = protected_cost_s_;
  }

 private:
  double protect_above_s_;
  double protected_cost_s_;
};

// A person at a terminal: shown the task, both paths' durations and violated rules (and the query
// image when one was written), types 1 (current path) or 2 (alternative). Re-asks on other input;
// end of input is an InputError.
class TerminalUser : public User {
 public:
  static constexpr const char* kName = "terminal";
  TerminalUser(std::istream& in, std::ostream& out) : in_(in), out_(out) {}
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return false; }
  nlohmann::json describe() const override { return {{"kind", kName}}; }
  // A picture of the query to mention, if the caller rendered one.
  void set_image_path(std::string path) { image_path_ = std::move(path); }

 private:
  std::istream& in_;
  std::ostream& out_;
  std::string image_path_;
};

// The simulated user model registered as `name` with hidden weights w_star; `seed` seeds the user's
// own generator (for models that draw), `params` what the model takes (e.g. beta).
// @throws InputError listing the registered names if `name` is none of them, or as the model does for
//   bad parameters.
std::unique_ptr<User> make_simulated_user(const std::string& name, planner::Weights w_star,
                                          const SimulatedUserParams& params, std::uint64_t seed);
// The registered simulated user models, in the registry's order ("sim", "noisy", "rule",
// "rule-noisy", "threshold", "threshold-noisy", "lexicographic", "lexicographic-noisy").
std::vector<std::string> simulated_user_names();
// True if a simulated user model is registered as `name`.
bool is_simulated_user(const std::string& name);

// Rebuilds a simulated user from its describe() record, by the model its "kind" names.
// @throws InputError if the record is not a registered simulated user's or does not fit `dim`
//   constraints.
std::unique_ptr<User> user_from_json(const nlohmann::json& record, int dim);

// Draws the hidden weights w* of a simulated participant for the model registered as `name`, in the
// meaning that model reads (see the top of this file): draw_hidden_weights() for sim and noisy (per
// edge, inside the bounds; unchanged, so their sessions stay as they were), draw_rule_importances()
// for the rule-level models (importances per violation by rule kind and rule count, rewards per edge,
// kept as drawn); both in learning/participants.h.
// @throws InputError listing the registered names if `name` is none of them.
planner::Weights draw_simulated_user_weights(const std::string& name, const std::vector<ConstraintInfo>& constraints,
                                            double strictness, std::uint64_t seed);

// How many hidden weights lie outside the learner's bounds [l_k, u_k] (a reward worth more per edge
// than l_k allows, a penalty above u_k).
struct OutsideBounds {
  int below_lower = 0;
  int above_upper = 0;
  int total() const { return below_lower + above_upper; }
};
// @pre w.size() == problem.dim()
OutsideBounds outside_bounds(const planner::Weights& w, const Problem& problem);

// The reference of regret: every task's best path under the user's own cost, in task order.
//  - Users whose cost is linear in the learner's features (sim, noisy) with w* inside the bounds: the
//    planner's optimal path for w* (exact; *exact = true), the paths these users were always
//    evaluated against. With w* outside the bounds (only possible for a hand-made record) the
//    planner's search cannot take w* (a reward below -t(e) makes an edge cost negative, which
//    Dijkstra does not allow), so w* clamped into the bounds joins the candidates below.
//  - Everyone else (*exact = false): the best, under the user's cost(), of the optimal paths of a
//    set of weight vectors, every one inside the learner's bounds so that every search has positive
//    edge costs; an upper bound on the user's true optimum over all paths. The set, in this order
//    (ties between candidates go to the earlier): the base (w = 0) and initial (w^0) weights; rewards
//    at l with penalties at 0; penalties at u with rewards at 0; the user's w* clamped into the
//    bounds with its penalties divided by 1, 2, 4, ..., 64 (a per-violation importance spread over
//    that many edges); with "R" the user's rewards clamped into the bounds (l if it has no w*) and
//    "kept" a rule's penalties at u: every rule kept; each rule free (penalties 0, every other rule
//    kept); from seed 1, 32 random linear weights (each rule kept with probability 1/2, else priced
//    log-uniformly in [0.1, 100] s per edge; rewards a uniform share of l) and 96 jittered copies of
//    the clamped w* (each rule's penalties divided by its own 2^U(0, 6)); then up to three greedy
//    rounds: for the tasks whose best path breaks the same rules S, S free, each S + {r} free, and S
//    with one of its rules priced at 1, 4 or 16 s per edge instead of free (the rest kept, rewards R).
//    For a rule user with rewards inside the bounds, a search with the rules S free finds the path of
//    least time-and-reward cost among those breaking only rules of S, which its once-per-path cost
//    rates at least as well as any path breaking exactly S; so the reference is that user's true
//    optimum whenever the optimum breaks no rule, one rule, or a set the greedy rounds reach. A
//    threshold user's optimum may clip zones by up to minor_edges edges, which no linear weight need
//    produce: its reference is the loosest (README, "Users", has the measured gaps).
// Deterministic: the same for any `jobs` (threads over the candidates).
// @throws InternalError if the user has no cost (a person) or its hidden weights do not fit.
std::vector<PathInfo> user_best_paths(const User& user, const Problem& problem, int jobs, bool* exact);

// The hidden-cost excess (regret) of one path per task against the reference `best`: the mean over
// tasks of C(P) / C(P*) - 1 under the user's own cost; a task whose reference cost is not positive
// (possible only for rewards outside the bounds) counts 0. 0 for no tasks.
// @throws InternalError if the user has no cost or the sizes differ.
double user_cost_excess(const User& user, const Problem& problem, const std::vector<PathInfo>& paths,
                        const std::vector<PathInfo>& best);

}  // namespace aplnav::learning
