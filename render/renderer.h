// Offscreen images of a MuJoCo model with MuJoCo's own renderer: mjv_updateScene, overlay geoms appended
// to the scene, mjr_render into a viewport of the image, text with mjr_text, mjr_readPixels. One
// Renderer holds one mjrContext for one model (mjr_makeContext uploads the model: create it once and
// draw many images); it renders through a GlContext that the caller keeps alive.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "render/gl_context.h"
#include "render/overlay.h"
#include "render/projection.h"
#include "worlds/geometry.h"
#include "worlds/image_io.h"
#include "worlds/world.h"

namespace aplnav::render {

struct RendererOptions {
  int max_width = 1280;   // largest image [px]: the size of MuJoCo's offscreen buffer
  int max_height = 720;
  // multisampling of the offscreen buffer: 4 smooths edges but costs 3-4x in software rendering (bench:
  // about 160 ms instead of 55 ms for a 1280 x 720 query image on 2 idle cores, over 300 ms under load)
  int samples = 0;
  int font_scale = 150;   // mjtFontScale: 50, 100, 150, 200, 250 or 300
};

// A view straight down on a rectangle of the map. 2.2.2 has no orthographic camera: a free camera far
// above looks down through a narrow field of view, and the near and far planes are fitted tightly
// around the scene's height range for depth precision.
struct TopDownView {
  Vec2 min_corner = Vec2::Zero();  // the map region that must be visible [m]
  Vec2 max_corner = Vec2(1, 1);
  double fovy_deg = 4.0;           // narrower is closer to orthographic
  int margin_px = 8;               // free border around the region
  double max_height_m = 5.0;       // tallest point of the scene that must not be clipped [m]
};

// The size of one pixel [m] on the floor of a top-down view drawn into `rect`.
double top_down_metres_per_pixel(const PixelRect& rect, const TopDownView& view);

// A top-down view of a whole world's map.
TopDownView whole_map_view(const World& world);

// A free perspective camera looking at `lookat` from `distance` away.
struct PerspectiveView {
  Eigen::Vector3d lookat = Eigen::Vector3d::Zero();  // [m]
  double distance_m = 10.0;
  double azimuth_deg = 90.0;     // 90: looking towards +y
  double elevation_deg = -45.0;  // negative: from above
  double fovy_deg = 45.0;
};

enum class Shading {
  kFlat,  // every geom in its own colour, unlit (a map): what top-down pictures use
  kLit,   // the model's lights and materials
};

struct SceneStyle {
  Shading shading = Shading::kFlat;
  bool shadows = false;      // OSMesa renders in software: shadows and reflections cost most
  bool reflections = false;
  bool skybox = false;
  // flat colours of the model's own static geoms (alpha 0: keep the model's colour)
  Rgba floor{1.0f, 1.0f, 1.0f, 1.0f};
  Rgba obstacles{0.12f, 0.12f, 0.12f, 1.0f};
  // hide static geoms that collide with nothing: the areas and rules a world builder adds for viewers
  bool hide_decorations = true;
  // hide everything that moves (the robot): pictures of the map alone
  bool hide_dynamic = false;
  // hide the floor plane (the background shows where it was): passes that need only what lies on it
  bool hide_floor = false;
  // what surrounds the floor
  Rgba background{0.78f, 0.78f, 0.78f, 1.0f};
};

class Renderer {
 public:
  // Copies `model` (the copy's offscreen buffer is set to the options' size) and makes its mjrContext.
  // @throws InternalError for a non-positive size or an unsupported font scale.
  Renderer(GlContext& gl, const mjModel& model, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const mjModel& model() const { return *model_; }
  // The state that is drawn: set qpos (e.g. the robot's pose), then call forward().
  mjData& data() { return *data_; }
  void forward();

  int max_width() const { return options_.max_width; }
  int max_height() const { return options_.max_height; }
  int samples() const { return options_.samples; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Starts an image of width x height pixels (at most the maximum size), filled with `background`.
  // @throws InternalError if the size exceeds the maximum or is not positive.
  void begin(int width, int height, const Rgba& background);

  // Renders the model and the overlay into `rect` of the current image; returns where world points
  // land. Overlay labels are drawn too.
  Projection draw_scene(const PixelRect& rect, const TopDownView& view, const SceneStyle& style, const Overlay& overlay);
  Projection draw_scene(const PixelRect& rect, const PerspectiveView& view, const SceneStyle& style,
                        const Overlay& overlay);

  // 2D drawing on the current image, pixel coordinates from the top-left corner.
  void fill_rect(const PixelRect& rect, const Rgba& color);
  // Text whose top-left corner is (x, y); non-ASCII characters become '?'.
  void draw_text(const std::string& text, int x, int y, const Rgba& color, Font font = Font::kNormal);
  int text_width(const std::string& text, Font font = Font::kNormal) const;
  int line_height(Font font = Font::kNormal) const;

  // Draws the labels of an overlay at their anchors as draw_scene does, for a view drawn with
  // `projection` (the value draw_scene returned).
  void draw_labels(const Projection& projection, const std::vector<WorldLabel>& labels);

  // Reads `rect` of the current image back: RGB, rows top to bottom.
  // @throws InternalError if the rect is not inside the image.
  Image read(const PixelRect& rect);
  // Writes an RGB image (rows top to bottom) into `rect` of the current image, replacing what was there.
  // @throws InternalError if the image is not RGB of the rect's size or the rect is not inside the image.
  void draw_image(const PixelRect& rect, const Image& rgb);

  // Reads the current image back: RGB, rows top to bottom.
  Image finish();

  // For benchmarks: only mjr_render of the scene as the last draw_scene left it, plus mjr_readPixels of
  // the whole image, with no scene update, overlay, text or row flipping.
  void render_bare(unsigned char* rgb);

  // Geoms in the scene of the last draw_scene (model and overlay).
  int scene_geoms() const;

 private:
  Projection render_view(const PixelRect& rect, mjvCamera& camera, const SceneStyle& style, const Overlay& overlay,
                         const TopDownView* top_down);
  mjrRect gl_rect(const PixelRect& rect) const;

  GlContext& gl_;
  RendererOptions options_;
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  mjvScene scene_;
  mjvOption option_;
  mjrContext context_;
  int width_ = 0;
  int height_ = 0;
  PixelRect last_rect_;
};

}  // namespace aplnav::render
