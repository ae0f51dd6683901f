// `aplnav world check`, `aplnav world init` and `aplnav world rasterize`.
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/flags.h"
#include "models/robot_model.h"
#include "planner/readiness.h"
#include "sim/props.h"
#include "worlds/image_io.h"
#include "worlds/layout.h"
#include "worlds/world.h"
#include "worlds/world_init.h"

namespace aplnav::app {
namespace {

struct CheckOptions {
  std::string path;
  std::string grid_csv;
  bool unknown_free = false;
  ScenarioFlags scenario;  // the lattice a study would run on (--world is the path's other spelling)
};

int run_check(const CheckOptions& opt) {
  if (!opt.path.empty() && !opt.scenario.world.empty() && opt.path != opt.scenario.world) {
    throw InputError("world check " + opt.path + " --world " + opt.scenario.world +
                     ": two worlds given; name the world once, as the path or as --world");
  }
  planner::ScenarioOptions so = scenario_options(opt.scenario);
  so.world_options.unknown_is_obstacle = !opt.unknown_free;
  const std::string given = opt.path.empty() ? opt.scenario.world : opt.path;
  const std::string path = given.empty() ? default_world_dir() : given;
  const World world = load_world(path, so.world_options);
  for (const std::string& w : world.map.warnings) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  // the props as the scene builder will read them (mesh paths resolved, fields checked; meshes not loaded)
  const auto props = sim::load_props(world, models::PackagePath::with_defaults());
  const OccupancyGrid& g = world.grid;

  // count cells by value class
  std::size_t free_cells = 0, occupied = 0, unknown = 0, other = 0;
  for (const auto v : g.data()) {
    if (v == 0) ++free_cells;
    else if (v == 100) ++occupied;
    else if (v == -1) ++unknown;
    else ++other;
  }
  std::printf("world %s (%s)\n", world.name.c_str(), world.world_yaml.empty() ? world.map.yaml_path.c_str()
                                                                             : world.world_yaml.c_str());
  std::printf("  map        %s, mode %s, resolution %.3f m\n", world.map.image_path.c_str(),
              to_string(world.map.mode), g.resolution());
  std::printf("  size       %.2f x %.2f m (%d x %d cells), origin (%.3f, %.3f)", g.width_m(), g.height_m(),
              g.width(), g.height(), g.origin().x(), g.origin().y());
  if (g.yaw() != 0.0) std::printf(", turned by yaw %.4f rad", g.yaw());
  std::printf("\n");
  std::printf("  cells      %zu free, %zu occupied, %zu unknown%s", free_cells, occupied, unknown,
              world.unknown_is_obstacle ? " (as obstacles)" : " (as free)");
  if (other) std::printf(", %zu intermediate", other);
  std::printf("\n  free       %.1f%% of the map traversable\n", 100.0 * world.free_fraction());
  std::printf("  components %d connected part%s of free space\n", world.component_count(),
              world.component_count() == 1 ? "" : "s");

  // areas by kind
  std::printf("  areas      %zu\n", world.areas.size());
  for (const AreaKind kind : all_area_kinds()) {
    std::string ids;
    int count = 0;
    for (const Area& a : world.areas) {
      if (a.kind != kind) continue;
      ++count;
      ids += (ids.empty() ? "" : ", ") + a.id + (a.endpoint ? "*" : "") + (a.impassable ? "!" : "");
    }
    if (count) std::printf("    %-24s %d: %s\n", to_string(kind), count, ids.c_str());
  }
  int endpoints = 0;
  for (const Area& a : world.areas) endpoints += a.endpoint;
  if (!world.areas.empty()) std::printf("    (* task endpoint, ! impassable)\n");
  std::printf("  tasks      %zu (between %d endpoint areas)\n", world.tasks.size(), endpoints);
  if (!props.empty()) std::printf("  props      %zu\n", props.size());

  if (!opt.grid_csv.empty()) {
    write_grid_csv(g, opt.grid_csv);
    std::printf("  grid       written to %s\n", opt.grid_csv.c_str());
  }
  std::printf("valid\n");

  // what a study needs: every task endpoint snaps, every task has a path, no point of interest enclosed
  const planner::Readiness r = planner::check_readiness(world, so);
  const planner::LatticeOptions& l = r.lattice;
  std::printf("  lattice    %g m, radius %g m, %d-connected: %d vertices, built in %.3f s\n", l.spacing_m,
              l.robot_radius_m, l.connectivity, r.vertices, r.build_s);
  if (!r.no_tasks.empty()) {
    std::printf("%s\n", r.message().c_str());
    return 1;
  }
  std::printf("  snapping   %d endpoint area%s within %g m%s; farthest %.2f m (%s)\n", r.endpoint_areas,
              r.endpoint_areas == 1 ? "" : "s", r.snap_limit_m, l.snap_tolerance_m > 0.0 ? "" : " (two lattice steps)",
              r.farthest_snap_m, r.farthest_area.c_str());
  if (!r.ready()) {
    std::printf("%s\n", r.message().c_str());
    return 1;
  }
  std::string tried;
  for (const planner::LatticeTrial& t : r.search) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%g", tried.empty() ? "" : ", ", t.spacing_m);
    tried += buf;
  }
  std::printf("  coarsest   --lattice %g m: every task works (%d vertices, the graph builds in %.3f s); tried %s m\n",
              r.coarsest->spacing_m, r.coarsest->vertices, r.coarsest->build_s, tried.c_str());
  std::printf("ready for a study: all %d tasks have a path, every endpoint snaps within tolerance, no point of "
              "interest is enclosed\n", r.tasks);
  return 0;
}

// ---- world init

struct InitOptions {
  std::string map;
  std::string out;
  bool force = false;
  bool unknown_free = false;
};

int run_init(const InitOptions& opt) {
  WorldInitOptions wopt;
  wopt.unknown_is_obstacle = !opt.unknown_free;
  const WorldSkeleton s = write_world_skeleton(opt.map, opt.out, opt.force, wopt);
  for (const std::string& w : s.map.map.warnings) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  const OccupancyGrid& g = s.map.grid;
  std::printf("world skeleton for %s written to %s\n", opt.map.c_str(), opt.out.c_str());
  std::printf("  map        %.2f x %.2f m (%d x %d cells), %zu connected part%s of free space, the largest %.1f m^2\n",
              g.width_m(), g.height_m(), g.width(), g.height(), s.parts.size(), s.parts.size() == 1 ? "" : "s",
              s.parts.front().area_m2);
  std::printf("  areas      %zu examples, one of each kind:", s.examples.size());
  for (const Area& a : s.examples) std::printf(" %s", a.id.c_str());
  std::printf("\n  next       edit the areas; aplnav render map --world %s --grid -o grid.png shows the map's "
              "coordinates\n",
              opt.out.c_str());
  return 0;
}

}  // namespace

void add_world_commands(CLI::App& app, Action& action) {
  CLI::App* world = app.add_subcommand("world", "Check and build worlds (facility maps, areas, tasks)");
  world->require_subcommand(1);

  // world check
  auto check = std::make_shared<CheckOptions>();
  CLI::App* c = world->add_subcommand(
      "check",
      "Load a world, print its summary and whether it is ready for a study on the lattice flags: every task "
      "endpoint snaps within --snap-tolerance, every task has a path, no point of interest is enclosed; with "
      "the coarsest lattice at which every task works (exit 0 ready, 1 not usable for a study, 2 on an error)");
  c->add_option("path", check->path,
                "World folder, world.yaml, or a bare ROS map.yaml (default: the embedded facility)");
  c->add_option("--grid", check->grid_csv,
                "Write the occupancy grid as loaded to this CSV (0 free, 100 occupied, -1 unknown; "
                "first line is the bottom row of the image)");
  c->add_flag("--unknown-free", check->unknown_free,
              "Treat unknown cells as free (default: obstacles) unless world.yaml says otherwise");
  ScenarioFlagSet set;
  set.rules = false;
  set.session = false;
  add_scenario_flags(c, check->scenario, set);
  c->callback([check, &action] { action = [check] { return run_check(*check); }; });

  // world init
  auto init = std::make_shared<InitOptions>();
  CLI::App* i = world->add_subcommand(
      "init", "Write a commented skeleton world.yaml for a ROS map: its free space, one example area of each kind");
  i->add_option("map", init->map, "The ROS map_server map.yaml")->required();
  i->add_option("-o,--out", init->out, "The world.yaml to write (the map is named relative to its folder)")
      ->required();
  i->add_flag("--force", init->force, "Replace the output file if it exists");
  i->add_flag("--unknown-free", init->unknown_free,
              "Treat unknown cells as free (writes unknown_is_obstacle: false)");
  i->callback([init, &action] { action = [init] { return run_init(*init); }; });

  // world rasterize
  auto layout_path = std::make_shared<std::string>();
  auto out_path = std::make_shared<std::string>();
  CLI::App* r = world->add_subcommand("rasterize", "Generate a map image (PGM) from a layout.yaml floor plan");
  r->add_option("layout", *layout_path, "The layout.yaml")->required();
  r->add_option("-o,--out", *out_path, "The PGM to write")->required();
  r->callback([layout_path, out_path, &action] {
    action = [layout_path, out_path] {
      const Layout layout = load_layout(*layout_path);
      int w = 0, h = 0;
      const auto image = rasterize(layout, w, h);
      write_pgm(*out_path, w, h, image, "generated by aplnav world rasterize from layout.yaml");
      std::printf("wrote %s (%d x %d cells at %.3f m)\n", out_path->c_str(), w, h, layout.resolution_m);
      return 0;
    };
  });
}

}  // namespace aplnav::app
