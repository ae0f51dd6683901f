// The interaction phase's query images (the paper's Fig. 5) on the OSMesa renderer (render/): one
// offscreen context and one compiled scene of the world for the whole server, and the map with each
// participant's rules kept for their next queries (render::QueryImageCache: the last 64 rule sets,
// about 2 MB each). No HTTP here.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "study/engine.h"
#include "worlds/world.h"

namespace aplnav::study {

class OsmesaQueryRenderer : public QueryImageRenderer {
 public:
  // Builds the world's scene; the OpenGL context is made by prepare() or the first image, on the
  // thread that renders.
  // @throws InputError if the world's scene cannot be built.
  explicit OsmesaQueryRenderer(const World& world, int width = 1280, int height = 720);
  ~OsmesaQueryRenderer() override;

  void prepare() override;
  std::vector<std::uint8_t> render_png(const RuleSet& rules, const nlohmann::json& query_info,
                                       const std::string& subtitle) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
};

}  // namespace aplnav::study
