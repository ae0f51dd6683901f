// The registry of query policies (see policy.h): the one table of the built-in policies, read by
// make_policy() and policy_names(). An explicit table rather than self-registering static objects,
// which a static library drops when nothing else in their file is referenced.
#include <memory>

#include "learning/name_list.h"
#include "learning/policy.h"
#include "worlds/errors.h"

namespace aplnav::learning {

// the factories, each defined in the policy's own file
std::unique_ptr<Policy> make_minvertex_policy(const PolicyOptions& options);     // policy_minvertex.cc
std::unique_ptr<Policy> make_vertexsearch_policy(const PolicyOptions& options);  // policy_vertexsearch.cc
std::unique_ptr<Policy> make_random_policy(const PolicyOptions& options);        // policy_random.cc
std::unique_ptr<Policy> make_maxregret_policy(const PolicyOptions& options);     // policy_maxregret.cc
std::unique_ptr<Policy> make_volume_policy(const PolicyOptions& options);        // policy_volume.cc
std::unique_ptr<Policy> make_infogain_policy(const PolicyOptions& options);      // policy_infogain.cc

namespace {

struct PolicyEntry {
  const char* name;
  std::unique_ptr<Policy> (*make)(const PolicyOptions& options);
};

// one line per policy; the first is the default of PolicyOptions
constexpr PolicyEntry kPolicies[] = {
    {"minvertex", &make_minvertex_policy},
    {"vertexsearch", &make_vertexsearch_policy},
    {"random", &make_random_policy},
    {"maxregret", &make_maxregret_policy},
    {"volume", &make_volume_policy},
    {"infogain", &make_infogain_policy},
};

const PolicyEntry* find_policy(const std::string& name) {
  for (const PolicyEntry& e : kPolicies) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

}  // namespace

std::vector<std::string> policy_names() {
  std::vector<std::string> names;
  for (const PolicyEntry& e : kPolicies) names.emplace_back(e.name);
  return names;
}

std::string checked_policy_name(const std::string& name) {
  if (!find_policy(name)) throw InputError("unknown policy '" + name + "'; use " + name_list(policy_names()));
  return name;
}

bool policy_needs_posterior(const std::string& name) {
  PolicyOptions o;
  o.name = name;
  return make_policy(o)->needs_posterior();
}

bool policy_scores(const std::string& name) {
  PolicyOptions o;
  o.name = name;
  return make_policy(o)->scores();
}

std::unique_ptr<Policy> make_policy(const PolicyOptions& options) {
  const PolicyEntry* e = find_policy(checked_policy_name(options.name));
  std::unique_ptr<Policy> policy = e->make(options);
  APLNAV_DEMAND_MSG(policy && policy->name() == e->name,
                    std::string("the factory of policy '") + e->name + "' makes another policy");
  return policy;
}

}  // namespace aplnav::learning
