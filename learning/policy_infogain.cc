// The infogain policy: the query of largest mutual information between the answer and w (Biyik, Palan,
// Landolfi, Losey, Sadigh 2019, "Asking easy questions: a user-friendly approach to active reward
// learning", CoRL), with the Bayesian learner's posterior (see policy.h).
//
// Biyik et al. maximise I(q; w | Q) = H(q | Q) - E_w H(q | w, Q), estimated from M posterior samples as
// (1/M) sum_q sum_s P(q | w_s) log2(M P(q | w_s) / sum_s' P(q | w_s')). With p_s = P(alternative | w_s)
// that is H(mean_s p_s) - mean_s H(p_s) in bits (QueryPrediction::info_gain_bits; tested equal to the
// paper's form). Unlike volume removal it is 0 for a query whose answer is a coin flip for every w: the
// first term rewards uncertainty about the answer, the second penalises questions the user finds hard.
// Open choices:
//  - Only strict preferences: the paper also lets the user answer "about equal"; this testbed's users
//    choose one path, so the query has the two answers of eq. 2.
//  - The user model of the score is the learner's Boltzmann likelihood with the learner's beta (the paper
//    learns with the same model it scores with); the posterior's samples are fixed per query selection
//    (learning/posterior.h seeds them from the session's seed), so the estimate's small-sample bias is
//    the same for every candidate and every run.
//  - No stopping rule: the paper may stop when the best gain falls below a cost of asking; sessions here
//    stop at their budget or when no candidate is new.
// Candidates and the choice between tasks: scored_candidates (policy_scored.cc) and MaxScore.
#include <memory>

#include "learning/policy.h"

namespace aplnav::learning {
namespace {

class InfoGainPolicy : public Policy {
 public:
  explicit InfoGainPolicy(const PolicyOptions& options) : Policy(options), candidates_(options.candidates) {}
  std::string name() const override { return "infogain"; }
  bool needs_posterior() const override { return true; }
  bool scores() const override { return true; }

 private:
  std::vector<Candidate> propose_in(FeasibleSpace& space, LpCache& cache, const TaskView& task, const PathFn& path_of,
                                    std::uint64_t /*seed*/, PolicyStats* stats) const override {
    return scored_candidates(space, cache, task, path_of, k(), i_max(), candidates_,
                             [](const QueryPrediction& q) { return q.info_gain_bits; }, stats);
  }

  int candidates_;
};

}  // namespace

// The factory policy_registry.cc lists.
std::unique_ptr<Policy> make_infogain_policy(const PolicyOptions& options) {
  return std::make_unique<InfoGainPolicy>(options);
}

}  // namespace aplnav::learning
