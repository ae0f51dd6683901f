// The graph as JSON (see graph_export.h), written as it goes: a capped lattice has millions of edges,
// whose JSON tree would take many times the graph's own memory.
#include "planner/graph_export.h"

#include <fstream>
#include <sstream>

#include "worlds/errors.h"

namespace aplnav::planner {
namespace {

using ojson = nlohmann::ordered_json;

// A number or string as nlohmann's dump() writes it, so that the stream reads back as graph_json().
std::string dumped(const ojson& v) { return v.dump(); }

}  // namespace

void write_graph_json(const Scenario& scenario, std::ostream& out) {
  const LatticeGraph& g = scenario.graph();
  const ConstraintSet& c = scenario.constraints();
  out << "{\"world\":" << dumped(scenario.world().name) << ",\"rules\":" << dumped(scenario.rules_path())
      << ",\"lattice_m\":" << dumped(g.options().spacing_m) << ",\"robot_radius_m\":" << dumped(g.options().robot_radius_m)
      << ",\"v_max_mps\":" << dumped(g.options().v_max_mps) << ",\"connectivity\":" << dumped(g.options().connectivity)
      << ",\"eps\":" << dumped(c.eps());

  // vertices and edges, one at a time
  out << ",\"vertices\":[";
  for (int v = 0; v < g.num_vertices(); ++v) {
    if (v) out << ',';
    out << "{\"id\":" << v << ",\"x\":" << dumped(g.position(v).x()) << ",\"y\":" << dumped(g.position(v).y()) << '}';
  }
  std::vector<std::string> constraint_ids;
  for (const Constraint& k : c.constraints()) constraint_ids.push_back(dumped(k.id));
  out << "],\"edges\":[";
  std::string line;
  for (int e = 0; e < g.num_edges(); ++e) {
    const Edge& edge = g.edge(e);
    line.clear();
    if (e) line += ',';
    line += "{\"id\":" + std::to_string(e) + ",\"from\":" + std::to_string(edge.from) + ",\"to\":" +
            std::to_string(edge.to) + ",\"time_s\":" + dumped(edge.time_s) + ",\"speed\":" + dumped(edge.speed_mps) +
            ",\"length_m\":" + dumped(edge.length_m) + ",\"constraints\":[";
    bool first = true;
    for (const int k : c.constraints_of_edge(e)) {
      if (!first) line += ',';
      first = false;
      line += constraint_ids[static_cast<std::size_t>(k)];
    }
    line += "]}";
    out << line;
  }
  out << ']';

  // constraints and tasks
  ojson cons = ojson::array();
  for (const Constraint& k : c.constraints()) {
    cons.push_back({{"id", k.id},
                    {"rule", k.rule_id},
                    {"kind", to_string(k.kind)},
                    {"lower", k.lower},
                    {"upper", k.upper},
                    {"edges", k.edges.size()}});
  }
  ojson tasks = ojson::array();
  for (const GraphTask& t : g.tasks()) tasks.push_back({{"name", t.name}, {"from", t.source}, {"to", t.target}});
  out << ",\"constraints\":" << cons.dump() << ",\"tasks\":" << tasks.dump() << '}';
}

nlohmann::ordered_json graph_json(const Scenario& scenario) {
  std::ostringstream out;
  write_graph_json(scenario, out);
  return nlohmann::ordered_json::parse(out.str());
}

void write_graph_json(const Scenario& scenario, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the graph file");
  write_graph_json(scenario, out);
  out << "\n";
  if (!out) throw InputError(path + ": writing the graph file failed");
}

}  // namespace aplnav::planner
