// The final specification of a finished learning session (section 4.2.3: w_final = argmax 1.w over
// the final feasible space), read back from its session log for the commands that use it
// (`--weights final:LOG` in aplnav sim, teleop analysis, pictures).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "planner/constraints.h"

namespace aplnav::learning {

struct FinalSpecification {
  std::string log_path;
  std::vector<std::string> constraint_ids;  // in the session's order
  Eigen::VectorXd w_final;                  // one weight per constraint [s]
  nlohmann::json context;  // the header's context: world, rules, rules_yaml, lattice, ... (may be empty)
  int iterations = 0;
  bool converged = false;

  // The rules text the session learned on ("" if the header does not keep it).
  std::string rules_yaml() const;
  // The absolute world path the session ran on ("" if the header does not keep it).
  std::string world() const;
};

// Reads the header and the final record of a session log.
// @throws InputError naming the log if it cannot be read, is not a session log, or has no final record
//   yet (an interrupted session: finish it with `aplnav learn --resume LOG` first).
FinalSpecification read_final_specification(const std::string& log_path);

// w_final as a weight vector of `constraints`, matched by constraint id.
// @throws InputError if the ids differ (the log was learned on other rules or another graph), naming
//   the first id that does not match.
Eigen::VectorXd final_weights_for(const FinalSpecification& spec, const planner::ConstraintSet& constraints);

}  // namespace aplnav::learning
