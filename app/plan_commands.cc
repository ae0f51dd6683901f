// `aplnav plan`, `aplnav metrics` and `aplnav graph export`: the planner on a world and a rule set.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/metrics.h"
#include "planner/rules.h"
#include "planner/search.h"
#include "worlds/input_error.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;
using namespace aplnav::planner;

// Flags shared by the planner commands.
struct PlannerFlags {
  std::string world;
  std::string rules;
  std::string weights = "initial";
  double lattice_m = 1.0;
  double radius_m = 0.3;
  double v_max_mps = 1.0;
  int connectivity = 16;
  double eps = 0.01;
  bool json = false;
};

void add_planner_flags(CLI::App* cmd, PlannerFlags& f, bool with_weights) {
  cmd->add_option("--world", f.world, "World folder or world.yaml (default: the embedded facility)");
  cmd->add_option("--rules", f.rules,
                  "rules.yaml of traffic rules (default: <world>/rules.yaml, else <world>/rules/typical.yaml)");
  if (with_weights) {
    cmd->add_option("--weights", f.weights,
                    "initial (penalties at u, rewards at l), base (w = 0), or a JSON file "
                    "{\"weights\": {\"<constraint id>\": value}}")
        ->capture_default_str();
  }
  cmd->add_option("--lattice", f.lattice_m, "Lattice spacing [m]")->capture_default_str();
  cmd->add_option("--radius", f.radius_m, "Robot radius kept clear of obstacles [m]")->capture_default_str();
  cmd->add_option("--v-max", f.v_max_mps, "Full speed [m/s]; the parallel edges run at half of it")->capture_default_str();
  cmd->add_option("--connectivity", f.connectivity, "Lattice neighbours per vertex, 8 or 16")->capture_default_str();
  cmd->add_option("--eps", f.eps, "eps of the reward lower bound -(1 - eps) t_min")->capture_default_str();
  cmd->add_flag("--json", f.json, "Print JSON instead of text");
}

// World, graph, rules, constraints and weights as the flags name them.
struct Setup {
  World world;
  std::string rules_path;  // "" when there are no rules
  RuleSet rules;
  LatticeGraph graph;
  ConstraintSet constraints;
  std::vector<double> w;
};

std::unique_ptr<Setup> load_setup(const PlannerFlags& f, bool need_weights) {
  auto s = std::make_unique<Setup>();
  s->world = load_world(f.world.empty() ? default_world_dir() : f.world);

  // the rules: explicit, or the world's default
  s->rules_path = f.rules;
  if (s->rules_path.empty()) {
    s->rules_path = default_rules_file(s->world.dir);
  }
  if (!s->rules_path.empty()) {
    s->rules = load_rules(s->rules_path);
  } else {
    std::fprintf(stderr, "aplnav: warning: world '%s' has no rules.yaml and no --rules was given: no traffic rules\n",
                 s->world.name.c_str());
  }
  LatticeOptions lo;
  lo.spacing_m = f.lattice_m;
  lo.robot_radius_m = f.radius_m;
  lo.v_max_mps = f.v_max_mps;
  lo.connectivity = f.connectivity;
  s->graph = build_lattice_graph(s->world, lo);
  ConstraintOptions co;
  co.eps = f.eps;
  s->constraints = build_constraints(s->graph, s->rules, co);
  for (const auto& w : s->graph.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  for (const auto& w : s->constraints.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  if (need_weights) s->w = weights_from_spec(s->constraints, f.weights);
  return s;
}

int resolve_vertex(const Setup& s, const std::string& spec, const char* flag) {
  return resolve_endpoint(s.graph, spec, flag, s.world.name);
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

int run_plan(const PlanFlags& f) {
  const auto s = load_setup(f.common, true);
  const int source = resolve_vertex(*s, f.from, "--from");
  const int target = resolve_vertex(*s, f.to, "--to");
  SearchWorkspace ws;
  const auto path = shortest_path(s->graph, s->constraints, s->w, source, target, ws);
  APLNAV_DEMAND(path.has_value());  // the graph is strongly connected
  double length = 0.0;
  for (const int e : path->edges) length += s->graph.edge(e).length_m;

  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s->world.name;
    j["rules"] = s->rules_path;
    j["weights"] = f.common.weights;
    j["from"] = f.from;
    j["to"] = f.to;
    j["source"] = source;
    j["target"] = target;
    j["time_s"] = path->time_s;
    j["cost"] = path->cost;
    j["length_m"] = length;
    j["vertices"] = path->vertices;
    j["edges"] = path->edges;
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const Waypoint& wp : waypoints(s->graph, *path)) {
      pts.push_back({wp.position_m.x(), wp.position_m.y(), wp.speed_mps});
    }
    j["points"] = pts;  // [x, y, speed of the segment that starts here]
    nlohmann::ordered_json phi = nlohmann::ordered_json::object();
    for (int k = 0; k < s->constraints.size(); ++k) {
      if (path->phi[static_cast<std::size_t>(k)]) phi[s->constraints[k].id] = path->phi[static_cast<std::size_t>(k)];
    }
    j["phi"] = phi;
    auto ids = [&](const std::vector<int>& ks) {
      std::vector<std::string> out;
      for (const int k : ks) out.push_back(s->constraints[k].id);
      return out;
    };
    j["violated"] = ids(path->violated);
    j["roads"] = ids(path->roads);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("plan %s -> %s on %s (%s, weights %s)\n", f.from.c_str(), f.to.c_str(), s->world.name.c_str(),
              s->rules_path.empty() ? "no rules" : s->rules_path.c_str(), f.common.weights.c_str());
  std::printf("  graph     %d vertices, %d edges, %d constraints from %zu rules\n", s->graph.num_vertices(),
              s->graph.num_edges(), s->constraints.size(), s->rules.rules.size());
  std::printf("  path      %zu edges, %.2f m, time %.3f s, cost %.3f\n", path->edges.size(), length, path->time_s,
              path->cost);
  std::printf("  violates  %s\n", rule_list(s->constraints, path->violated).c_str());
  std::printf("  roads     %s\n", rule_list(s->constraints, path->roads).c_str());
  std::printf("  points    ");
  const auto wps = waypoints(s->graph, *path);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    std::printf("%s(%.2f, %.2f)", i ? " " : "", wps[i].position_m.x(), wps[i].position_m.y());
    if (i + 1 < wps.size() && wps[i].speed_mps != s->graph.options().v_max_mps) std::printf("@%.2f", wps[i].speed_mps);
  }
  std::printf("\n");
  return 0;
}

struct MetricsFlags {
  PlannerFlags common;
  int threads = 2;
  bool no_global = false;
};

int run_metrics(const MetricsFlags& f) {
  const auto s = load_setup(f.common, true);
  MetricsOptions mo;
  mo.threads = f.threads;
  mo.global = !f.no_global;
  const auto t0 = std::chrono::steady_clock::now();
  const Metrics m = compute_metrics(s->graph, s->constraints, s->w, mo);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s->world.name;
    j["rules"] = s->rules_path;
    j["weights"] = f.common.weights;
    j["entropy_ratio"] = m.entropy_ratio;
    j["time_ratio_task"] = m.time_ratio_task;
    if (mo.global) j["time_ratio_global"] = m.time_ratio_global;
    j["entropy"] = m.entropy;
    j["entropy_base"] = m.baseline.entropy;
    j["mean_task_time_s"] = m.mean_task_time_s;
    j["mean_task_time_base_s"] = m.baseline.mean_task_time_s;
    if (mo.global) {
      j["mean_global_time_s"] = m.mean_global_time_s;
      j["mean_global_time_base_s"] = m.baseline.mean_global_time_s;
    }
    j["vertices"] = s->graph.num_vertices();
    j["edges"] = s->graph.num_edges();
    j["rules_count"] = s->rules.rules.size();
    j["constraints"] = s->constraints.size();
    j["tasks"] = s->graph.tasks().size();
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("metrics of %s on %s (weights %s): %zu rules, %d constraints, %d vertices, %d edges, %zu tasks\n",
              s->rules_path.empty() ? "no rules" : s->rules_path.c_str(), s->world.name.c_str(),
              f.common.weights.c_str(), s->rules.rules.size(), s->constraints.size(), s->graph.num_vertices(),
              s->graph.num_edges(), s->graph.tasks().size());
  std::printf("entropy_ratio      %.6f   (H %.3f / H_base %.3f bits)\n", m.entropy_ratio, m.entropy, m.baseline.entropy);
  std::printf("time_ratio_task    %.6f   (mean %.3f s / %.3f s over %zu tasks)\n", m.time_ratio_task,
              m.mean_task_time_s, m.baseline.mean_task_time_s, s->graph.tasks().size());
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

int run_export(const ExportFlags& f) {
  const auto s = load_setup(f.common, false);
  const LatticeGraph& g = s->graph;
  const ConstraintSet& c = s->constraints;
  nlohmann::ordered_json j;
  j["world"] = s->world.name;
  j["rules"] = s->rules_path;
  j["lattice_m"] = g.options().spacing_m;
  j["robot_radius_m"] = g.options().robot_radius_m;
  j["v_max_mps"] = g.options().v_max_mps;
  j["connectivity"] = g.options().connectivity;
  j["eps"] = c.eps();
  nlohmann::ordered_json vertices = nlohmann::ordered_json::array();
  for (int v = 0; v < g.num_vertices(); ++v) {
    vertices.push_back({{"id", v}, {"x", g.position(v).x()}, {"y", g.position(v).y()}});
  }
  j["vertices"] = std::move(vertices);
  nlohmann::ordered_json edges = nlohmann::ordered_json::array();
  for (int e = 0; e < g.num_edges(); ++e) {
    const Edge& edge = g.edge(e);
    std::vector<std::string> ids;
    for (const int k : c.constraints_of_edge(e)) ids.push_back(c[k].id);
    edges.push_back({{"id", e},
                     {"from", edge.from},
                     {"to", edge.to},
                     {"time_s", edge.time_s},
                     {"speed", edge.speed_mps},
                     {"length_m", edge.length_m},
                     {"constraints", ids}});
  }
  j["edges"] = std::move(edges);
  nlohmann::ordered_json cons = nlohmann::ordered_json::array();
  for (const Constraint& k : c.constraints()) {
    cons.push_back({{"id", k.id},
                    {"rule", k.rule_id},
                    {"kind", to_string(k.kind)},
                    {"lower", k.lower},
                    {"upper", k.upper},
                    {"edges", k.edges.size()}});
  }
  j["constraints"] = std::move(cons);
  nlohmann::ordered_json tasks = nlohmann::ordered_json::array();
  for (const GraphTask& t : g.tasks()) tasks.push_back({{"name", t.name}, {"from", t.source}, {"to", t.target}});
  j["tasks"] = std::move(tasks);
  std::ofstream out(f.out);
  if (!out) throw InputError(f.out + ": cannot write the graph file");
  out << j.dump() << "\n";
  if (!out) throw InputError(f.out + ": writing the graph file failed");
  std::printf("wrote %s: %d vertices, %d edges, %d constraints, %zu tasks\n", f.out.c_str(), g.num_vertices(),
              g.num_edges(), c.size(), g.tasks().size());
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
  p->callback([plan, &action] { action = [plan] { return run_plan(*plan); }; });

  // metrics
  auto metrics = std::make_shared<MetricsFlags>();
  CLI::App* m = app.add_subcommand("metrics", "Entropy ratio and task and global time ratios of a specification");
  add_planner_flags(m, metrics->common, true);
  m->add_option("--threads", metrics->threads, "Threads for the global time ratio")->capture_default_str();
  m->add_flag("--no-global", metrics->no_global, "Skip the global time ratio (all ordered vertex pairs)");
  m->callback([metrics, &action] { action = [metrics] { return run_metrics(*metrics); }; });

  // graph export
  CLI::App* graph = app.add_subcommand("graph", "The lattice multigraph and its constraints");
  graph->require_subcommand(1);
  auto exp = std::make_shared<ExportFlags>();
  CLI::App* e = graph->add_subcommand("export", "Write vertices, edges, constraints and tasks as JSON");
  add_planner_flags(e, exp->common, false);
  e->add_option("-o,--out", exp->out, "The JSON file to write")->required();
  e->callback([exp, &action] { action = [exp] { return run_export(*exp); }; });
}

}  // namespace aplnav::app
