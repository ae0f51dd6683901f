// The learner model's names and header record (see learner.h).
#include "learning/learner.h"

#include "worlds/errors.h"

namespace aplnav::learning {

const char* to_string(LearnerModel m) { return m == LearnerModel::kFeasible ? "feasible" : "bayes"; }
const char* to_string(FinalRule r) { return r == FinalRule::kArgmax ? "argmax" : "mean"; }

LearnerModel parse_learner_model(const std::string& name, const std::string& what) {
  if (name == "feasible") return LearnerModel::kFeasible;
  if (name == "bayes") return LearnerModel::kBayes;
  throw InputError(what + " " + name + ": expected feasible (the paper's hard polytope) or bayes (a posterior "
                   "over the weights under a Boltzmann likelihood)");
}

FinalRule parse_final_rule(const std::string& name, const std::string& what) {
  if (name == "argmax") return FinalRule::kArgmax;
  if (name == "mean") return FinalRule::kMean;
  throw InputError(what + " " + name + ": expected argmax (the paper's argmax 1.w over the answers the "
                   "best-explaining sample agrees with) or mean (the posterior mean)");
}

nlohmann::json learner_json(const LearnerOptions& o) {
  const PosteriorOptions& p = o.posterior;
  return {{"model", to_string(o.model)},
          {"beta", p.beta},
          {"final", to_string(o.final_rule)},
          {"prior", to_string(p.prior)},
          {"penalty_scale_s", p.penalty_scale_s},
          {"samples", p.samples},
          {"moves", p.moves},
          {"ess_target", p.ess_target},
          {"max_stages", p.max_stages}};
}

LearnerOptions learner_from_json(const nlohmann::json& r, const std::string& where) {
  if (!r.is_object()) throw InputError(where + ": \"learner\" is not an object");
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!r.contains(key)) throw InputError(where + ": learner." + key + " is missing");
    return r[key];
  };
  auto text = [&](const char* key) {
    const nlohmann::json& v = need(key);
    if (!v.is_string()) throw InputError(where + ": learner." + key + " is not text");
    return v.get<std::string>();
  };
  auto number = [&](const char* key) {
    const nlohmann::json& v = need(key);
    if (!v.is_number()) throw InputError(where + ": learner." + key + " is not a number");
    return v.get<double>();
  };
  auto integer = [&](const char* key) {
    const nlohmann::json& v = need(key);
    if (!v.is_number_integer()) throw InputError(where + ": learner." + key + " is not an integer");
    return v.get<int>();
  };
  LearnerOptions o;
  o.model = parse_learner_model(text("model"), where + ": learner.model");
  o.final_rule = parse_final_rule(text("final"), where + ": learner.final");
  o.posterior.beta = number("beta");
  o.posterior.prior = parse_prior(text("prior"), where + ": learner.prior");
  o.posterior.penalty_scale_s = number("penalty_scale_s");
  o.posterior.samples = integer("samples");
  o.posterior.moves = integer("moves");
  o.posterior.ess_target = number("ess_target");
  o.posterior.max_stages = integer("max_stages");
  return o;
}

}  // namespace aplnav::learning
