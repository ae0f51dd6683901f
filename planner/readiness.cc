// The readiness check of a world for a study (see readiness.h).
#include "planner/readiness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planner/constraints.h"
#include "worlds/errors.h"

namespace aplnav::planner {
namespace {

// the search's spacings, coarsest first [m]
constexpr double kSpacingsM[] = {1.0, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1};

std::string fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

// "(x, y)" [m], two decimals.
std::string point_text(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x(), p.y());
  return buf;
}

// What blocks the traversable-looking map at p: an obstacle cell, an unknown cell, an impassable area.
std::string blocked_text(const World& world, const Vec2& p) {
  int ix = 0, iy = 0;
  world.grid.cell_of(p, ix, iy);
  if (!world.grid.in_bounds(ix, iy)) return "off the map";
  for (const Area& a : world.areas) {
    if (a.impassable && a.polygon.contains(world.grid.cell_center(ix, iy))) return "in the impassable area '" + a.id + "'";
  }
  const int v = world.grid.at(ix, iy);
  return v == 100 ? std::string("in an obstacle cell (occupied)")
         : v == -1 ? std::string("in an unknown cell, which counts as an obstacle")
                   : "in an obstacle cell (value " + std::to_string(v) + ")";
}

// The first point on the straight segment a-b (sampled every quarter map cell, both ends included)
// that a robot may not occupy, or nullopt when the way is open.
std::optional<Vec2> first_blocked(const World& world, const Vec2& a, const Vec2& b) {
  const double step = 0.25 * world.grid.resolution();
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i) {
    const Vec2 q = a + (b - a) * (static_cast<double>(i) / n);
    if (!world.traversable(q)) return q;
  }
  return std::nullopt;
}

// The graph of `lattice` with every endpoint snapped whatever its distance (the check judges it), and
// the wall time of building it [s].
LatticeGraph build_unrefused(const World& world, LatticeOptions lattice, double& seconds) {
  // (a negative or NaN tolerance is left for the build to refuse)
  if (lattice.snap_tolerance_m >= 0.0) lattice.snap_tolerance_m = std::numeric_limits<double>::infinity();
  const auto t0 = std::chrono::steady_clock::now();
  LatticeGraph g = build_lattice_graph(world, lattice);
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return g;
}

// The faults of a world's endpoints and tasks on a graph, with `limit_m` the snap tolerance.
struct Judgement {
  std::vector<AreaFault> areas;
  std::vector<TaskFault> tasks;
  int endpoint_areas = 0;
  double farthest_snap_m = 0.0;
  std::string farthest_area;
};

Judgement judge(const World& world, const LatticeGraph& g, double limit_m, const std::string& limit_text) {
  Judgement j;

  // the free-space components the graph's vertices lie in (one, but for moves through a diagonal pinch)
  std::vector<char> graph_component(static_cast<std::size_t>(std::max(0, world.component_count())), 0);
  for (const Vec2& p : g.positions()) {
    const int c = world.component_of(p);
    if (c >= 0) graph_component[static_cast<std::size_t>(c)] = 1;
  }
  // cells per component, for saying how large an enclosed region is (counted when one is found)
  std::vector<int> component_cells;
  auto region_m2 = [&](int c) {
    if (component_cells.empty()) {
      component_cells.assign(graph_component.size(), 0);
      for (int iy = 0; iy < world.grid.height(); ++iy) {
        for (int ix = 0; ix < world.grid.width(); ++ix) {
          const int k = world.component_of(ix, iy);
          if (k >= 0) ++component_cells[static_cast<std::size_t>(k)];
        }
      }
    }
    const double res = world.grid.resolution();
    return component_cells[static_cast<std::size_t>(c)] * res * res;
  };

  // every endpoint area's point of interest
  std::vector<char> area_bad(world.areas.size(), 0);
  for (std::size_t i = 0; i < world.areas.size(); ++i) {
    const Area& area = world.areas[i];
    if (!area.endpoint) continue;
    ++j.endpoint_areas;
    AreaFault f;
    f.area = area.id;
    f.poi = area.poi;
    f.vertex = g.nearest_vertex(area.poi);
    f.snapped = g.position(f.vertex);
    f.snap_m = (f.snapped - f.poi).norm();
    if (f.snap_m > j.farthest_snap_m) {
      j.farthest_snap_m = f.snap_m;
      j.farthest_area = area.id;
    }
    const std::string where = "its point of interest " + point_text(area.poi);
    const std::string vertex_text =
        "the vertex it snaps to, " + point_text(f.snapped) + " " + fmt("%.2f", f.snap_m) + " m away";
    if (!world.grid.contains(area.poi)) {
      f.lattice_can_fix = false;
      f.problem = where + " lies off the map, which spans " + world.grid.rect().describe() + "; move it onto the map";
    } else if (!world.traversable(area.poi)) {
      f.lattice_can_fix = false;
      f.problem = where + " lies " + blocked_text(world, area.poi) +
                  " (inside a shelf or wall as the map draws it); move it into free space beside it";
    } else if (const int c = world.component_of(area.poi); c < 0 || !graph_component[static_cast<std::size_t>(c)]) {
      f.lattice_can_fix = false;
      f.problem = where + " is enclosed: the free space around it (" + fmt("%.2f", c >= 0 ? region_m2(c) : 0.0) +
                  " m2) is cut off from the free space the graph covers (the inside of a shelf, or a room whose "
                  "door the map draws closed), and " + vertex_text +
                  ", lies outside; move it to where the robot drives, or open the map there";
    } else {
      std::vector<std::string> problems;
      if (f.snap_m > limit_m + 1e-9) {
        problems.push_back(where + " lies " + fmt("%.2f", f.snap_m) + " m from the nearest graph vertex " +
                           point_text(f.snapped) + ", farther than " + limit_text +
                           "; use a finer --lattice, raise --snap-tolerance or move it into open space");
      }
      if (const std::optional<Vec2> b = first_blocked(world, area.poi, f.snapped)) {
        problems.push_back((problems.empty() ? where + ": " : std::string()) + "the straight way to " + vertex_text +
                           ", is blocked at " + point_text(*b) + " " + blocked_text(world, *b) +
                           ": the tasks would start behind it; move the point of interest to the open side or "
                           "use a finer --lattice");
      }
      for (const std::string& p : problems) f.problem += (f.problem.empty() ? "" : "; and ") + p;
    }
    if (!f.problem.empty()) {
      area_bad[i] = 1;
      j.areas.push_back(std::move(f));
    }
  }

  // every task: a path exists when both ends snapped into the graph (it is strongly connected) and a
  // study can ask about it when they are apart
  for (std::size_t t = 0; t < world.tasks.size(); ++t) {
    const Task& task = world.tasks[t];
    const GraphTask& gt = g.tasks()[t];
    const Area& from = world.areas[static_cast<std::size_t>(task.from)];
    const Area& to = world.areas[static_cast<std::size_t>(task.to)];
    const bool bad_from = area_bad[static_cast<std::size_t>(task.from)] != 0;
    const bool bad_to = area_bad[static_cast<std::size_t>(task.to)] != 0;
    TaskFault f;
    f.task = gt.name;
    if (bad_from && bad_to) {
      f.problem = "not usable: both its start '" + from.id + "' and its goal '" + to.id + "' are at fault (above)";
    } else if (bad_from) {
      f.problem = "not usable: its start '" + from.id + "' is at fault (above)";
    } else if (bad_to) {
      f.problem = "not usable: its goal '" + to.id + "' is at fault (above)";
    } else if (gt.source == gt.target) {
      f.problem = "both ends snap to the vertex " + point_text(g.position(gt.source)) +
                  ", so there is no way to choose; move the points of interest apart or use a finer --lattice";
    }
    if (!f.problem.empty()) j.tasks.push_back(std::move(f));
  }
  return j;
}

// "two lattice steps (2 m)" or "the snap tolerance 1.5 m".
std::string limit_text(const LatticeOptions& lattice) {
  return lattice.snap_tolerance_m > 0.0 ? "the snap tolerance " + fmt("%g", lattice.snap_tolerance_m) + " m"
                                        : "the snap tolerance of two lattice steps (" +
                                              fmt("%g", 2.0 * lattice.spacing_m) + " m)";
}

}  // namespace

std::vector<double> readiness_spacings(double given_m) {
  std::vector<double> out(std::begin(kSpacingsM), std::end(kSpacingsM));
  const bool listed = std::any_of(out.begin(), out.end(), [&](double s) { return std::abs(s - given_m) < 1e-9; });
  if (!listed) {
    out.push_back(given_m);
    std::sort(out.begin(), out.end(), std::greater<double>());
  }
  return out;
}

Readiness check_readiness(const World& world, const ScenarioOptions& options) {
  Readiness r;
  r.world = world.name;
  r.lattice = options.lattice;
  r.snap_limit_m = snap_limit_m(options.lattice);
  r.tasks = static_cast<int>(world.tasks.size());

  // the graph at the given options (bad options and an empty graph are refused here), and eps as the
  // constraint builder refuses it
  const LatticeGraph graph = build_unrefused(world, options.lattice, r.build_s);
  r.vertices = graph.num_vertices();
  ConstraintOptions co;
  co.eps = options.eps;
  build_constraints(graph, RuleSet{}, co);

  // a world without tasks: nothing a study could ask
  if (world.tasks.empty()) {
    r.no_tasks = "world '" + world.name + "' has no tasks (a bare map.yaml, or a world.yaml without endpoint areas): a "
                 "study asks about tasks between endpoint areas; write a world.yaml that names the map and its areas "
                 "with at least two endpoint areas (aplnav world init MAP.yaml -o world.yaml writes a skeleton)";
    return r;
  }
  Judgement j = judge(world, graph, r.snap_limit_m, limit_text(options.lattice));
  r.endpoint_areas = j.endpoint_areas;
  r.farthest_snap_m = j.farthest_snap_m;
  r.farthest_area = j.farthest_area;
  r.areas = std::move(j.areas);
  r.task_faults = std::move(j.tasks);

  // the coarsest spacing at which every task works, the other options unchanged; none while a point of
  // interest lies where no lattice reaches it
  if (std::any_of(r.areas.begin(), r.areas.end(), [](const AreaFault& f) { return !f.lattice_can_fix; })) return r;
  for (const double spacing : readiness_spacings(options.lattice.spacing_m)) {
    LatticeTrial trial;
    trial.spacing_m = spacing;
    if (std::abs(spacing - options.lattice.spacing_m) < 1e-9) {
      trial.vertices = r.vertices;
      trial.build_s = r.build_s;
      trial.areas_at_fault = static_cast<int>(r.areas.size());
      trial.tasks_at_fault = static_cast<int>(r.task_faults.size());
    } else {
      LatticeOptions lattice = options.lattice;
      lattice.spacing_m = spacing;
      try {
        const LatticeGraph g = build_unrefused(world, lattice, trial.build_s);
        const Judgement tj = judge(world, g, snap_limit_m(lattice), limit_text(lattice));
        trial.vertices = g.num_vertices();
        trial.areas_at_fault = static_cast<int>(tj.areas.size());
        trial.tasks_at_fault = static_cast<int>(tj.tasks.size());
      } catch (const InputError& e) {
        trial.refused = e.what();
      }
    }
    trial.ready = trial.refused.empty() && trial.areas_at_fault == 0 && trial.tasks_at_fault == 0;
    r.search.push_back(trial);
    if (trial.ready) {
      r.coarsest = trial;
      break;
    }
  }
  return r;
}

Readiness check_readiness(const ScenarioOptions& options) {
  const World world = load_world(options.world.empty() ? default_world_dir() : options.world, options.world_options);
  return check_readiness(world, options);
}

std::string Readiness::message() const {
  if (ready()) return "";
  if (!no_tasks.empty()) return "not usable for a study: " + no_tasks;
  char head[300];
  std::snprintf(head, sizeof head,
                "world '%s' is not usable for a study at --lattice %g m, --radius %g m, --connectivity %d, "
                "snap tolerance %g m%s:",
                world.c_str(), lattice.spacing_m, lattice.robot_radius_m, lattice.connectivity, snap_limit_m,
                lattice.snap_tolerance_m > 0.0 ? "" : " (two lattice steps)");
  std::string out = head;
  for (const AreaFault& f : areas) out += "\n  area '" + f.area + "': " + f.problem;
  for (const TaskFault& f : task_faults) out += "\n  task " + f.task + ": " + f.problem;
  std::string tried;
  for (const LatticeTrial& t : search) tried += (tried.empty() ? "" : ", ") + fmt("%g", t.spacing_m);
  if (coarsest) {
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "\n  every task works at --lattice %g m, the coarsest of %s m (%d vertices, the graph builds in "
                  "%.3f s)",
                  coarsest->spacing_m, tried.c_str(), coarsest->vertices, coarsest->build_s);
    out += buf;
  } else if (search.empty()) {
    std::string ids;
    for (const AreaFault& f : areas) {
      if (!f.lattice_can_fix) ids += (ids.empty() ? "'" : ", '") + f.area + "'";
    }
    out += "\n  no lattice helps while the point of interest of " + ids +
           " lies off the map, in an obstacle or enclosed; move it, then check again";
  } else {
    out += "\n  no lattice of " + tried + " m makes every task work; move the points of interest named above";
  }
  return out;
}

}  // namespace aplnav::planner
