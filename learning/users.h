// Users who answer queries: the paper's deterministic linear user with hidden weights w*, a noisy
// Boltzmann-rational user, and a person at a terminal.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "learning/problem.h"
#include "learning/session.h"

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
  virtual const Eigen::VectorXd* hidden_weights() const { return nullptr; }
};

// The paper's user model (section 3.3.2): prefers the path of lower C(P) = phi(P) . w* + t(P); on a
// tie (within 1e-9 relative) keeps the current best path.
class LinearUser : public User {
 public:
  explicit LinearUser(Eigen::VectorXd w_star) : w_star_(std::move(w_star)) {}
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return true; }
  nlohmann::json describe() const override;
  const Eigen::VectorXd* hidden_weights() const override { return &w_star_; }

 private:
  Eigen::VectorXd w_star_;
};

// A Boltzmann-rational user: chooses path i with probability sigma(beta (C_j - C_i)), C under w*,
// beta in 1/s (beta -> infinity is the linear user). One uniform draw per query from its own
// generator seeded with `seed`.
class BoltzmannUser : public User {
 public:
  BoltzmannUser(Eigen::VectorXd w_star, double beta, std::uint64_t seed);
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return true; }
  nlohmann::json describe() const override;
  const Eigen::VectorXd* hidden_weights() const override { return &w_star_; }
  // P(choose the alternative) for this query.
  double p_alternative(const Query& query) const;

 private:
  Eigen::VectorXd w_star_;
  double beta_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
};

// A person at a terminal: shown the task, both paths' durations and violated rules (and the query
// image when one was written), types 1 (current path) or 2 (alternative). Re-asks on other input;
// end of input is an InputError.
class TerminalUser : public User {
 public:
  TerminalUser(std::istream& in, std::ostream& out) : in_(in), out_(out) {}
  Choice choose(const Query& query, const Problem& problem) override;
  bool simulated() const override { return false; }
  nlohmann::json describe() const override { return {{"kind", "terminal"}}; }
  // A picture of the query to mention, if the caller rendered one.
  void set_image_path(std::string path) { image_path_ = std::move(path); }

 private:
  std::istream& in_;
  std::ostream& out_;
  std::string image_path_;
};

// Rebuilds a simulated user from its describe() record.
// @throws InputError if the record is not a simulated user's or does not fit `dim` constraints.
std::unique_ptr<User> user_from_json(const nlohmann::json& record, int dim);

}  // namespace aplnav::learning
