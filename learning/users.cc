// Simulated and terminal users, and the reference paths of regret (see users.h).
#include "learning/users.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iomanip>
#include <istream>
#include <mutex>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "learning/name_list.h"
#include "learning/participants.h"
#include "learning/query_selection.h"
#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace {

// One simulated user model of the registry.
struct UserModel {
  const char* name;  // the "kind" of its describe() record
  std::unique_ptr<User> (*make)(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed);
  std::unique_ptr<User> (*from_record)(const nlohmann::json& record, planner::Weights w_star);
  // the hidden weights of a simulated participant, in the meaning the model reads
  planner::Weights (*draw)(const std::vector<ConstraintInfo>& constraints, double strictness, std::uint64_t seed);
};

// one line per model
constexpr UserModel kUserModels[] = {
    {LinearUser::kName, &LinearUser::make, &LinearUser::from_record, &draw_hidden_weights},
    {BoltzmannUser::kName, &BoltzmannUser::make, &BoltzmannUser::from_record, &draw_hidden_weights},
    {RuleUser::kName, &RuleUser::make<false>, &RuleUser::from_record<false>, &draw_rule_importances},
    {RuleUser::kNoisyName, &RuleUser::make<true>, &RuleUser::from_record<true>, &draw_rule_importances},
    {ThresholdUser::kName, &ThresholdUser::make<false>, &ThresholdUser::from_record<false>, &draw_rule_importances},
    {ThresholdUser::kNoisyName, &ThresholdUser::make<true>, &ThresholdUser::from_record<true>, &draw_rule_importances},
    {LexicographicUser::kName, &LexicographicUser::make<false>, &LexicographicUser::from_record<false>,
     &draw_rule_importances},
    {LexicographicUser::kNoisyName, &LexicographicUser::make<true>, &LexicographicUser::from_record<true>,
     &draw_rule_importances},
};

const UserModel* find_model(const std::string& name) {
  for (const UserModel& m : kUserModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

nlohmann::json to_json(const planner::Weights& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

planner::Weights weights_from_json(const nlohmann::json& a, int dim) {
  if (!a.is_array() || static_cast<int>(a.size()) != dim)
    throw InputError("user record: w_star must list " + std::to_string(dim) + " weights, one per constraint");
  planner::Weights v(dim);
  for (int i = 0; i < dim; ++i) {
    if (!a[static_cast<std::size_t>(i)].is_number()) throw InputError("user record: w_star entry " + std::to_string(i) + " is not a number");
    v[i] = a[static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

// sigma(x), written to stay finite for large |x|.
double logistic(double x) { return x >= 0 ? 1.0 / (1.0 + std::exp(-x)) : std::exp(x) / (1.0 + std::exp(x)); }

void check_beta(const std::string& who, double beta) {
  if (!(beta > 0.0) || !std::isfinite(beta))
    throw InputError(who + " user: beta must be a positive number [1/s], not " + std::to_string(beta));
}

// A number the record must hold, for messages naming the model and the key.
double record_number(const nlohmann::json& record, const char* key, const std::string& kind) {
  if (!record.contains(key) || !record[key].is_number())
    throw InputError("user record: a " + kind + " user needs a number \"" + key + "\"");
  return record[key].get<double>();
}

// The beta and seed of a noisy model's record.
std::pair<double, std::uint64_t> noise_of_record(const nlohmann::json& record, const std::string& kind) {
  if (!record.contains("beta") || !record["beta"].is_number() || !record.contains("seed") ||
      !record["seed"].is_number_unsigned())
    throw InputError("user record: a " + kind + " user needs \"beta\" and \"seed\"");
  return {record["beta"].get<double>(), record["seed"].get<std::uint64_t>()};
}

std::string list_or_none(const std::vector<std::string>& v) {
  if (v.empty()) return "none";
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

Choice LinearUser::choose(const Query& query, const Problem& /*problem*/) {
  const double c_best = path_cost(query.best, w_star_);
  const double c_alt = path_cost(query.alternative, w_star_);
  const double tie = 1e-9 * std::max({1.0, std::abs(c_best), std::abs(c_alt)});
  return c_alt < c_best - tie ? Choice::kAlternative : Choice::kBest;
}

std::optional<double> LinearUser::cost(const PathInfo& path, const Problem& /*problem*/) const {
  return path_cost(path, w_star_);
}

nlohmann::json LinearUser::describe() const { return {{"kind", kName}, {"w_star", to_json(w_star_)}}; }

std::unique_ptr<User> LinearUser::make(planner::Weights w_star, const SimulatedUserParams& /*params*/,
                                       std::uint64_t /*seed*/) {
  return std::make_unique<LinearUser>(std::move(w_star));
}

std::unique_ptr<User> LinearUser::from_record(const nlohmann::json& /*record*/, planner::Weights w_star) {
  return std::make_unique<LinearUser>(std::move(w_star));
}

BoltzmannUser::BoltzmannUser(planner::Weights w_star, double beta, std::uint64_t seed)
    : w_star_(std::move(w_star)), beta_(beta), seed_(seed), rng_(seed) {
  if (!(beta > 0.0) || !std::isfinite(beta))
    throw InputError("noisy user: beta must be a positive number [1/s], not " + std::to_string(beta));
}

std::optional<double> BoltzmannUser::cost(const PathInfo& path, const Problem& /*problem*/) const {
  return path_cost(path, w_star_);
}

double BoltzmannUser::p_alternative(const Query& query) const {
  const double c_best = path_cost(query.best, w_star_);
  const double c_alt = path_cost(query.alternative, w_star_);
  // sigma(beta (C_best - C_alt)), written to stay finite for large differences
  const double x = beta_ * (c_best - c_alt);
  return x >= 0 ? 1.0 / (1.0 + std::exp(-x)) : std::exp(x) / (1.0 + std::exp(x));
}

Choice BoltzmannUser::choose(const Query& query, const Problem& /*problem*/) {
  const double p = p_alternative(query);
  return uniform01(rng_) < p ? Choice::kAlternative : Choice::kBest;
}

nlohmann::json BoltzmannUser::describe() const {
  return {{"kind", kName}, {"w_star", to_json(w_star_)}, {"beta", beta_}, {"seed", seed_}};
}

std::unique_ptr<User> BoltzmannUser::make(planner::Weights w_star, const SimulatedUserParams& params,
                                          std::uint64_t seed) {
  return std::make_unique<BoltzmannUser>(std::move(w_star), params.beta, seed);
}

std::unique_ptr<User> BoltzmannUser::from_record(const nlohmann::json& record, planner::Weights w_star) {
  if (!record.contains("beta") || !record["beta"].is_number() || !record.contains("seed") ||
      !record["seed"].is_number_unsigned())
    throw InputError("user record: a noisy user needs \"beta\" and \"seed\"");
  return std::make_unique<BoltzmannUser>(std::move(w_star), record["beta"].get<double>(),
                                         record["seed"].get<std::uint64_t>());
}

RuleLevelUser::RuleLevelUser(std::string kind, planner::Weights w_star, bool noisy, double beta, std::uint64_t seed)
    : kind_(std::move(kind)), w_star_(std::move(w_star)), noisy_(noisy), beta_(beta), seed_(seed), rng_(seed) {
  if (noisy_) check_beta(kind_, beta_);
}

std::optional<double> RuleLevelUser::cost(const PathInfo& path, const Problem& problem) const {
  const std::vector<ConstraintInfo>& cs = problem.constraints();
  APLNAV_DEMAND_MSG(path.phi.size() == cs.size() && w_star_.size() == static_cast<Eigen::Index>(cs.size()),
                    kind_ + " user: a path or w* of another problem (" + std::to_string(path.phi.size()) + ", " +
                        std::to_string(w_star_.size()) + " weights, " + std::to_string(cs.size()) + " constraints)");
  // time and road rewards per edge, the violated rules collected
  struct Violation {
    const std::string* rule;
    double importance_s;
    int edges;
  };
  std::vector<Violation> violated;
  double c = path.time_s;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const int n = path.phi[k];
    if (n == 0) continue;
    const double w = w_star_[static_cast<Eigen::Index>(k)];
    if (!cs[k].penalty) {
      c += n * w;
      continue;
    }
    auto it = std::find_if(violated.begin(), violated.end(), [&](const Violation& v) { return *v.rule == cs[k].rule_id; });
    if (it == violated.end()) {
      violated.push_back({&cs[k].rule_id, w, n});
    } else {
      it->importance_s = std::max(it->importance_s, w);
      it->edges += n;
    }
  }

  // each violated rule once, in the order of its first constraint
  for (const Violation& v : violated) c += violation_cost(v.importance_s, v.edges);
  return c;
}

double RuleLevelUser::p_alternative(const Query& query, const Problem& problem) const {
  const double c_best = *cost(query.best, problem);
  const double c_alt = *cost(query.alternative, problem);
  if (noisy_) return logistic(beta_ * (c_best - c_alt));
  const double tie = 1e-9 * std::max({1.0, std::abs(c_best), std::abs(c_alt)});
  return c_alt < c_best - tie ? 1.0 : 0.0;
}

Choice RuleLevelUser::choose(const Query& query, const Problem& problem) {
  const double p = p_alternative(query, problem);
  if (!noisy_) return p > 0.5 ? Choice::kAlternative : Choice::kBest;
  return uniform01(rng_) < p ? Choice::kAlternative : Choice::kBest;
}

nlohmann::json RuleLevelUser::describe() const {
  nlohmann::json record = {{"kind", kind_}, {"w_star", to_json(w_star_)}};
  describe_params(record);
  if (noisy_) {
    record["beta"] = beta_;
    record["seed"] = seed_;
  }
  return record;
}

template <bool kNoisy>
std::unique_ptr<User> RuleUser::make(planner::Weights w_star, const SimulatedUserParams& params, std::uint64_t seed) {
  return std::make_unique<RuleUser>(std::move(w_star), kNoisy, params.beta, seed);
}

template <bool kNoisy>
std::unique_ptr<User> RuleUser::from_record(const nlohmann::json& record, planner::Weights w_star) {
  if (!kNoisy) return std::make_unique<RuleUser>(std::move(w_star), false, 1.0, 0);
  const auto [beta, seed] = noise_of_record(record, kNoisyName);
  return std::make_unique<RuleUser>(std::move(w_star), true, beta, seed);
}

ThresholdUser::ThresholdUser(planner::Weights w_star, int minor_edges, bool noisy, double beta, std::uint64_t seed)
    : RuleLevelUser(noisy ? kNoisyName : kName, std::move(w_star), noisy, beta, seed), minor_edges_(minor_edges) {
  if (minor_edges < 0)
    throw InputError("threshold user: minor_edges must be 0 or more (edges of a violation that count as minor), not " +
                     std::to_string(minor_edges));
}

template <bool kNoisy>
std::unique_ptr<User> ThresholdUser::make(planner::Weights w_star, const SimulatedUserParams& params,
                                          std::uint64_t seed) {
  return std::make_unique<ThresholdUser>(std::move(w_star), params.minor_edges, kNoisy, params.beta, seed);
}

template <bool kNoisy>
std::unique_ptr<User> ThresholdUser::from_record(const nlohmann::json& record, planner::Weights w_star) {
  const char* kind = kNoisy ? kNoisyName : kName;
  if (!record.contains("minor_edges") || !record["minor_edges"].is_number_integer())
    throw InputError(std::string("user record: a ") + kind + " user needs an integer \"minor_edges\"");
  const int minor = record["minor_edges"].get<int>();
  if (!kNoisy) return std::make_unique<ThresholdUser>(std::move(w_star), minor, false, 1.0, 0);
  const auto [beta, seed] = noise_of_record(record, kind);
  return std::make_unique<ThresholdUser>(std::move(w_star), minor, true, beta, seed);
}

LexicographicUser::LexicographicUser(planner::Weights w_star, double protect_above_s, double protected_cost_s,
                                     bool noisy, double beta, std::uint64_t seed)
    : RuleLevelUser(noisy ? kNoisyName : kName, std::move(w_star), noisy, beta, seed),
      protect_above_s_(protect_above_s),
      protected_cost_s_(protected_cost_s) {
  if (!(protect_above_s > 0.0) || !std::isfinite(protect_above_s))
    throw InputError("lexicographic user: protect_above_s (the importance from which a rule is protected) must be a "
                     "positive number of seconds, not " + std::to_string(protect_above_s));
  if (!(protected_cost_s > 0.0) || !std::isfinite(protected_cost_s))
    throw InputError("lexicographic user: protected_cost_s (the cost of breaking a protected rule) must be a positive "
                     "number of seconds, not " + std::to_string(protected_cost_s));
}

template <bool kNoisy>
std::unique_ptr<User> LexicographicUser::make(planner::Weights w_star, const SimulatedUserParams& params,
                                              std::uint64_t seed) {
  return std::make_unique<LexicographicUser>(std::move(w_star), params.protect_above_s, params.protected_cost_s, kNoisy,
                                             params.beta, seed);
}

template <bool kNoisy>
std::unique_ptr<User> LexicographicUser::from_record(const nlohmann::json& record, planner::Weights w_star) {
  const std::string kind = kNoisy ? kNoisyName : kName;
  const double above = record_number(record, "protect_above_s", kind);
  const double cost = record_number(record, "protected_cost_s", kind);
  if (!kNoisy) return std::make_unique<LexicographicUser>(std::move(w_star), above, cost, false, 1.0, 0);
  const auto [beta, seed] = noise_of_record(record, kind);
  return std::make_unique<LexicographicUser>(std::move(w_star), above, cost, true, beta, seed);
}

Choice TerminalUser::choose(const Query& query, const Problem& problem) {
  // the two paths as the study's interface lists them
  out_ << "\nIteration " << query.iteration + 1 << ": task " << problem.task_name(query.task) << "\n";
  out_ << std::fixed << std::setprecision(1);
  out_ << "  1) current path:      " << query.best.time_s << " s, violates: "
       << list_or_none(problem.violated_rules(query.best)) << "\n";
  out_ << "  2) alternative path:  " << query.alternative.time_s << " s, violates: "
       << list_or_none(problem.violated_rules(query.alternative)) << "\n";
  if (!image_path_.empty()) out_ << "  picture: " << image_path_ << "\n";
  out_.unsetf(std::ios::floatfield);

  // read 1 or 2
  for (;;) {
    out_ << "Which path do you prefer? [1/2] " << std::flush;
    std::string line;
    if (!std::getline(in_, line)) throw InputError("terminal user: input ended before an answer (type 1 or 2)");
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "1") return Choice::kBest;
    if (word == "2") return Choice::kAlternative;
    out_ << "Please type 1 or 2.\n";
  }
}

std::vector<std::string> simulated_user_names() {
  std::vector<std::string> names;
  for (const UserModel& m : kUserModels) names.emplace_back(m.name);
  return names;
}

bool is_simulated_user(const std::string& name) { return find_model(name) != nullptr; }

std::unique_ptr<User> make_simulated_user(const std::string& name, planner::Weights w_star,
                                          const SimulatedUserParams& params, std::uint64_t seed) {
  const UserModel* m = find_model(name);
  if (!m) throw InputError("unknown simulated user '" + name + "'; use " + name_list(simulated_user_names()));
  return m->make(std::move(w_star), params, seed);
}

std::unique_ptr<User> user_from_json(const nlohmann::json& record, int dim) {
  std::vector<std::string> kinds = simulated_user_names();
  kinds.emplace_back(TerminalUser::kName);
  if (!record.is_object() || !record.contains("kind") || !record["kind"].is_string())
    throw InputError("user record: missing \"kind\" (" + name_list(kinds) + ")");
  const std::string kind = record["kind"].get<std::string>();
  const UserModel* m = find_model(kind);
  if (!m) {
    throw InputError("user record: kind '" + kind + "' is not a simulated user (" + name_list(simulated_user_names()) +
                     ")");
  }
  return m->from_record(record, weights_from_json(record.value("w_star", nlohmann::json()), dim));
}

planner::Weights draw_simulated_user_weights(const std::string& name, const std::vector<ConstraintInfo>& constraints,
                                            double strictness, std::uint64_t seed) {
  const UserModel* m = find_model(name);
  if (!m) throw InputError("unknown simulated user '" + name + "'; use " + name_list(simulated_user_names()));
  return m->draw(constraints, strictness, seed);
}

OutsideBounds outside_bounds(const planner::Weights& w, const Problem& problem) {
  APLNAV_DEMAND(w.size() == problem.dim());
  OutsideBounds out;
  for (int k = 0; k < problem.dim(); ++k) {
    const ConstraintInfo& c = problem.constraints()[static_cast<std::size_t>(k)];
    out.below_lower += w[k] < c.lower;
    out.above_upper += w[k] > c.upper;
  }
  return out;
}

namespace {

// The penalty constraints of each rule that has some, the rules in the order of their first one.
std::vector<std::vector<int>> penalty_rules(const Problem& problem) {
  std::vector<const std::string*> ids;
  std::vector<std::vector<int>> rules;
  for (int k = 0; k < problem.dim(); ++k) {
    const ConstraintInfo& c = problem.constraints()[static_cast<std::size_t>(k)];
    if (!c.penalty) continue;
    const auto it = std::find_if(ids.begin(), ids.end(), [&](const std::string* id) { return *id == c.rule_id; });
    if (it == ids.end()) {
      ids.push_back(&c.rule_id);
      rules.push_back({k});
    } else {
      rules[static_cast<std::size_t>(it - ids.begin())].push_back(k);
    }
  }
  return rules;
}

// The rules (indices into penalty_rules()) a path breaks, ascending.
std::vector<int> broken_rules(const PathInfo& p, const std::vector<std::vector<int>>& rules) {
  std::vector<int> out;
  for (std::size_t r = 0; r < rules.size(); ++r) {
    for (const int k : rules[r]) {
      if (p.phi[static_cast<std::size_t>(k)] > 0) {
        out.push_back(static_cast<int>(r));
        break;
      }
    }
  }
  return out;
}

// A weight vector to search and the tasks to search it for (empty: all).
struct CandidateWeight {
  planner::Weights w;
  std::vector<int> tasks;
};

// The best path of each task found so far under the user's cost.
struct BestSoFar {
  std::vector<PathInfo> paths;
  std::vector<double> costs;
  std::vector<bool> found;
};

// Searches each candidate's optimal paths on `jobs` threads and keeps, per task, the path of lowest
// user cost; candidates are merged in their order (ties to the earlier), so the result does not depend
// on the threads. Returns true if some task's best found before improved.
bool search_candidates(const User& user, const Problem& problem, const std::vector<CandidateWeight>& candidates,
                       int jobs, BestSoFar& best) {
  const int n_tasks = problem.num_tasks();
  std::vector<int> all(static_cast<std::size_t>(n_tasks));
  for (int t = 0; t < n_tasks; ++t) all[static_cast<std::size_t>(t)] = t;
  bool improved = false;
  constexpr std::size_t kChunk = 64;  // candidates searched before their results are merged

  for (std::size_t begin = 0; begin < candidates.size(); begin += kChunk) {
    // the chunk's paths and costs, in parallel
    const std::size_t end = std::min(candidates.size(), begin + kChunk);
    std::vector<std::vector<PathInfo>> paths(end - begin);
    std::vector<std::vector<double>> costs(end - begin);
    std::atomic<std::size_t> next{begin};
    std::mutex failed;
    std::exception_ptr error;
    auto work = [&] {
      for (;;) {
        const std::size_t c = next++;
        if (c >= end) break;
        try {
          const CandidateWeight& cw = candidates[c];
          std::vector<PathInfo> found = problem.optimal_paths(cw.tasks.empty() ? all : cw.tasks, cw.w);
          std::vector<double> cost;
          for (const PathInfo& p : found) cost.push_back(*user.cost(p, problem));
          paths[c - begin] = std::move(found);
          costs[c - begin] = std::move(cost);
        } catch (...) {
          std::lock_guard<std::mutex> lock(failed);
          if (!error) error = std::current_exception();
          next = end;
        }
      }
    };
    std::vector<std::thread> threads;
    for (int j = 1; j < std::min<int>(jobs, static_cast<int>(end - begin)); ++j) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    if (error) std::rethrow_exception(error);

    // merged in candidate order
    for (std::size_t c = begin; c < end; ++c) {
      const std::vector<int>& tasks = candidates[c].tasks.empty() ? all : candidates[c].tasks;
      for (std::size_t i = 0; i < tasks.size(); ++i) {
        const auto t = static_cast<std::size_t>(tasks[i]);
        PathInfo& p = paths[c - begin][i];
        const double cost = costs[c - begin][i];
        if (!best.found[t] || cost < best.costs[t]) {
          improved = improved || best.found[t];
          best.found[t] = true;
          best.costs[t] = cost;
          best.paths[t] = std::move(p);
        }
      }
    }
  }
  return improved;
}

}  // namespace

std::vector<PathInfo> user_best_paths(const User& user, const Problem& problem, int jobs, bool* exact) {
  const int d = problem.dim();
  const int n_tasks = problem.num_tasks();
  const planner::Weights* hidden = user.hidden_weights();
  PathInfo probe;
  probe.phi.assign(static_cast<std::size_t>(d), 0);
  APLNAV_DEMAND_MSG(user.simulated() && user.cost(probe, problem), "user_best_paths needs a simulated user with its own cost");
  APLNAV_DEMAND(!hidden || hidden->size() == d);
  const planner::Weights lower = problem.lower(), upper = problem.upper();

  // a linear user inside the bounds: the planner's optimal paths for w*, exact
  const bool inside = hidden && outside_bounds(*hidden, problem).total() == 0;
  if (exact) *exact = user.linear_cost() && inside;
  if (user.linear_cost() && inside) return all_optimal_paths(problem, *hidden, jobs);

  // the user's rewards inside the bounds (l where it has none) and the rules with penalties
  planner::Weights clamped = hidden ? planner::Weights(hidden->cwiseMax(lower).cwiseMin(upper)) : problem.initial_weights();
  planner::Weights rewards_only = planner::Weights::Zero(d);
  for (int k = 0; k < d; ++k) {
    if (!problem.constraints()[static_cast<std::size_t>(k)].penalty) rewards_only[k] = clamped[k];
  }
  const std::vector<std::vector<int>> rules = penalty_rules(problem);
  const auto n_rules = static_cast<int>(rules.size());
  // every penalty at u except the rules of `free` (at 0) and `priced` (per edge at price_s)
  auto keep_rules = [&](const std::vector<int>& free, int priced = -1, double price_s = 0.0) {
    planner::Weights w = rewards_only;
    for (int r = 0; r < n_rules; ++r) {
      const bool is_free = std::find(free.begin(), free.end(), r) != free.end();
      for (const int k : rules[static_cast<std::size_t>(r)]) w[k] = is_free ? 0.0 : r == priced ? price_s : upper[k];
    }
    return w;
  };
  BestSoFar best{std::vector<PathInfo>(static_cast<std::size_t>(n_tasks)), std::vector<double>(static_cast<std::size_t>(n_tasks)),
                 std::vector<bool>(static_cast<std::size_t>(n_tasks), false)};

  // base, initial, rewards or penalties alone, w* spread over edges, every rule kept
  std::vector<CandidateWeight> fixed;
  fixed.push_back({planner::Weights::Zero(d), {}});
  fixed.push_back({problem.initial_weights(), {}});
  planner::Weights rewards_at_l = planner::Weights::Zero(d), penalties_at_u = planner::Weights::Zero(d);
  for (int k = 0; k < d; ++k) {
    if (problem.constraints()[static_cast<std::size_t>(k)].penalty) penalties_at_u[k] = upper[k];
    else rewards_at_l[k] = lower[k];
  }
  fixed.push_back({rewards_at_l, {}});
  fixed.push_back({penalties_at_u, {}});
  if (hidden) {
    for (double m = 1.0; m <= 64.0; m *= 2.0) {
      planner::Weights w = clamped;
      for (int k = 0; k < d; ++k) {
        if (problem.constraints()[static_cast<std::size_t>(k)].penalty) w[k] = std::min(upper[k], clamped[k] / m);
      }
      fixed.push_back({w, {}});
    }
  }
  fixed.push_back({keep_rules({}), {}});

  // each rule free alone (every other penalty at u)
  for (int r = 0; r < n_rules; ++r) fixed.push_back({keep_rules({r}), {}});

  // random linear weights, then w* with each rule's penalties spread over its own number of edges,
  // from a fixed seed
  std::mt19937_64 rng(1);
  for (int s = 0; s < 32; ++s) {
    planner::Weights w = planner::Weights::Zero(d);
    for (int k = 0; k < d; ++k) {
      if (!problem.constraints()[static_cast<std::size_t>(k)].penalty) w[k] = lower[k] * uniform01(rng);
    }
    for (const std::vector<int>& rule : rules) {
      const bool forbidden = uniform01(rng) < 0.5;
      const double per_edge = std::pow(10.0, uniform_real(rng, -1.0, 2.0));
      for (const int k : rule) w[k] = forbidden ? upper[k] : std::min(upper[k], per_edge);
    }
    fixed.push_back({w, {}});
  }
  for (int s = 0; hidden && s < 96; ++s) {
    planner::Weights w = clamped;
    for (const std::vector<int>& rule : rules) {
      const double edges = std::pow(2.0, uniform_real(rng, 0.0, 6.0));
      for (const int k : rule) w[k] = clamped[k] / edges;
    }
    fixed.push_back({w, {}});
  }
  search_candidates(user, problem, fixed, jobs, best);

  // greedy: for the tasks whose best breaks the same rules S, S free, S with one more rule free, and
  // S with one of its rules priced per edge instead of free (to clip it)
  std::set<std::tuple<std::vector<int>, int, double, int>> tried;  // (free, priced, price, task) searched
  for (int t = 0; t < n_tasks; ++t) {
    tried.emplace(std::vector<int>{}, -1, 0.0, t);
    for (int r = 0; r < n_rules; ++r) tried.emplace(std::vector<int>{r}, -1, 0.0, t);
  }
  for (int round = 0; round < 3; ++round) {
    // the tasks grouped by the rules their best paths break
    std::vector<std::vector<int>> sets;
    std::vector<std::vector<int>> tasks_of;
    for (int t = 0; t < n_tasks; ++t) {
      const std::vector<int> broken = broken_rules(best.paths[static_cast<std::size_t>(t)], rules);
      const auto it = std::find(sets.begin(), sets.end(), broken);
      if (it == sets.end()) {
        sets.push_back(broken);
        tasks_of.push_back({t});
      } else {
        tasks_of[static_cast<std::size_t>(it - sets.begin())].push_back(t);
      }
    }

    // the steps of each group, each searched once per task
    std::vector<CandidateWeight> steps;
    auto add_step = [&](std::size_t g, std::vector<int> free, int priced, double price) {
      std::sort(free.begin(), free.end());
      std::vector<int> tasks;
      for (const int t : tasks_of[g]) {
        if (tried.emplace(free, priced, price, t).second) tasks.push_back(t);
      }
      if (!tasks.empty()) steps.push_back({keep_rules(free, priced, price), tasks});
    };
    for (std::size_t g = 0; g < sets.size(); ++g) {
      const std::vector<int>& broken = sets[g];
      add_step(g, broken, -1, 0.0);
      for (int r = 0; r < n_rules; ++r) {
        if (std::find(broken.begin(), broken.end(), r) != broken.end()) continue;
        std::vector<int> more = broken;
        more.push_back(r);
        add_step(g, more, -1, 0.0);
      }
      for (const int r : broken) {
        std::vector<int> rest;
        for (const int x : broken) {
          if (x != r) rest.push_back(x);
        }
        for (const double price : {1.0, 4.0, 16.0}) add_step(g, rest, r, price);
      }
    }
    if (steps.empty() || !search_candidates(user, problem, steps, jobs, best)) break;
  }
  return best.paths;
}

double user_cost_excess(const User& user, const Problem& problem, const std::vector<PathInfo>& paths,
                        const std::vector<PathInfo>& best) {
  APLNAV_DEMAND(paths.size() == best.size());
  if (paths.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t t = 0; t < paths.size(); ++t) {
    const std::optional<double> reference = user.cost(best[t], problem);
    const std::optional<double> c = user.cost(paths[t], problem);
    APLNAV_DEMAND_MSG(reference && c, "user_cost_excess needs a user with its own cost");
    sum += *reference > 0.0 ? *c / *reference - 1.0 : 0.0;
  }
  return sum / static_cast<double>(paths.size());
}

}  // namespace aplnav::learning
