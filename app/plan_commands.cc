// `aplnav plan`, `aplnav metrics` and `aplnav graph export`: the planner on a world and a rule set.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/flags.h"
#include "planner/graph_export.h"
#include "planner/metrics.h"
#include "planner/scenario.h"
#include "planner/search.h"
#include "worlds/errors.h"

namespace aplnav::app {
namespace {

using namespace aplnav::planner;

// Flags shared by the planner commands.
struct PlannerFlags {
  ScenarioFlags scenario;
  std::string weights = "initial";
  bool json = false;
};

void add_planner_flags(CLI::App* cmd, PlannerFlags& f, bool with_weights) {
  ScenarioFlagSet set;
  set.session = with_weights;
  add_scenario_flags(cmd, f.scenario, set);
  if (with_weights) {
    cmd->add_option("--weights", f.weights,
                    "initial (penalties at u, rewards at l), base (w = 0), or a JSON file "
                    "{\"weights\": {\"<constraint id>\": value}}")
        ->capture_default_str();
  }
  cmd->add_flag("--json", f.json, "Print JSON instead of text");
}

using Problem = WeightedScenario;

Problem load_problem(const PlannerFlags& f, const CLI::App& cmd) {
  return load_weighted_scenario(f.scenario, f.weights, cmd);
}

std::string rule_list(const ConstraintSet& c, const std::vector<int>& ks) {
  std::string out;
  for (const int k : ks) out += (out.empty() ? "" : ", ") + c[k].id;
  return out.empty() ? "none" : out;
}

struct PlanFlags {
  PlannerFlags common;
  std::string from, to;
};

// "(x, y) -> vertex v at (x', y'), d m": where an endpoint snapped.
std::string snap_text(const Scenario::Endpoint& e) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s(%.3f, %.3f) -> vertex %d at (%.3f, %.3f), %.3f m", e.area.empty() ? "" : "point of interest ",
                e.requested.x(), e.requested.y(), e.vertex, e.snapped.x(), e.snapped.y(), e.snap_m);
  return buf;
}

nlohmann::ordered_json snap_json(const Scenario::Endpoint& e) {
  return {{"requested", {e.requested.x(), e.requested.y()}},
          {"snapped", {e.snapped.x(), e.snapped.y()}},
          {"vertex", e.vertex},
          {"distance_m", e.snap_m}};
}

int run_plan(const PlanFlags& f, const CLI::App& cmd) {
  const Problem p = load_problem(f.common, cmd);
  const Scenario& s = p.scenario;
  const Scenario::Endpoint from = s.endpoint(f.from, "--from");
  const Scenario::Endpoint to = s.endpoint(f.to, "--to");
  // as sim run: a task from a point to itself has no path to judge
  if (from.vertex == to.vertex && (from.requested - to.requested).norm() < 1e-9) {
    throw InputError("--from " + f.from + " and --to " + f.to + " name the same point; give two different endpoints");
  }
  const int source = from.vertex, target = to.vertex;
  const Path path = s.plan(p.w, source, target);
  double length = 0.0;
  for (const int e : path.edges) length += s.graph().edge(e).length_m;

  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s.world().name;
    j["rules"] = s.rules_path();
    j["weights"] = p.weights;
    j["from"] = f.from;
    j["to"] = f.to;
    j["source"] = source;
    j["target"] = target;
    j["from_snap"] = snap_json(from);
    j["to_snap"] = snap_json(to);
    j["time_s"] = path.time_s;
    j["cost"] = path.cost;
    j["length_m"] = length;
    j["vertices"] = path.vertices;
    j["edges"] = path.edges;
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const Waypoint& wp : waypoints(s.graph(), path)) {
      pts.push_back({wp.position_m.x(), wp.position_m.y(), wp.speed_mps});
    }
    j["points"] = pts;  // [x, y, speed of the segment that starts here]
    nlohmann::ordered_json phi = nlohmann::ordered_json::object();
    for (int k = 0; k < s.constraints().size(); ++k) {
      if (path.phi[static_cast<std::size_t>(k)]) phi[s.constraints()[k].id] = path.phi[static_cast<std::size_t>(k)];
    }
    j["phi"] = phi;
    auto ids = [&](const std::vector<int>& ks) {
      std::vector<std::string> out;
      for (const int k : ks) out.push_back(s.constraints()[k].id);
      return out;
    };
    j["violated"] = ids(path.violated);
    j["roads"] = ids(path.roads);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("plan %s -> %s on %s (%s, weights %s)\n", f.from.c_str(), f.to.c_str(), s.world().name.c_str(),
              rules_label(s).c_str(), p.weights.c_str());
  std::printf("  graph     %d vertices, %d edges, %d constraints from %zu rules\n", s.graph().num_vertices(),
              s.graph().num_edges(), s.constraints().size(), s.rules().rules.size());
  std::printf("  from      %s\n  to        %s\n", snap_text(from).c_str(), snap_text(to).c_str());
  std::printf("  path      %zu edges, %.2f m, time %.3f s, cost %.3f\n", path.edges.size(), length, path.time_s,
              path.cost);
  std::printf("  violates  %s\n", rule_list(s.constraints(), path.violated).c_str());
  std::printf("  roads     %s\n", rule_list(s.constraints(), path.roads).c_str());
  std::printf("  points    ");
  const auto wps = waypoints(s.graph(), path);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    std::printf("%s(%.2f, %.2f)", i ? " " : "", wps[i].position_m.x(), wps[i].position_m.y());
    if (i + 1 < wps.size() && wps[i].speed_mps != s.lattice().v_max_mps) std::printf("@%.2f", wps[i].speed_mps);
  }
  std::printf("\n");
  return 0;
}

struct MetricsFlags {
  PlannerFlags common;
  int threads = 2;
  bool no_global = false;
};

int run_metrics(const MetricsFlags& f, const CLI::App& cmd) {
  const Problem p = load_problem(f.common, cmd);
  const Scenario& s = p.scenario;
  if (f.threads < 0) {
    throw InputError("--threads " + std::to_string(f.threads) + ": give a number of threads >= 1 (0: one per core)");
  }
  MetricsOptions mo;
  mo.threads = f.threads;
  mo.global = !f.no_global;
  const auto t0 = std::chrono::steady_clock::now();
  const Metrics m = compute_metrics(s.graph(), s.constraints(), p.w, mo);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s.world().name;
    j["rules"] = s.rules_path();
    j["weights"] = p.weights;
    j["entropy_ratio"] = m.entropy_ratio;
    // without tasks there is no task time ratio: null, not 0
    const bool tasks = !s.graph().tasks().empty();
    j["time_ratio_task"] = tasks ? nlohmann::ordered_json(m.time_ratio_task) : nlohmann::ordered_json(nullptr);
    if (mo.global) j["time_ratio_global"] = m.time_ratio_global;
    j["entropy"] = m.entropy;
    j["entropy_base"] = m.baseline.entropy;
    j["mean_task_time_s"] = tasks ? nlohmann::ordered_json(m.mean_task_time_s) : nlohmann::ordered_json(nullptr);
    j["mean_task_time_base_s"] = tasks ? nlohmann::ordered_json(m.baseline.mean_task_time_s) : nlohmann::ordered_json(nullptr);
    if (mo.global) {
      j["mean_global_time_s"] = m.mean_global_time_s;
      j["mean_global_time_base_s"] = m.baseline.mean_global_time_s;
    }
    j["vertices"] = s.graph().num_vertices();
    j["edges"] = s.graph().num_edges();
    j["rules_count"] = s.rules().rules.size();
    j["constraints"] = s.constraints().size();
    j["tasks"] = s.graph().tasks().size();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("metrics of %s on %s (weights %s): %zu rules, %d constraints, %d vertices, %d edges, %zu tasks\n",
              rules_label(s).c_str(), s.world().name.c_str(), p.weights.c_str(), s.rules().rules.size(),
              s.constraints().size(), s.graph().num_vertices(), s.graph().num_edges(), s.graph().tasks().size());
  std::printf("entropy_ratio      %.6f   (H %.3f / H_base %.3f bits)\n", m.entropy_ratio, m.entropy, m.baseline.entropy);
  if (s.graph().tasks().empty()) {
    std::printf("time_ratio_task    n/a        (the world has no tasks)\n");
  } else {
    std::printf("time_ratio_task    %.6f   (mean %.3f s / %.3f s over %zu tasks)\n", m.time_ratio_task,
                m.mean_task_time_s, m.baseline.mean_task_time_s, s.graph().tasks().size());
  }
  if (mo.global) {
    std::printf("time_ratio_global  %.6f   (mean %.3f s / %.3f s over all ordered vertex pairs)\n", m.time_ratio_global,
                m.mean_global_time_s, m.baseline.mean_global_time_s);
  }
  std::printf("computed in %.2f s with %d thread%s\n", seconds, f.threads, f.threads == 1 ? "" : "s");
  return 0;
}

struct ExportFlags {
  PlannerFlags common;
  std::string out;
};

int run_export(const ExportFlags& f, const CLI::App& cmd) {
  const Scenario s = load_scenario(f.common.scenario, cmd);
  write_graph_json(s, f.out);
  std::printf("wrote %s: %d vertices, %d edges, %d constraints, %zu tasks\n", f.out.c_str(), s.graph().num_vertices(),
              s.graph().num_edges(), s.constraints().size(), s.graph().tasks().size());
  return 0;
}

}  // namespace

void add_plan_commands(CLI::App& app, Action& action) {
  // plan
  auto plan = std::make_shared<PlanFlags>();
  CLI::App* p = app.add_subcommand("plan", "Optimal path of one task for a weight vector (t(e) + w(e), Dijkstra)");
  add_planner_flags(p, plan->common, true);
  p->add_option("--from", plan->from, "Start: an area id or a point x,y [m]")->required();
  p->add_option("--to", plan->to, "Goal: an area id or a point x,y [m]")->required();
  p->callback([plan, p, &action] { action = [plan, p] { return run_plan(*plan, *p); }; });

  // metrics
  auto metrics = std::make_shared<MetricsFlags>();
  CLI::App* m = app.add_subcommand("metrics", "Entropy ratio and task and global time ratios of a specification");
  add_planner_flags(m, metrics->common, true);
  m->add_option("--threads", metrics->threads, "Threads for the global time ratio")->capture_default_str();
  m->add_flag("--no-global", metrics->no_global, "Skip the global time ratio (all ordered vertex pairs)");
  m->callback([metrics, m, &action] { action = [metrics, m] { return run_metrics(*metrics, *m); }; });

  // graph export
  CLI::App* graph = app.add_subcommand("graph", "The lattice multigraph and its constraints");
  graph->require_subcommand(1);
  auto exp = std::make_shared<ExportFlags>();
  CLI::App* e = graph->add_subcommand("export", "Write vertices, edges, constraints and tasks as JSON");
  add_planner_flags(e, exp->common, false);
  e->add_option("-o,--out", exp->out, "The JSON file to write")->required();
  e->callback([exp, e, &action] { action = [exp, e] { return run_export(*exp, *e); }; });
}

}  // namespace aplnav::app
