// A specification as a Nav2 Route Server graph (`aplnav export route`): a GeoJSON FeatureCollection as
// nav2_route's GeoJSON graph file loader reads it.
//  - Nodes: one Point feature per lattice vertex, properties {"id": vertex id, "frame": "map"}, and for
//    the vertices that task endpoint areas snap to, "metadata": {"areas": [area ids]}.
//  - Edges: one LineString feature per move u -> v of the lattice (both directions are moves), properties
//    {"id": number of vertices + move index, "startid": u, "endid": v, "cost": c, "overridable": false,
//    "metadata": {"speed_limit": percent of v_max}}.
// The cost of a move is the planner's own: of its two parallel edges (full speed and slow: half speed,
// or in a speed zone the slowest factor it touches) the cheaper one under the weights, c = t(e) + w(e),
// and its speed gives speed_limit (100, or 100 times the slow edge's factor, e.g. 50; the Route Server's
// AdjustSpeedLimit operation reads this tag as a percent). `overridable: false` keeps an edge
// scorer from replacing our cost by a distance.
//
// Why the lattice itself and not a reduced graph: the search already collapses parallel edges (one edge
// per move here), and on a 16-connected lattice almost no vertex lies on a chain (in- and out-degree 1
// towards two neighbours), so merging chains would remove next to nothing (the facility: see README)
// while the exported graph would lose the vertices a route can start and end at. With the lattice the
// shortest route between two vertices in the graph is the planner's path, cost for cost.
//
// Nav2 stores an edge cost as a float; the file holds doubles with 17 significant digits.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "planner/scenario.h"
#include "planner/weights.h"

namespace aplnav::deploy {

// The GeoJSON of the scenario's lattice with the costs of weights w.
// @throws InternalError if w does not fit the scenario.
nlohmann::ordered_json route_graph_geojson(const planner::Scenario& scenario, const planner::Weights& w);

// Writes route_graph_geojson() to `path` (one feature per line).
// @throws InputError naming the file if it cannot be written.
void write_route_graph(const planner::Scenario& scenario, const planner::Weights& w, const std::string& path);

}  // namespace aplnav::deploy
