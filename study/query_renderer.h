// The interaction phase's query images (the paper's Fig. 5) on the OSMesa renderer (render/): one
// offscreen context for the whole server and one compiled scene per world of the study (the
// conditions' worlds, each once), and per world the map with each participant's rules kept for their
// next queries (render::QueryImageCache: the last 64 rule sets, about 2 MB each). No HTTP here.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "study/engine.h"
#include "worlds/world.h"

namespace aplnav::render {
class GlContext;
}

namespace aplnav::study {

class OsmesaQueryRenderer : public QueryImageRenderer {
 public:
  // Builds the scene of each world (worlds loaded from the same file share one; they must outlive
  // the renderer); the OpenGL context and each world's renderer are made by prepare() or the first
  // image, on the thread that renders.
  // @throws InputError if a world's scene cannot be built, or there is no world.
  explicit OsmesaQueryRenderer(const std::vector<const World*>& worlds, int width = 1280, int height = 720);
  explicit OsmesaQueryRenderer(const World& world, int width = 1280, int height = 720)
      : OsmesaQueryRenderer(std::vector<const World*>{&world}, width, height) {}
  ~OsmesaQueryRenderer() override;

  void prepare() override;
  // @throws InputError for a world the renderer was not given.
  std::vector<std::uint8_t> render_png(const World& world, const RuleSet& rules, const nlohmann::json& query_info,
                                       const std::string& subtitle) override;

 private:
  struct Scene;
  // The context and the scene's renderer, made if not yet. Call with mutex_ held.
  void ready(Scene& scene);
  std::unique_ptr<render::GlContext> gl_;
  std::vector<std::unique_ptr<Scene>> scenes_;
  int width_, height_;
  std::mutex mutex_;
};

}  // namespace aplnav::study
