// Reading the final specification back from a session log.
#include "learning/final_spec.h"

#include "learning/session_log.h"
#include "worlds/input_error.h"

namespace aplnav::learning {

std::string FinalSpecification::rules_yaml() const {
  return context.is_object() && context.contains("rules_yaml") && context["rules_yaml"].is_string()
             ? context["rules_yaml"].get<std::string>()
             : std::string();
}

std::string FinalSpecification::world() const {
  return context.is_object() && context.contains("world") && context["world"].is_string()
             ? context["world"].get<std::string>()
             : std::string();
}

FinalSpecification read_final_specification(const std::string& log_path) {
  const std::vector<nlohmann::json> records = read_log(log_path, /*repair=*/false);
  const nlohmann::json header = read_log_header(log_path);
  FinalSpecification spec;
  spec.log_path = log_path;
  spec.context = header.value("context", nlohmann::json::object());

  // constraint ids from the header
  const auto constraints = header.find("constraints");
  if (constraints == header.end() || !constraints->is_array()) {
    throw InputError("session log " + log_path + ":1: the header lists no constraints");
  }
  for (const auto& c : *constraints) {
    if (!c.is_object() || !c.contains("id") || !c["id"].is_string()) {
      throw InputError("session log " + log_path + ":1: a constraint of the header has no id");
    }
    spec.constraint_ids.push_back(c["id"].get<std::string>());
  }

  // the last final record
  const nlohmann::json* final_record = nullptr;
  for (const auto& r : records) {
    if (r.value("type", "") == "final") final_record = &r;
  }
  if (!final_record) {
    throw InputError("session log " + log_path +
                     ": has no final record: the session did not finish; finish it with `aplnav learn --resume " +
                     log_path + "` first");
  }
  const auto w = final_record->find("w_final");
  if (w == final_record->end() || !w->is_array() || w->size() != spec.constraint_ids.size()) {
    throw InputError("session log " + log_path + ": the final record's w_final does not hold one weight per constraint (" +
                     std::to_string(spec.constraint_ids.size()) + ")");
  }
  spec.w_final.resize(static_cast<Eigen::Index>(w->size()));
  for (std::size_t k = 0; k < w->size(); ++k) {
    if (!(*w)[k].is_number()) {
      throw InputError("session log " + log_path + ": w_final[" + std::to_string(k) + "] is not a number");
    }
    spec.w_final[static_cast<Eigen::Index>(k)] = (*w)[k].get<double>();
  }
  spec.iterations = final_record->value("iterations", 0);
  spec.converged = final_record->value("converged", false);
  return spec;
}

Eigen::VectorXd final_weights_for(const FinalSpecification& spec, const planner::ConstraintSet& constraints) {
  if (static_cast<int>(spec.constraint_ids.size()) != constraints.size()) {
    throw InputError("session log " + spec.log_path + " was learned on " + std::to_string(spec.constraint_ids.size()) +
                     " constraints, these rules give " + std::to_string(constraints.size()) +
                     "; use the rules and lattice of that session");
  }
  Eigen::VectorXd w(constraints.size());
  for (int k = 0; k < constraints.size(); ++k) {
    if (constraints[k].id != spec.constraint_ids[static_cast<std::size_t>(k)]) {
      throw InputError("session log " + spec.log_path + ": constraint " + std::to_string(k + 1) + " is '" +
                       spec.constraint_ids[static_cast<std::size_t>(k)] + "' there but '" + constraints[k].id +
                       "' here; use the rules of that session");
    }
    w[k] = spec.w_final[k];
  }
  return w;
}

}  // namespace aplnav::learning
