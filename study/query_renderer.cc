// Query images for the study interface through render/query_image.h (study/query_renderer.h).
#include "study/query_renderer.h"

#include <algorithm>
#include <cstdlib>

#include "render/gl_context.h"
#include "render/map_drawing.h"
#include "render/planner_drawing.h"
#include "render/query_image.h"
#include "render/world_scene.h"
#include "worlds/errors.h"
#include "worlds/image_io.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

render::PathDrawing path_drawing(const json& path, const std::string& name, const render::Rgba& color,
                                 const RuleSet& rules) {
  render::PathDrawing d;
  d.name = name;
  for (const json& p : path.at("points")) d.points.emplace_back(p[0].get<double>(), p[1].get<double>());
  d.duration_s = path.at("time_s");
  for (const json& id : path.at("violated")) d.violated.push_back(id);
  // how much of each broken rule (the learner's features), when the query says
  if (path.contains("violations")) {
    for (const json& v : path.at("violations")) {
      const int k = rules.find(v.at("rule").get<std::string>());
      if (k < 0) continue;
      d.violation_notes.push_back(
          render::violation_note(rules.rules[static_cast<std::size_t>(k)], v.at("length_m"), v.at("time_s")));
    }
  }
  d.color = color;
  return d;
}

}  // namespace

// One world's scene, its renderer on the shared context and its cache of maps with rules.
struct OsmesaQueryRenderer::Scene {
  const World& world;
  render::ScratchDir dir{"aplnav-serve-scene"};
  render::WorldModel model;
  std::unique_ptr<render::Renderer> renderer;
  // the map with a participant's rules, drawn at their first query and kept for the next ones
  std::unique_ptr<render::QueryImageCache> cache;

  explicit Scene(const World& w) : world(w), model(render::build_world_model(w, dir.path())) {}
};

OsmesaQueryRenderer::OsmesaQueryRenderer(const std::vector<const World*>& worlds, int width, int height)
    : width_(width), height_(height) {
  if (worlds.empty()) throw InputError("the query renderer needs at least one world");
  // each world's scene once (worlds loaded from one file draw alike)
  for (const World* w : worlds) {
    const bool known = std::any_of(scenes_.begin(), scenes_.end(), [&](const auto& s) {
      return s->world.source_file() == w->source_file() && s->world.unknown_is_obstacle == w->unknown_is_obstacle;
    });
    if (!known) scenes_.push_back(std::make_unique<Scene>(*w));
  }
  // llvmpipe rasterises on the thread that draws, with no threads of its own, unless the user says
  // otherwise: the images are drawn on one thread while the learners' workers use the other cores,
  // and llvmpipe's own threads only added their overhead (BM_StudyNoPause/20 on 2 cores: median
  // 245-255 ms this way, 279-315 ms with a thread per core; one image alone takes no longer).
  // Mesa reads it when the process' first context is made, which prepare() does after this; set here,
  // before the server starts its threads, since setenv is not safe beside other threads' getenv.
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
}

OsmesaQueryRenderer::~OsmesaQueryRenderer() {
  // the renderers before the context they live in
  scenes_.clear();
  gl_.reset();
}

void OsmesaQueryRenderer::ready(Scene& sc) {
  if (!gl_) gl_ = std::make_unique<render::GlContext>();
  if (sc.renderer) return;
  render::RendererOptions options;
  options.max_width = width_;
  options.max_height = height_;
  sc.renderer = std::make_unique<render::Renderer>(*gl_, *sc.model.model, options);
  sc.cache = std::make_unique<render::QueryImageCache>(*sc.renderer, sc.world, render::QueryImageOptions{width_, height_});
}

void OsmesaQueryRenderer::prepare() {
  std::lock_guard lock(mutex_);
  for (auto& sc : scenes_) ready(*sc);
}

std::vector<std::uint8_t> OsmesaQueryRenderer::render_png(const World& world, const RuleSet& rules, const json& info,
                                                          const std::string& subtitle) {
  std::lock_guard lock(mutex_);
  // the world's scene, ready
  const auto it = std::find_if(scenes_.begin(), scenes_.end(), [&](const auto& s) {
    return &s->world == &world ||
           (s->world.source_file() == world.source_file() && s->world.unknown_is_obstacle == world.unknown_is_obstacle);
  });
  if (it == scenes_.end()) throw InputError("the query renderer has no scene of world '" + world.name + "'");
  Scene& sc = **it;
  ready(sc);
  render::QueryScene scene;
  scene.subtitle = subtitle;
  scene.rules = render::rule_drawings(rules);
  scene.a = path_drawing(info.at("paths").at("A"), "A", render::palette::kPathA, rules);
  scene.b = path_drawing(info.at("paths").at("B"), "B", render::palette::kPathB, rules);
  scene.start = scene.a.points.front();
  scene.goal = scene.a.points.back();
  // the areas' display names (the query keeps their ids)
  const auto shown = [&](const std::string& id) {
    const int i = world.find_area(id);
    return i < 0 ? id : world.areas[static_cast<std::size_t>(i)].display_name();
  };
  scene.start_label = shown(info.at("from"));
  scene.goal_label = shown(info.at("to"));
  const render::QueryImage image = sc.cache->render(scene);
  return encode_png(image.image.width, image.image.height, image.image.channels, image.image.pixels);
}

}  // namespace aplnav::study
