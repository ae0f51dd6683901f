// Shards of studies and comparisons, and their merge (see shards.h).
#include "learning/shards.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "learning/learner.h"
#include "learning/query_selection.h"
#include "learning/report.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "aplnav-shard/1";

std::string absolute_or_empty(const std::string& path) {
  return path.empty() ? std::string() : fs::absolute(path).lexically_normal().string();
}

json lattice_json(const planner::LatticeOptions& l) {
  json j = {{"spacing_m", l.spacing_m}, {"robot_radius_m", l.robot_radius_m}, {"v_max_mps", l.v_max_mps},
            {"connectivity", l.connectivity}};
  // only when set, so that shards of the default scenario stay as they were
  if (l.snap_tolerance_m > 0.0) j["snap_tolerance_m"] = l.snap_tolerance_m;
  return j;
}

planner::LatticeOptions lattice_from(const json& j) {
  planner::LatticeOptions l;
  l.spacing_m = j.at("spacing_m");
  l.robot_radius_m = j.at("robot_radius_m");
  l.v_max_mps = j.at("v_max_mps");
  l.connectivity = j.at("connectivity");
  if (j.contains("snap_tolerance_m")) l.snap_tolerance_m = j.at("snap_tolerance_m");
  return l;
}

json session_json(const SessionOptions& o) {
  return {{"policy", {{"name", o.policy.name}, {"k", o.policy.k}, {"i_max", o.policy.i_max},
                      {"candidates", o.policy.candidates}}},
          {"task_choice", o.task_choice ? json(o.task_choice->name()) : json()},
          {"learner", learner_json(o.learner)},
          {"iterations", o.iterations},
          {"sample", o.sample},
          {"seed", std::to_string(o.seed)},
          {"diagnostics", o.diagnostics}};
}

SessionOptions session_from(const json& j) {
  SessionOptions o;
  const json& p = j.at("policy");
  o.policy.name = p.at("name");
  o.policy.k = p.at("k");
  o.policy.i_max = p.at("i_max");
  o.policy.candidates = p.at("candidates");
  if (!j.at("task_choice").is_null()) o.task_choice = make_task_choice(j.at("task_choice"));
  o.learner = learner_from_json(j.at("learner"), "shard.json");
  o.iterations = j.at("iterations");
  o.sample = j.at("sample");
  o.seed = std::stoull(j.at("seed").get<std::string>());
  o.diagnostics = j.at("diagnostics");
  return o;
}

// The first place where two JSON values differ, as a path ("config.session.iterations: 20 vs 4").
std::string difference(const json& a, const json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
      if (!a.contains(k) || !b.contains(k) || a.at(k) != b.at(k))
        return difference(a.value(k, json()), b.value(k, json()), at + "." + k);
    }
  }
  return at + ": " + a.dump() + " vs " + b.dump();
}

struct Manifest {
  std::string dir;
  json config;
  int shard = 0;
  int of = 1;
  std::vector<std::string> units;
};

Manifest read_manifest(const std::string& dir, const std::string& kind) {
  const fs::path path = fs::path(dir) / "shard.json";
  std::ifstream in(path);
  if (!in) {
    throw InputError("merge: " + dir + " has no shard.json; give the folders written by aplnav " + kind +
                     " --shard I/N");
  }
  std::stringstream text;
  text << in.rdbuf();
  Manifest m;
  m.dir = dir;
  try {
    const json j = json::parse(text.str());
    if (j.value("format", std::string()) != kFormat)
      throw InputError("merge: " + path.string() + ": not an aplnav shard manifest (format " + kFormat + ")");
    if (j.at("kind") != kind) {
      throw InputError("merge: " + path.string() + " is a shard of aplnav " + j.at("kind").get<std::string>() +
                       ", not of aplnav " + kind);
    }
    m.config = j.at("config");
    m.shard = j.at("shard");
    m.of = j.at("of");
    m.units = j.at("units").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw InputError("merge: " + path.string() + ": not a readable shard manifest (" + e.what() + ")");
  }
  return m;
}

void write_manifest(const std::string& out_dir, const std::string& kind, const json& config, const Shard& shard,
                    const std::vector<std::string>& units) {
  const json j = {{"format", kFormat}, {"kind", kind}, {"config", config},
                  {"shard", shard.index}, {"of", shard.count}, {"units", units}};
  write_file_atomic((fs::path(out_dir) / "shard.json").string(), j.dump(1) + "\n");
}

// Checks the shards against each other and against the units the whole run has; copies every unit's
// log, and the files `extra` names for it, into out_dir.
void check_and_copy(const std::vector<Manifest>& shards, const std::vector<std::string>& expected,
                    const std::function<std::vector<std::string>(const std::string&)>& extra,
                    const std::string& out_dir) {
  if (shards.empty()) throw InputError("merge: give at least one shard folder");
  const Manifest& first = shards.front();
  std::map<int, std::string> indices;
  for (const Manifest& m : shards) {
    if (m.config != first.config) {
      throw InputError("merge: " + m.dir + " was run with another configuration than " + first.dir + " (" +
                       difference(first.config, m.config, "config") + ")");
    }
    if (m.of != first.of) {
      throw InputError("merge: " + m.dir + " is a shard of " + std::to_string(m.of) + ", " + first.dir + " of " +
                       std::to_string(first.of));
    }
    if (!indices.emplace(m.shard, m.dir).second) {
      throw InputError("merge: shard " + std::to_string(m.shard) + "/" + std::to_string(m.of) + " given twice (" +
                       indices[m.shard] + " and " + m.dir + ")");
    }
  }
  std::map<std::string, std::string> owner;  // unit -> shard folder
  for (const Manifest& m : shards) {
    for (const std::string& u : m.units) {
      const auto [it, fresh] = owner.emplace(u, m.dir);
      if (!fresh) throw InputError("merge: " + u + " is in two shards (" + it->second + " and " + m.dir + ")");
    }
  }
  std::vector<std::string> missing;
  for (const std::string& u : expected) {
    if (!owner.count(u)) missing.push_back(u);
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 5; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 5) list += " and " + std::to_string(missing.size() - 5) + " more";
    std::string absent;
    for (int i = 0; i < first.of; ++i) {
      if (!indices.count(i)) absent += (absent.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(first.of);
    }
    throw InputError("merge: " + std::to_string(missing.size()) + " of " + std::to_string(expected.size()) +
                     " sessions are in no shard given: " + list +
                     (absent.empty() ? std::string() : " (shards not given: " + absent + ")"));
  }
  const std::set<std::string> whole(expected.begin(), expected.end());
  for (const auto& [u, dir] : owner) {
    if (!whole.count(u)) throw InputError("merge: " + dir + " holds " + u + ", which is not part of this run");
  }
  // the logs and rules, into the output folder
  for (const auto& [u, dir] : owner) {
    std::vector<std::string> files{u};
    for (const std::string& f : extra(u)) files.push_back(f);
    for (const std::string& f : files) {
      const fs::path from = fs::path(dir) / f, to = fs::path(out_dir) / f;
      std::error_code ec;
      if (!fs::exists(from, ec)) throw InputError("merge: " + from.string() + " is missing (shard.json lists it)");
      if (fs::exists(to, ec) && fs::equivalent(from, to, ec)) continue;
      fs::create_directories(to.parent_path(), ec);
      fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
      if (ec) throw InputError("merge: cannot copy " + from.string() + " to " + to.string() + ": " + ec.message());
    }
  }
}

std::string study_unit(int index) { return "logs/" + participant_name(index) + ".jsonl"; }

}  // namespace

json study_config_json(const StudyOptions& o) {
  return {{"world", absolute_or_empty(o.world_path)},
          {"lattice", lattice_json(o.lattice)},
          {"eps", o.eps},
          {"participants", o.participants},
          {"session", session_json(o.session)},
          {"user", o.user},
          {"beta", o.beta},
          {"user_params", {{"minor_edges", o.user_params.minor_edges},
                           {"protect_above_s", o.user_params.protect_above_s},
                           {"protected_cost_s", o.user_params.protected_cost_s}}},
          {"global_metrics", o.global_metrics}};
}

StudyOptions study_options_from_config(const json& c) {
  StudyOptions o;
  try {
    o.world_path = c.at("world");
    o.lattice = lattice_from(c.at("lattice"));
    o.eps = c.at("eps");
    o.participants = c.at("participants");
    o.session = session_from(c.at("session"));
    o.user = c.at("user");
    o.beta = c.at("beta");
    const json& p = c.at("user_params");
    o.user_params.minor_edges = p.at("minor_edges");
    o.user_params.protect_above_s = p.at("protect_above_s");
    o.user_params.protected_cost_s = p.at("protected_cost_s");
    o.global_metrics = c.at("global_metrics");
  } catch (const json::exception& e) {
    throw InputError(std::string("shard.json: not a study's configuration (") + e.what() + ")");
  }
  return o;
}

json compare_config_json(const CompareOptions& o) {
  return {{"world", absolute_or_empty(o.world_path)},
          {"lattice", lattice_json(o.lattice)},
          {"eps", o.eps},
          {"policies", o.policies},
          {"learners", o.learners},
          {"users", o.users},
          {"participants", o.participants},
          {"seeds", o.seeds},
          {"seed", std::to_string(o.seed)},
          {"session", session_json(o.session)},
          {"beta", o.beta},
          {"reference", o.reference},
          {"global_metrics", o.global_metrics}};
}

CompareOptions compare_options_from_config(const json& c) {
  CompareOptions o;
  try {
    o.world_path = c.at("world");
    o.lattice = lattice_from(c.at("lattice"));
    o.eps = c.at("eps");
    o.policies = c.at("policies").get<std::vector<std::string>>();
    o.learners = c.at("learners").get<std::vector<std::string>>();
    o.users = c.at("users").get<std::vector<std::string>>();
    o.participants = c.at("participants");
    o.seeds = c.at("seeds");
    o.seed = std::stoull(c.at("seed").get<std::string>());
    o.session = session_from(c.at("session"));
    o.beta = c.at("beta");
    o.reference = c.at("reference");
    o.global_metrics = c.at("global_metrics");
  } catch (const json::exception& e) {
    throw InputError(std::string("shard.json: not a comparison's configuration (") + e.what() + ")");
  }
  return o;
}

void write_study_shard_manifest(const StudyOptions& o, const std::vector<int>& indices) {
  std::vector<std::string> units;
  for (const int i : indices) units.push_back(study_unit(i));
  write_manifest(o.out_dir, "study", study_config_json(o), o.shard, units);
}

void write_compare_shard_manifest(const CompareOptions& o, const std::vector<std::string>& units) {
  write_manifest(o.out_dir, "compare", compare_config_json(o), o.shard, units);
}

StudyResult merge_study(const std::string& out_dir, const std::vector<std::string>& shard_dirs, int jobs, bool plots,
                        const std::function<void(const std::string&)>& progress) {
  if (out_dir.empty()) throw InputError("study merge: give the output folder");
  std::vector<Manifest> shards;
  for (const std::string& d : shard_dirs) shards.push_back(read_manifest(d, "study"));
  if (shards.empty()) throw InputError("study merge: give at least one shard folder");
  StudyOptions o = study_options_from_config(shards.front().config);
  std::vector<std::string> expected;
  for (int i = 0; i < o.participants; ++i) expected.push_back(study_unit(i));
  fs::create_directories(out_dir);
  check_and_copy(shards, expected, [](const std::string& unit) {
    // logs/pNN.jsonl -> rules/pNN.yaml
    const std::string name = fs::path(unit).stem().string();
    return std::vector<std::string>{"rules/" + name + ".yaml"};
  }, out_dir);
  o.out_dir = out_dir;
  o.jobs = jobs;
  o.plots = plots;
  o.ended_only = true;
  return run_study(o, progress);
}

CompareResult merge_compare(const std::string& out_dir, const std::vector<std::string>& shard_dirs, int jobs,
                            bool plots, const std::function<void(const std::string&)>& progress) {
  if (out_dir.empty()) throw InputError("compare merge: give the output folder");
  std::vector<Manifest> shards;
  for (const std::string& d : shard_dirs) shards.push_back(read_manifest(d, "compare"));
  if (shards.empty()) throw InputError("compare merge: give at least one shard folder");
  CompareOptions o = compare_options_from_config(shards.front().config);
  const std::vector<Arm> arms = compare_arms(o);
  std::vector<std::string> expected;
  for (int s = 0; s < o.seeds; ++s) {
    for (int p = 0; p < o.participants; ++p) {
      for (const Arm& a : arms) expected.push_back(compare_log_file(o.seed + static_cast<std::uint64_t>(s), p, a));
    }
  }
  fs::create_directories(out_dir);
  check_and_copy(shards, expected, [](const std::string& unit) {
    // logs/sS/pNN/arm.jsonl -> rules/sS/pNN.yaml
    const fs::path u(unit);
    const fs::path participant = u.parent_path();
    return std::vector<std::string>{"rules/" + participant.parent_path().filename().string() + "/" +
                                    participant.filename().string() + ".yaml"};
  }, out_dir);
  o.out_dir = out_dir;
  o.jobs = jobs;
  o.plots = plots;
  o.ended_only = true;
  return run_compare(o, progress);
}

}  // namespace aplnav::learning
