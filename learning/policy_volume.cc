// The volume policy: volume removal (Sadigh, Dragan, Sastry, Seshia 2017, "Active preference-based
// learning of reward functions", RSS), with the Bayesian learner's posterior (see policy.h).
//
// Sadigh et al. choose the query that maximises the volume of the belief the least favourable answer
// removes, max_Q min{E_w[1 - P(A | w)], E_w[1 - P(B | w)]}, estimated from posterior samples. With
// P(alternative | w) = sigma(beta (C_w(best) - C_w(alternative))) and p = its mean over the M samples,
// the score of a query is min(p, 1 - p) (QueryPrediction::volume). Open choices:
//  - The likelihood. The paper uses f(w) = min(1, exp(I w . psi)) for tractability; here it is the
//    Boltzmann likelihood the learner updates with, so the score and the posterior agree.
//  - min over answers (the paper's robust form) rather than the expectation E_q E_w[1 - P(q | w)]
//    = 2 p (1 - p) that later papers write: both are 1/2 - a monotone function of |p - 1/2|, so they rank
//    queries identically; only the logged score differs.
//  - The known failure (Biyik et al. 2019): the maximum p = 1/2 is reached by queries whose answer is a
//    coin flip for every w, which teach nothing. Exact ties are never candidates (policy_scored.cc);
//    near-ties are not filtered but counted (PolicyStats::near_ties, and the query record's prediction).
// Candidates and the choice between tasks: scored_candidates (policy_scored.cc) and MaxScore.
#include <memory>

#include "learning/policy.h"

namespace aplnav::learning {
namespace {

class VolumePolicy : public Policy {
 public:
  explicit VolumePolicy(const PolicyOptions& options) : Policy(options), candidates_(options.candidates) {}
  std::string name() const override { return "volume"; }
  bool needs_posterior() const override { return true; }
  bool scores() const override { return true; }

 private:
  std::vector<Candidate> propose_in(FeasibleSpace& space, LpCache& cache, const TaskView& task, const PathFn& path_of,
                                    std::uint64_t /*seed*/, PolicyStats* stats) const override {
    return scored_candidates(space, cache, task, path_of, k(), i_max(), candidates_,
                             [](const QueryPrediction& q) { return q.volume; }, stats);
  }

  int candidates_;
};

}  // namespace

// The factory policy_registry.cc lists.
std::unique_ptr<Policy> make_volume_policy(const PolicyOptions& options) { return std::make_unique<VolumePolicy>(options); }

}  // namespace aplnav::learning
