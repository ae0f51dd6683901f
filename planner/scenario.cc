// Building a problem description once (see scenario.h).
#include "planner/scenario.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "worlds/errors.h"

namespace aplnav::planner {
namespace fs = std::filesystem;

namespace {

// The text of a rules file.
// @throws InputError naming the file if it cannot be read.
std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (missing or unreadable)");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Scenario Scenario::load(const ScenarioOptions& options) {
  Scenario s;

  // the world, and its path as logs record it
  const std::string world = options.world.empty() ? default_world_dir() : options.world;
  s.world_path_ = fs::absolute(world).lexically_normal().string();
  s.world_ = std::make_shared<const World>(load_world(world, options.world_options));
  s.base_graph_ = std::make_shared<const LatticeGraph>(build_lattice_graph(*s.world_, options.lattice));

  // the rules: given as text, a file, none, or the world's default
  std::vector<std::string> warnings;
  RuleSet rules;
  std::string path, yaml;
  if (options.rules_yaml) {
    path = options.rules_path;
    yaml = *options.rules_yaml;
    rules = parse_rules(yaml, path);
  } else if (options.rules_path != "none") {
    path = options.rules_path.empty() ? default_rules_file(s.world_->dir) : options.rules_path;
    if (!path.empty()) {
      rules = load_rules(path);
      yaml = read_text(path);
    } else {
      warnings.push_back("world '" + s.world_->name +
                         "' has no rules.yaml and no --rules was given: no traffic rules");
    }
  }
  s.rules_ = s.make_rules(std::move(rules), std::move(path), std::move(yaml), options.eps, std::move(warnings));
  s.graph_ = s.rules_->graph;
  return s;
}

Scenario Scenario::with_rules(const std::string& rules_yaml, const std::string& rules_path) const {
  Scenario s = *this;
  s.rules_ = make_rules(parse_rules(rules_yaml, rules_path), rules_path, rules_yaml, eps(), {});
  s.graph_ = s.rules_->graph;
  return s;
}

std::shared_ptr<const Scenario::Rules> Scenario::make_rules(RuleSet rules, std::string path, std::string yaml,
                                                            double eps, std::vector<std::string> warnings) const {
  auto r = std::make_shared<Rules>();
  r->rules = std::move(rules);
  r->path = std::move(path);
  r->yaml = std::move(yaml);
  // the graph these rules plan on: the shared one, or a copy whose slow edges run at the speed zones'
  // factors where a zone's factor is not one half
  if (std::optional<LatticeGraph> timed = speed_zone_graph(*base_graph_, r->rules)) {
    r->graph = std::make_shared<const LatticeGraph>(std::move(*timed));
  } else {
    r->graph = base_graph_;
  }
  ConstraintOptions co;
  co.eps = eps;
  r->constraints = build_constraints(*r->graph, r->rules, co);
  r->warnings = std::move(warnings);
  return r;
}

std::vector<std::string> Scenario::warnings() const {
  std::vector<std::string> out = world().map.warnings;
  out.insert(out.end(), graph_->warnings().begin(), graph_->warnings().end());
  out.insert(out.end(), rules_->warnings.begin(), rules_->warnings.end());
  const auto& c = rules_->constraints.warnings();
  out.insert(out.end(), c.begin(), c.end());
  return out;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

// "x,y" as two finite numbers, each wholly a number, or nullopt.
std::optional<Vec2> parse_point(const std::string& spec) {
  const auto comma = spec.find(',');
  if (comma == std::string::npos) return std::nullopt;
  try {
    std::size_t used_x = 0, used_y = 0;
    const std::string x = spec.substr(0, comma), y = spec.substr(comma + 1);
    const Vec2 p(std::stod(x, &used_x), std::stod(y, &used_y));
    if (used_x == x.size() && used_y == y.size() && std::isfinite(p.x()) && std::isfinite(p.y())) return p;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

// Why a robot cannot stand at p (off the map, in an obstacle cell, unknown as obstacle, an impassable
// area, or within clearance_m of one), or "" when it can.
std::string blocked_reason(const World& world, const Vec2& p, double clearance_m) {
  if (!world.grid.contains(p)) return "lies off the map, which spans " + world.grid.rect().describe();
  auto cell_text = [&](const Vec2& q) {
    int ix = 0, iy = 0;
    world.grid.cell_of(q, ix, iy);
    if (!world.grid.in_bounds(ix, iy)) return std::string("off the map");
    const int v = world.grid.at(ix, iy);
    for (const Area& a : world.areas) {
      if (a.impassable && a.polygon.contains(world.grid.cell_center(ix, iy))) return "in the impassable area '" + a.id + "'";
    }
    return v == 100 ? std::string("in an obstacle cell (occupied)")
           : v == -1 ? std::string("in an unknown cell, which counts as an obstacle")
                     : "in an obstacle cell (value " + std::to_string(v) + ")";
  };
  if (!world.traversable(p)) return "lies " + cell_text(p) + "; give a point in free space";
  if (clearance_m > 0.0) {
    // the robot's footprint: its rim, sampled every 10 degrees, and a ring at half its radius
    for (const double r : {0.5 * clearance_m, clearance_m}) {
      for (int k = 0; k < 36; ++k) {
        const double a = k * M_PI / 18.0;
        const Vec2 q = p + r * Vec2(std::cos(a), std::sin(a));
        if (!world.traversable(q)) {
          return "is closer than " + num(clearance_m) + " m (the robot's footprint) to an obstacle: the point (" +
                 num(q.x()) + ", " + num(q.y()) + ") lies " + cell_text(q) + "; move it into open space";
        }
      }
    }
  }
  return "";
}

}  // namespace

Scenario::Endpoint Scenario::endpoint(const std::string& spec, const std::string& flag) const {
  const double tolerance = snap_limit_m(graph_->options());
  Endpoint e;
  if (spec.find(',') != std::string::npos) {
    const std::optional<Vec2> p = parse_point(spec);
    if (!p) throw InputError(flag + " " + spec + ": expected an area id or a point x,y of two finite numbers in metres");
    e.requested = *p;
    if (const std::string why = blocked_reason(*world_, *p, 0.0); !why.empty()) {
      throw InputError(flag + " " + spec + ": the point " + why);
    }
    e.vertex = graph_->nearest_vertex(*p);
    if (e.vertex < 0) throw InputError(flag + " " + spec + ": the graph has no vertex");
  } else {
    e.vertex = resolve_endpoint(*graph_, spec, flag, world_->name);
    e.area = spec;
    e.requested = world_->areas[static_cast<std::size_t>(world_->find_area(spec))].poi;
  }
  e.snapped = graph_->position(e.vertex);
  e.snap_m = (e.snapped - e.requested).norm();
  if (e.area.empty() && e.snap_m > tolerance + 1e-9) {
    throw InputError(flag + " " + spec + ": the nearest graph vertex (" + num(e.snapped.x()) + ", " + num(e.snapped.y()) +
                     ") is " + num(e.snap_m) + " m away, farther than the snap tolerance " + num(tolerance) +
                     " m (the point is cut off from the lattice, or too close to an obstacle for the robot); "
                     "move it, use a finer --lattice, or raise --snap-tolerance");
  }
  return e;
}

Vec2 Scenario::point(const std::string& spec, const std::string& flag, double clearance_m) const {
  if (spec.find(',') != std::string::npos) {
    const std::optional<Vec2> p = parse_point(spec);
    if (!p) throw InputError(flag + " " + spec + ": expected an area id or a point x,y of two finite numbers in metres");
    if (const std::string why = blocked_reason(*world_, *p, clearance_m); !why.empty()) {
      throw InputError(flag + " " + spec + ": the point " + why);
    }
    return *p;
  }
  return graph_->position(vertex(spec, flag));
}

Scenario::Route Scenario::route(const Weights& w, const Vec2& from, const Vec2& to) const {
  const Path path = plan(w, graph_->nearest_vertex(from), graph_->nearest_vertex(to));
  Route r;
  r.points.push_back(from);
  for (const Waypoint& wp : waypoints(*graph_, path)) {
    r.points.push_back(wp.position_m);
    r.speed_mps.push_back(wp.speed_mps);
  }
  // the leg from the start to the first vertex at the first edge's speed, to the goal at the last one's
  const double first = r.speed_mps.size() > 1 ? r.speed_mps.front() : graph_->options().v_max_mps;
  r.speed_mps.insert(r.speed_mps.begin(), first);
  r.speed_mps.back() = r.speed_mps.size() > 2 ? r.speed_mps[r.speed_mps.size() - 2] : first;
  r.points.push_back(to);
  r.speed_mps.push_back(0);
  return r;
}

Path Scenario::plan(const Weights& w, int source, int target, SearchWorkspace& workspace) const {
  std::optional<Path> path = shortest_path(*graph_, constraints(), w, source, target, workspace);
  APLNAV_DEMAND_MSG(path.has_value(), "the lattice graph is strongly connected");
  return std::move(*path);
}

Path Scenario::plan(const Weights& w, int source, int target) const {
  SearchWorkspace workspace;
  return plan(w, source, target, workspace);
}

}  // namespace aplnav::planner
