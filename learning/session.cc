// A learning session (see session.h).
#include "learning/session.h"

#include <algorithm>
#include <exception>
#include <thread>

#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {

const char* to_string(Choice c) { return c == Choice::kBest ? "best" : "alternative"; }

std::vector<PathInfo> all_optimal_paths(const Problem& problem, const planner::Weights& w, int jobs) {
  const int n = problem.num_tasks();
  std::vector<PathInfo> out(static_cast<std::size_t>(n));
  jobs = std::max(1, std::min(jobs, n));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(jobs));
  auto work = [&](int worker) {
    try {
      std::vector<int> mine;
      for (int t = worker; t < n; t += jobs) mine.push_back(t);
      std::vector<PathInfo> paths = problem.optimal_paths(mine, w);
      for (std::size_t j = 0; j < mine.size(); ++j) out[static_cast<std::size_t>(mine[j])] = std::move(paths[j]);
    } catch (...) {
      errors[static_cast<std::size_t>(worker)] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int worker = 1; worker < jobs; ++worker) threads.emplace_back(work, worker);
  work(0);
  for (std::thread& t : threads) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return out;
}

void check_session_options(const SessionOptions& o) {
  const std::string& policy = checked_policy_name(o.policy.name);
  if (policy_needs_posterior(policy) && !o.learner.bayes()) {
    throw InputError("policy " + policy + " needs a posterior over the weights: use --learner bayes with it, or a "
                     "policy that works on the feasible space (minvertex, vertexsearch, random)");
  }
  if (o.task_choice && o.task_choice->name() == MaxScore::kName && !policy_scores(policy)) {
    throw InputError("task choice " + std::string(MaxScore::kName) + " chooses by the policy's score, and policy " +
                     policy + " gives none; use volume or infogain with it, or the paper's " + MaxTimeSaving::kName);
  }
}

std::shared_ptr<const TaskChoice> effective_task_choice(const SessionOptions& o) {
  if (o.task_choice) return o.task_choice;
  if (policy_scores(o.policy.name)) return make_task_choice(MaxScore::kName);
  return nullptr;
}

Session::Session(const Problem& problem, SessionOptions options)
    : problem_(problem),
      options_(options),
      space_(problem.lower(), problem.upper()),
      w0_(problem.initial_weights()),
      rng_(options.seed) {
  if (options_.iterations < 0) throw InputError("session: --iterations must be >= 0, not " + std::to_string(options_.iterations));
  if (options_.policy.k < 1) throw InputError("session: k must be >= 1, not " + std::to_string(options_.policy.k));
  check_session_options(options_);
  options_.task_choice = effective_task_choice(options_);

  // the bayes learner's prior samples, from the session's seed only
  if (options_.learner.bayes()) {
    posterior_.emplace(problem_.lower(), problem_.upper(), options_.learner.posterior,
                       derive_seed(options_.seed, kPosteriorStream));
  }

  // P^0 of every task: optimal for w^0, which is a corner of the box
  const std::vector<PathInfo> initial = all_optimal_paths(problem_, w0_, options_.jobs);
  const Vertex corner = problem_.dim() > 0 ? space_.box_corner(w0_) : Vertex{};
  tasks_.resize(initial.size());
  for (std::size_t t = 0; t < initial.size(); ++t) {
    tasks_[t].best = initial[t];
    tasks_[t].best_weight = corner;
    tasks_[t].shown.push_back(initial[t]);
  }
  if (problem_.dim() == 0 || tasks_.empty()) converged_ = true;
}

std::optional<Query> Session::next_query() {
  APLNAV_DEMAND(!done() && !pending_);
  SelectionOptions sel;
  sel.policy = options_.policy;
  sel.task_choice = options_.task_choice;
  sel.sample = options_.sample;
  sel.jobs = options_.jobs;
  sel.posterior = posterior();
  const std::uint64_t iteration_seed = derive_seed(options_.seed, 1000003ull + static_cast<std::uint64_t>(answered_));
  std::optional<QueryChoice> choice = select_query(problem_, space_, tasks_, sel, rng_, iteration_seed);
  if (!choice) {
    converged_ = true;
    return std::nullopt;
  }
  Query q;
  q.iteration = answered_;
  q.task = choice->task;
  q.best = tasks_[static_cast<std::size_t>(choice->task)].best;
  q.alternative = std::move(choice->alternative.path);
  q.alternative_weight = std::move(choice->alternative.vertex);
  q.time_saving_s = choice->time_saving_s;
  q.evaluated = std::move(choice->evaluated);
  q.widened = choice->widened;
  q.stats = choice->stats;
  if (posterior_) q.prediction = posterior_->predict(q.best, q.alternative);
  pending_ = q;
  return q;
}

AnswerOutcome Session::answer(Choice choice) {
  APLNAV_DEMAND(pending_.has_value());
  Query q = std::move(*pending_);
  pending_.reset();
  TaskState& task = tasks_[static_cast<std::size_t>(q.task)];

  // eq. 2: the preferred path P^i gives (phi^i - phi^j) . w <= t^j - t^i
  const bool take = choice == Choice::kAlternative;
  const PathInfo& preferred = take ? q.alternative : q.best;
  const PathInfo& other = take ? q.best : q.alternative;
  AnswerOutcome out;
  out.accepted = take;
  out.halfspace.a = phi_vector(preferred) - phi_vector(other);
  out.halfspace.b = other.time_s - preferred.time_s;

  // join F, or set aside when it would empty F, or leave no weight that holds it and the kept answers
  // strictly (F pinned to a hyperplane where two answers' paths tie; see maximize_strict)
  if (!space_.admits_strictly(out.halfspace) || !space_.add(out.halfspace)) {
    out.inconsistent = true;
    set_aside_.push_back(out.halfspace);
  }
  // the posterior takes every answer as one more factor
  if (posterior_) out.posterior = posterior_->add(out.halfspace, options_.jobs);

  // the task's record: asked, shown, and the best path it has now
  ++task.times_asked;
  task.shown.push_back(q.alternative);
  if (take) {
    ++task.times_accepted;
    ++accepted_;
    task.best = std::move(q.alternative);
    task.best_weight = std::move(q.alternative_weight);
  }
  ++answered_;
  return out;
}

planner::Weights Session::final_weights() {
  if (problem_.dim() == 0) return planner::Weights();
  if (posterior_) return bayes_final().w;
  // strictly inside every kept answer's half-space (see FeasibleSpace::maximize_strict)
  const std::optional<StrictMaximum> v = space_.maximize_strict(Eigen::VectorXd::Ones(problem_.dim()));
  if (!v) APLNAV_FAIL("session: the LP for w_final = argmax 1.w failed");
  final_not_strict_ = static_cast<int>(v->not_strict.size());
  return v->vertex.w;
}

BayesFinal Session::bayes_final() {
  APLNAV_DEMAND(posterior_.has_value());
  BayesFinal out;
  if (problem_.dim() == 0) return out;
  if (options_.learner.final_rule == FinalRule::kMean) {
    out.w = posterior_->mean();
    return out;
  }

  // R: the box and the answers the best-explaining sample agrees with
  out.best_sample = posterior_->best_sample();
  const planner::Weights w_hat = posterior_->sample(out.best_sample);
  std::vector<HalfSpace> rows;
  for (const HalfSpace& h : posterior_->answers()) {
    if (h.a.dot(w_hat) <= h.b) rows.push_back(h);
  }
  out.answers_kept = static_cast<int>(rows.size());

  // argmax 1.w over R, every row held strictly (see FeasibleSpace::maximize_strict); should the LP fail
  // on numerics, R built row by row (each row kept only if R stays non-empty) instead
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(problem_.dim());
  const FeasibleSpace region(problem_.lower(), problem_.upper(), rows);
  std::optional<StrictMaximum> v = region.maximize_strict(ones);
  if (!v) {
    FeasibleSpace careful(problem_.lower(), problem_.upper());
    out.answers_kept = 0;
    for (const HalfSpace& h : rows) out.answers_kept += careful.add(h);
    v = careful.maximize_strict(ones);
  }
  if (!v) APLNAV_FAIL("session: the LP for argmax 1.w over the posterior's region failed");
  final_not_strict_ = static_cast<int>(v->not_strict.size());
  out.w = v->vertex.w;
  return out;
}

double Session::feasible_width() {
  // c_k = 1 / (u_k - l_k) over the free weights
  const planner::Weights lo = problem_.lower(), hi = problem_.upper();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem_.dim());
  int free = 0;
  for (int k = 0; k < problem_.dim(); ++k) {
    if (hi[k] > lo[k]) {
      c[k] = 1.0 / (hi[k] - lo[k]);
      ++free;
    }
  }
  if (free == 0) return 0.0;

  // the two extremes of c.w over F
  const std::optional<Vertex> top = space_.maximize(c), bottom = space_.minimize(c);
  if (!top || !bottom) APLNAV_FAIL("session: an LP for the width of F failed");
  return std::max(0.0, c.dot(top->w) - c.dot(bottom->w)) / free;
}

double Session::remaining_size() { return posterior_ ? posterior_->spread() : feasible_width(); }

double Session::alpha_all() const { return answered_ == 0 ? 0.0 : static_cast<double>(accepted_) / answered_; }

double Session::alpha_tasks() const {
  int asked = 0, accepted = 0;
  for (const TaskState& t : tasks_) {
    asked += t.times_asked > 0;
    accepted += t.times_accepted > 0;
  }
  return asked == 0 ? 0.0 : static_cast<double>(accepted) / asked;
}

}  // namespace aplnav::learning
