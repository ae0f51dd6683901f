// The learner model of a session (issue 12), its names as flags and session logs spell them, and its
// record in a session header.
//
//  - `feasible` (the default): the paper's hard polytope F (eq. 3); every answer adds its half-space
//    unless that would empty F (then it is set aside, learning/session.h). w_final = argmax 1.w over F.
//  - `bayes`: a posterior over w (learning/posterior.h) under a Boltzmann likelihood with its own beta,
//    kept alongside F. Every answer, consistent or not, updates the posterior; F still takes the rows as
//    for `feasible` (inconsistent ones set aside), so the vertex policies (minvertex, vertexsearch,
//    random) still have a polytope to search and ask exactly the queries they ask with `feasible`, given
//    the same answers. The policies that need a posterior (volume, infogain) use it. The final
//    specification is chosen by FinalRule:
//      - kArgmax ("argmax", the default): the paper's rule over a high-posterior region R instead of F:
//        R = {l <= w <= u, a_m . w <= b_m for every answer m that the best-explaining sample w^ satisfies}
//        (w^ = the sample of highest likelihood, Posterior::best_sample), and w_final = argmax 1.w over R.
//        R contains w^, so it is never empty; the answers w^ contradicts (the ones the posterior takes
//        for noise) are left out, where F leaves out whichever answer came last. With consistent answers
//        w^ satisfies them all, and R = F.
//      - kMean ("mean"): the posterior mean of w.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "learning/posterior.h"

namespace aplnav::learning {

enum class LearnerModel { kFeasible, kBayes };
enum class FinalRule { kArgmax, kMean };

const char* to_string(LearnerModel m);  // "feasible" | "bayes"
const char* to_string(FinalRule r);     // "argmax" | "mean"
// @throws InputError naming `what` (e.g. "--learner") and the names that would be right.
LearnerModel parse_learner_model(const std::string& name, const std::string& what);
FinalRule parse_final_rule(const std::string& name, const std::string& what);

struct LearnerOptions {
  LearnerModel model = LearnerModel::kFeasible;
  PosteriorOptions posterior;                 // bayes only
  FinalRule final_rule = FinalRule::kArgmax;  // bayes only

  bool bayes() const { return model == LearnerModel::kBayes; }
};

// The header's "learner" object: model, beta, final rule, prior and its scale, samples, moves, and the
// tempering's ESS target and stage limit. Headers of the default (feasible) learner do not have one.
nlohmann::json learner_json(const LearnerOptions& options);
// Reads it back; `where` names the header in messages.
// @throws InputError naming the field for a missing or mistyped one.
LearnerOptions learner_from_json(const nlohmann::json& record, const std::string& where);

}  // namespace aplnav::learning
