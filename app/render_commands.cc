// `aplnav render map|query|spec|run`: offscreen pictures of worlds, queries, specifications and runs.
// One OSMesa context and one renderer per command: their start-up costs most of a second.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "app/commands.h"
#include "app/flags.h"
#include "planner/scenario.h"
#include "render/grid_map_image.h"
#include "render/planner_drawing.h"
#include "render/query_image.h"
#include "render/run_frames.h"
#include "render/session_images.h"
#include "render/spec_image.h"
#include "render/world_scene.h"
#include "sim/simulation.h"
#include "worlds/errors.h"
#include "worlds/image_io.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;

// Flags every render command has.
struct PictureFlags {
  ScenarioFlags scenario;
  std::string robot;
  std::string out;
  int width = 1280;
  int height = 720;
};

void add_picture_flags(CLI::App* cmd, PictureFlags& f, bool out_is_dir, const char* session_help = nullptr) {
  ScenarioFlagSet set;
  set.session = session_help != nullptr;
  set.session_alias = "--log";
  if (session_help) set.session_help = session_help;
  add_scenario_flags(cmd, f.scenario, set);
  cmd->add_option("--robot", f.robot, "Robot URDF (default: models/diffdrive)");
  cmd->add_option("-o,--out", f.out, out_is_dir ? "Output folder" : "Output PNG")->required();
  cmd->add_option("--width", f.width, "Image width [px]")->capture_default_str();
  cmd->add_option("--height", f.height, "Image height [px]")->capture_default_str();
}

// The scenario (or a session and its scenario), the world's model and a renderer for it.
struct Setup {
  std::optional<planner::Scenario> scenario;
  std::optional<SessionInput> session;
  std::unique_ptr<render::ScratchDir> scene_dir;
  render::WorldModel model;
  std::unique_ptr<render::GlContext> gl;
  std::unique_ptr<render::Renderer> renderer;

  const World& world() const { return scenario->world(); }
};

void check_size(const PictureFlags& f) {
  if (f.width < 16 || f.height < 16 || f.width > 4096 || f.height > 4096) {
    throw InputError("--width " + std::to_string(f.width) + " --height " + std::to_string(f.height) +
                     ": image sides must be within 16..4096 pixels");
  }
}

// The scenario the flags name; the world's model through sim's scene builder, and one renderer for
// everything a command draws.
std::unique_ptr<Setup> load_setup(const PictureFlags& f, const CLI::App& cmd) {
  check_size(f);
  auto s = std::make_unique<Setup>();
  s->scenario = load_scenario(f.scenario, cmd, &s->session);
  s->scene_dir = std::make_unique<render::ScratchDir>("aplnav-render");
  s->model = render::build_world_model(s->world(), s->scene_dir->path(), f.robot);
  s->gl = std::make_unique<render::GlContext>();
  render::RendererOptions ro;
  ro.max_width = f.width;
  ro.max_height = f.height;
  s->renderer = std::make_unique<render::Renderer>(*s->gl, *s->model.model, ro);
  return s;
}

void write_image(const Image& image, const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  write_png(path, image.width, image.height, image.channels, image.pixels);
}

std::string violations(const render::PathDrawing& p) {
  std::string out;
  for (const auto& id : p.violated) out += (out.empty() ? "" : ", ") + id;
  return out.empty() ? "none" : out;
}

// ---- render map

struct MapFlags {
  PictureFlags pic;
  std::string view = "top";
  double azimuth_deg = 90, elevation_deg = -45, distance_m = 0;
  bool shadows = false;
  bool grid = false;
  double grid_step_m = 0;  // 0: chosen from the map's size
};

// The map with its metre grid, axes, scale bar and labelled areas.
int run_grid_map(const MapFlags& f, const CLI::App& cmd) {
  auto s = load_setup(f.pic, cmd);
  const World& world = s->world();
  render::GridMapOptions options;
  options.width = f.pic.width;
  options.height = f.pic.height;
  options.step_m = f.grid_step_m;
  const render::GridMapImage im =
      render::render_grid_map_image(*s->renderer, world, render::rule_drawings(s->scenario->rules()), options);
  write_image(im.image, f.pic.out);
  // centimetres, without trailing zeros
  auto cm = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    std::string t = buf;
    while (t.back() == '0') t.pop_back();
    if (t.back() == '.') t.pop_back();
    return t == "-0" ? std::string("0") : t;
  };
  std::printf("map of %s with a %g m grid of the map frame (x %s..%s, y %s..%s m; %zu areas, %zu rules) written to "
              "%s\n",
              world.name.c_str(), im.step_m, cm(im.min_corner.x()).c_str(), cm(im.max_corner.x()).c_str(),
              cm(im.min_corner.y()).c_str(), cm(im.max_corner.y()).c_str(), world.areas.size(),
              s->scenario->rules().rules.size(), f.pic.out.c_str());
  return 0;
}

int run_map(const MapFlags& f, const CLI::App& cmd) {
  if (f.view != "top" && f.view != "perspective") {
    throw InputError("--view " + f.view + ": expected top or perspective");
  }
  if (cmd.count("--grid-step") > 0 && !f.grid) throw InputError("--grid-step goes with --grid");
  if (f.grid) {
    if (f.view != "top") throw InputError("--grid draws the map from straight above; drop --view " + f.view);
    for (const char* flag : {"--azimuth", "--elevation", "--distance", "--shadows"}) {
      if (cmd.count(flag) > 0) throw InputError(std::string("--grid draws the map from straight above; drop ") + flag);
    }
    if (cmd.count("--grid-step") > 0 && !(f.grid_step_m > 0 && std::isfinite(f.grid_step_m))) {
      char given[32];
      std::snprintf(given, sizeof given, "%g", f.grid_step_m);
      throw InputError(std::string("--grid-step ") + given + ": give a grid step of more than 0 m");
    }
    return run_grid_map(f, cmd);
  }
  auto s = load_setup(f.pic, cmd);
  const World& world = s->world();
  const RuleSet& rules = s->scenario->rules();
  render::Overlay overlay;
  render::Renderer& r = *s->renderer;
  const render::PixelRect full{0, 0, f.pic.width, f.pic.height};
  r.begin(f.pic.width, f.pic.height, render::palette::kPanel);
  if (f.view == "top") {
    const render::TopDownView view = render::whole_map_view(world);
    const double mpp = render::top_down_metres_per_pixel(full, view);
    for (const auto& rule : render::rule_drawings(rules)) render::draw_rule(overlay, rule, mpp);
    render::SceneStyle style;
    style.hide_dynamic = true;
    r.draw_scene(full, view, style, overlay);
  } else {
    const Vec2 c = world.grid.rect().to_map(0.5 * world.grid.rect().size);
    render::PerspectiveView view;
    view.lookat = Eigen::Vector3d(c.x(), c.y(), 0);
    view.distance_m = f.distance_m > 0 ? f.distance_m : 0.8 * std::hypot(world.grid.width_m(), world.grid.height_m());
    view.azimuth_deg = f.azimuth_deg;
    view.elevation_deg = f.elevation_deg;
    render::SceneStyle style;
    style.shading = render::Shading::kLit;
    style.shadows = f.shadows;
    style.skybox = true;
    for (const auto& rule : render::rule_drawings(rules)) render::draw_rule(overlay, rule, 0.05);
    r.draw_scene(full, view, style, overlay);
  }
  write_image(r.finish(), f.pic.out);
  std::printf("map of %s (%s view, %zu rules) written to %s\n", world.name.c_str(), f.view.c_str(),
              rules.rules.size(), f.pic.out.c_str());
  return 0;
}

// ---- render query

struct QueryFlags {
  PictureFlags pic;
  std::string from, to;
  std::string a = "initial", b = "base";
  std::string iteration;  // K (1-based) or "all"
};

// The query of a logged iteration, or every query of the log into a folder.
int run_logged_query(const QueryFlags& f, const CLI::App& cmd) {
  for (const char* flag : {"--from", "--to", "--a", "--b"}) {
    if (cmd.count(flag) > 0) throw InputError(std::string("--session takes the query from the log; drop ") + flag);
  }
  int iteration = 0;
  if (f.iteration != "all") {
    try {
      std::size_t used = 0;
      iteration = std::stoi(f.iteration, &used);
      if (used != f.iteration.size()) iteration = 0;
    } catch (const std::exception&) {
      iteration = 0;
    }
    if (iteration < 1) {
      throw InputError("--iteration '" + f.iteration + "': expected a query number K >= 1 (1 for the first) or all");
    }
  }
  auto s = load_setup(f.pic, cmd);
  const learning::SessionLog& log = s->session->log;
  const int n = log.queries();
  const int first = iteration ? iteration : 1, last = iteration ? iteration : n;
  for (int k = first; k <= last; ++k) {
    const render::QueryScene scene = render::query_scene_from_log(log, *s->scenario, k);
    const render::QueryImage q =
        render::render_query_image(*s->renderer, s->world(), scene, render::QueryImageOptions{f.pic.width, f.pic.height});
    char name[32];
    std::snprintf(name, sizeof(name), "query_%02d.png", k);
    const std::string path = iteration ? f.pic.out : (fs::path(f.pic.out) / name).string();
    write_image(q.image, path);
    std::printf("%s on %s\n", scene.subtitle.c_str(), s->world().name.c_str());
    std::printf("  A (current): %.1f s, violates %s\n", scene.a.duration_s, violations(scene.a).c_str());
    std::printf("  B (alternative): %.1f s, violates %s\n", scene.b.duration_s, violations(scene.b).c_str());
    std::printf("  image written to %s\n", path.c_str());
  }
  if (!iteration && n == 0) std::printf("session log %s holds no queries: no images\n", log.path.c_str());
  return 0;
}

int run_query(const QueryFlags& f, const CLI::App& cmd) {
  if (!f.pic.scenario.session.empty()) return run_logged_query(f, cmd);
  if (f.from.empty() || f.to.empty()) {
    throw InputError("render query needs --from and --to, or --session LOG and --iteration");
  }
  if (!f.iteration.empty()) throw InputError("--iteration goes with --session");
  auto s = load_setup(f.pic, cmd);
  const planner::Scenario& sc = *s->scenario;
  const int source = sc.vertex(f.from, "--from");
  const int target = sc.vertex(f.to, "--to");
  render::QueryScene scene;
  scene.rules = render::rule_drawings(sc.rules());
  scene.a = render::path_drawing(sc.graph(), sc.constraints(), sc.plan(sc.weights(f.a), source, target), "A");
  scene.b = render::path_drawing(sc.graph(), sc.constraints(), sc.plan(sc.weights(f.b), source, target), "B");
  scene.start = sc.graph().position(source);
  scene.goal = sc.graph().position(target);
  scene.start_label = f.from;
  scene.goal_label = f.to;
  scene.subtitle = "task " + f.from + " -> " + f.to + "; A: " + f.a + " weights, B: " + f.b + " weights";
  const render::QueryImage q =
      render::render_query_image(*s->renderer, s->world(), scene, render::QueryImageOptions{f.pic.width, f.pic.height});
  write_image(q.image, f.pic.out);
  std::printf("query %s -> %s on %s\n", f.from.c_str(), f.to.c_str(), s->world().name.c_str());
  std::printf("  A (%s): %.1f s, violates %s\n", f.a.c_str(), scene.a.duration_s, violations(scene.a).c_str());
  std::printf("  B (%s): %.1f s, violates %s\n", f.b.c_str(), scene.b.duration_s, violations(scene.b).c_str());
  std::printf("  image written to %s\n", f.pic.out.c_str());
  return 0;
}

// ---- render spec

struct SpecFlags {
  PictureFlags pic;
  std::string weights;  // the final weights; "" = the rules alone
  std::string from, to;
};

int run_spec(const SpecFlags& f, const CLI::App& cmd) {
  if (!f.pic.scenario.session.empty() && !f.weights.empty()) {
    throw InputError("--session gives the final weights; drop --weights");
  }
  auto s = load_setup(f.pic, cmd);
  const planner::Scenario& sc = *s->scenario;
  if (f.from.empty() != f.to.empty()) throw InputError("--from and --to go together: give both or neither");
  render::SpecScene scene;
  // a session's rules by the name its log gives them
  const std::string rules = s->session ? s->session->log.context.rules : sc.rules_path();
  scene.title = "Specification of " + s->world().name + (rules.empty() ? " (no rules)" : ": " + rules);
  scene.rules = render::rule_drawings(sc.rules());
  const planner::Weights w0 = sc.constraints().initial_weights();
  std::optional<planner::Weights> w1;
  if (!f.weights.empty() || s->session) {
    w1 = s->session ? s->session->final_weights() : sc.weights(f.weights);
    scene.final_strengths = render::rule_strengths(sc.constraints(), static_cast<int>(sc.rules().rules.size()), w0, *w1,
                                                   render::map_crossing_time_s(sc.graph()));
    scene.right_caption = s->session ? "final specification (after the session)"
                                     : "final specification (" + f.weights + ")";
  }
  if (!f.from.empty()) {
    const int source = sc.vertex(f.from, "--from");
    const int target = sc.vertex(f.to, "--to");
    scene.left_path = render::path_drawing(sc.graph(), sc.constraints(), sc.plan(w0, source, target), "initial");
    scene.left_path->color = render::palette::kPathA;
    if (w1) {
      scene.right_path = render::path_drawing(sc.graph(), sc.constraints(), sc.plan(*w1, source, target), "final");
      scene.right_path->color = render::palette::kPathA;
    }
  }
  const render::SpecImage im =
      render::render_spec_image(*s->renderer, s->world(), scene, render::SpecImageOptions{f.pic.width, f.pic.height});
  write_image(im.image, f.pic.out);
  std::printf("specification of %s: %zu rules%s, written to %s\n", s->world().name.c_str(), sc.rules().rules.size(),
              w1 ? ", initial beside final" : "", f.pic.out.c_str());
  for (std::size_t i = 0; i < scene.final_strengths.size(); ++i) {
    std::printf("  %-24s importance left %.2f\n", sc.rules().rules[i].id.c_str(), scene.final_strengths[i]);
  }
  return 0;
}

// ---- render run

struct RunFlags {
  PictureFlags pic;
  std::string traj;
  double fps = 10;
  std::string view = "map";
  bool no_mp4 = false;
  std::string title;
};

int run_run(const RunFlags& f, const CLI::App& cmd) {
  if (f.view != "map" && f.view != "chase") throw InputError("--view " + f.view + ": expected map or chase");
  const auto trajectory = sim::read_trajectory_csv(f.traj);
  auto s = load_setup(f.pic, cmd);
  sim::Simulation simulation(s->model.scene.xml_path, s->model.robot);
  render::RunFramesInput input;
  input.trajectory = trajectory;
  input.rules = render::rule_drawings(s->scenario->rules());
  input.robot_radius_m = s->model.robot.footprint_radius_m;
  input.title = f.title.empty() ? fs::path(f.traj).filename().string() : f.title;
  render::RunFramesOptions options;
  options.width = f.pic.width;
  options.height = f.pic.height;
  options.fps = f.fps;
  options.view = f.view == "map" ? render::RunView::kMap : render::RunView::kChase;
  options.mp4 = !f.no_mp4;
  const render::RunFramesResult r =
      render::render_run_frames(*s->renderer, simulation, s->world(), input, options, f.pic.out);
  std::printf("run %s: %zu frames (%.3g s of %zu samples at %g fps) in %s\n", f.traj.c_str(), r.frames.size(),
              trajectory.back().t_s - trajectory.front().t_s, trajectory.size(), f.fps, f.pic.out.c_str());
  if (!r.mp4.empty()) {
    std::printf("  video %s\n", r.mp4.c_str());
  } else {
    std::printf("  no video: %s\n", r.mp4_note.c_str());
  }
  return 0;
}

}  // namespace

void add_render_commands(CLI::App& app, Action& action) {
  CLI::App* render = app.add_subcommand("render", "Offscreen pictures (OSMesa, MuJoCo's renderer): maps, queries, "
                                                  "specifications, runs");
  render->require_subcommand(1);

  // render map
  auto map = std::make_shared<MapFlags>();
  CLI::App* m = render->add_subcommand("map", "A world with its rules, top-down or in perspective");
  add_picture_flags(m, map->pic, false);
  m->add_option("--view", map->view, "top or perspective")->capture_default_str();
  m->add_option("--azimuth", map->azimuth_deg, "Perspective: camera azimuth [deg]")->capture_default_str();
  m->add_option("--elevation", map->elevation_deg, "Perspective: camera elevation [deg], negative from above")
      ->capture_default_str();
  m->add_option("--distance", map->distance_m, "Perspective: camera distance [m] (default: 0.8 x the map diagonal)");
  m->add_flag("--shadows", map->shadows, "Perspective: shadows (slow in software rendering)");
  m->add_flag("--grid", map->grid,
              "Top view with a metre grid of the map frame, labelled axes, a scale bar and the areas labelled");
  m->add_option("--grid-step", map->grid_step_m,
                "With --grid: the grid step [m] (default: 1, 2 or 5 x 10^k for at most 30 lines)");
  m->callback([map, m, &action] { action = [map, m] { return run_map(*map, *m); }; });

  // render query
  auto query = std::make_shared<QueryFlags>();
  CLI::App* q = render->add_subcommand("query", "The query image (Fig. 5): two paths of a task, rules, violations");
  add_picture_flags(q, query->pic, false,
                    "Session log (aplnav learn, aplnav study; alias --log): draw its query of --iteration");
  q->add_option("--iteration", query->iteration,
                "With --session: the query to draw, 1 for the first; 'all' draws every query as -o DIR/query_NN.png");
  q->add_option("--from", query->from, "Start area id (without --session)");
  q->add_option("--to", query->to, "Goal area id (without --session)");
  q->add_option("--a", query->a, "Weights of path A: initial, base or a weights JSON file")->capture_default_str();
  q->add_option("--b", query->b, "Weights of path B: initial, base or a weights JSON file")->capture_default_str();
  q->callback([query, q, &action] { action = [query, q] { return run_query(*query, *q); }; });

  // render spec
  auto spec = std::make_shared<SpecFlags>();
  CLI::App* sp = render->add_subcommand(
      "spec", "The specification image (Figs. 1, 6): rules; with --weights initial beside final, faded rules");
  add_picture_flags(sp, spec->pic, false,
                    "A finished session's log (aplnav learn, aplnav study; alias --log): its world, rules and final "
                    "weights");
  sp->add_option("--weights", spec->weights, "Final weights: a weights JSON file (or initial, base)");
  sp->add_option("--from", spec->from, "With --to: draw this task's path under each specification");
  sp->add_option("--to", spec->to, "Goal area id of that task");
  sp->callback([spec, sp, &action] { action = [spec, sp] { return run_spec(*spec, *sp); }; });

  // render run
  auto run = std::make_shared<RunFlags>();
  CLI::App* r = render->add_subcommand("run", "PNG frames (and MP4 when ffmpeg is present) of a trajectory CSV");
  add_picture_flags(r, run->pic, true);
  r->add_option("--traj", run->traj, "Trajectory CSV from `aplnav sim run --out`")->required();
  r->add_option("--fps", run->fps, "Frames per second of trajectory time")->capture_default_str();
  r->add_option("--view", run->view, "map (top-down) or chase (perspective behind the robot)")->capture_default_str();
  r->add_flag("--no-mp4", run->no_mp4, "Write the PNG frames only");
  r->add_option("--title", run->title, "Text shown on every frame (default: the CSV's name)");
  r->callback([run, r, &action] { action = [run, r] { return run_run(*run, *r); }; });
}

}  // namespace aplnav::app
