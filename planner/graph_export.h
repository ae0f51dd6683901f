// The lattice graph with its constraints and tasks as JSON (`aplnav graph export`): enough to
// recompute every metric with networkx or a script of one's own.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "planner/scenario.h"

namespace aplnav::planner {

// {"world", "rules", "lattice_m", "robot_radius_m", "v_max_mps", "connectivity", "eps",
//  "vertices": [{"id", "x", "y"}], "edges": [{"id", "from", "to", "time_s", "speed", "length_m",
//  "constraints": [constraint ids]}], "constraints": [{"id", "rule", "kind", "lower", "upper", "edges"}],
//  "tasks": [{"name", "from", "to"}]} (vertex ids), in the graph's order. For small graphs (tests): it
// builds the whole tree.
nlohmann::ordered_json graph_json(const Scenario& scenario);

// Writes graph_json() to `path` on one line, as it goes: a vertex or an edge at a time, so that the
// export of a capped lattice (millions of edges) takes little memory beyond the graph's own.
// @throws InputError naming the file if it cannot be written.
void write_graph_json(const Scenario& scenario, const std::string& path);
// The same to a stream, without the final newline (graph_json() parses what it writes).
void write_graph_json(const Scenario& scenario, std::ostream& out);

}  // namespace aplnav::planner
