// The Renderer: one mjrContext for one model copy, images composed of scene views and 2D drawing.
#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>
#include "worlds/errors.h"

namespace aplnav::render {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
// MuJoCo's font tables cover codes 0..126
constexpr int kFontTable = 127;

int mj_font(Font font) {
  switch (font) {
    case Font::kShadow: return mjFONT_SHADOW;
    case Font::kBig: return mjFONT_BIG;
    case Font::kNormal: break;
  }
  return mjFONT_NORMAL;
}

std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 32 || u >= kFontTable) c = '?';
  }
  return out;
}

CameraModel camera_model(const mjvGLCamera& c) {
  CameraModel m;
  m.pos = Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
  m.forward = Eigen::Vector3d(c.forward[0], c.forward[1], c.forward[2]).normalized();
  m.up = Eigen::Vector3d(c.up[0], c.up[1], c.up[2]).normalized();
  m.frustum_center = c.frustum_center;
  m.frustum_bottom = c.frustum_bottom;
  m.frustum_top = c.frustum_top;
  m.frustum_near = c.frustum_near;
  m.frustum_far = c.frustum_far;
  return m;
}

}  // namespace

double top_down_metres_per_pixel(const PixelRect& rect, const TopDownView& view) {
  const Vec2 size = (view.max_corner - view.min_corner).cwiseMax(Vec2(1e-6, 1e-6));
  const double avail_w = std::max(1, rect.width - 2 * view.margin_px);
  const double avail_h = std::max(1, rect.height - 2 * view.margin_px);
  return 1.0 / std::min(avail_w / size.x(), avail_h / size.y());
}

TopDownView whole_map_view(const World& world) {
  TopDownView view;
  // the map frame's axes across the picture: a map turned by its yaw shows turned, within its bounds
  view.min_corner = world.grid.rect().bounds_min();
  view.max_corner = world.grid.rect().bounds_max();
  return view;
}

Renderer::Renderer(GlContext& gl, const mjModel& model, const RendererOptions& options) : gl_(gl), options_(options) {
  // check the options before touching OpenGL
  if (options.max_width <= 0 || options.max_height <= 0) {
    APLNAV_FAIL("renderer: the image size must be positive, got " + std::to_string(options.max_width) +
                                " x " + std::to_string(options.max_height));
  }
  static constexpr int kScales[] = {50, 100, 150, 200, 250, 300};
  if (std::find(std::begin(kScales), std::end(kScales), options.font_scale) == std::end(kScales)) {
    APLNAV_FAIL("renderer: font scale must be 50, 100, 150, 200, 250 or 300, got " +
                                std::to_string(options.font_scale));
  }
  if (options.samples < 0 || options.samples > 16) {
    APLNAV_FAIL("renderer: samples must be within 0..16, got " + std::to_string(options.samples));
  }
  gl_.make_current();

  // our own copy of the model: its offscreen buffer size and field of view are ours to set
  model_.reset(mj_copyModel(nullptr, &model));
  if (!model_) APLNAV_FAIL("renderer: cannot copy the MuJoCo model");
  model_->vis.global.offwidth = options.max_width;
  model_->vis.global.offheight = options.max_height;
  model_->vis.quality.offsamples = options.samples;
  data_.reset(mj_makeData(model_.get()));
  if (!data_) APLNAV_FAIL("renderer: cannot allocate mjData");
  mj_forward(model_.get(), data_.get());

  // abstract scene and OpenGL resources
  mjv_defaultScene(&scene_);
  mjv_makeScene(model_.get(), &scene_, model_->ngeom + 1000);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  mjr_makeContext(model_.get(), &context_, options.font_scale);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    APLNAV_FAIL("renderer: MuJoCo has no offscreen framebuffer in this OpenGL context");
  }
}

Renderer::~Renderer() {
  gl_.make_current();
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void Renderer::forward() { mj_forward(model_.get(), data_.get()); }

mjrRect Renderer::gl_rect(const PixelRect& rect) const {
  return mjrRect{rect.left, height_ - rect.top - rect.height, rect.width, rect.height};
}

void Renderer::begin(int width, int height, const Rgba& background) {
  if (width <= 0 || height <= 0 || width > options_.max_width || height > options_.max_height) {
    APLNAV_FAIL("renderer: image size " + std::to_string(width) + " x " + std::to_string(height) +
                                " is outside 1 x 1 .. " + std::to_string(options_.max_width) + " x " +
                                std::to_string(options_.max_height));
  }
  gl_.make_current();
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  width_ = width;
  height_ = height;
  mjr_rectangle(mjrRect{0, 0, width, height}, background.r, background.g, background.b, 1.0f);
}

Projection Renderer::draw_scene(const PixelRect& rect, const TopDownView& view, const SceneStyle& style,
                                const Overlay& overlay) {
  const Vec2 center = 0.5 * (view.min_corner + view.max_corner);

  // the camera height at which the region fits inside the margin
  const double visible_h = rect.height * top_down_metres_per_pixel(rect, view);
  const double tan_half = std::tan(0.5 * view.fovy_deg * kDegToRad);
  const double distance = 0.5 * visible_h / tan_half;

  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  camera.lookat[0] = center.x();
  camera.lookat[1] = center.y();
  camera.lookat[2] = 0.0;
  camera.distance = distance;
  camera.azimuth = 90.0;    // image up is +y
  camera.elevation = -90.0; // straight down
  model_->vis.global.fovy = static_cast<float>(view.fovy_deg);
  return render_view(rect, camera, style, overlay, &view);
}

Projection Renderer::draw_scene(const PixelRect& rect, const PerspectiveView& view, const SceneStyle& style,
                                const Overlay& overlay) {
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) camera.lookat[i] = view.lookat[i];
  camera.distance = view.distance_m;
  camera.azimuth = view.azimuth_deg;
  camera.elevation = view.elevation_deg;
  model_->vis.global.fovy = static_cast<float>(view.fovy_deg);
  return render_view(rect, camera, style, overlay, nullptr);
}

Projection Renderer::render_view(const PixelRect& rect, mjvCamera& camera, const SceneStyle& style,
                                 const Overlay& overlay, const TopDownView* top_down) {
  if (width_ == 0) APLNAV_FAIL("renderer: draw_scene before begin");
  gl_.make_current();
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);

  // room for the model's geoms, MuJoCo's decorations, the overlay and the background
  const int needed = model_->ngeom + 64 + static_cast<int>(overlay.geoms().size()) + 1;
  if (needed > scene_.maxgeom) {
    mjv_freeScene(&scene_);
    mjv_makeScene(model_.get(), &scene_, needed + needed / 2);
  }
  mjv_updateScene(model_.get(), data_.get(), &option_, nullptr, &camera, mjCAT_ALL, &scene_);

  // restyle the model's geoms: flat map colours, decorations hidden
  const bool flat = style.shading == Shading::kFlat;
  int kept = 0;
  for (int i = 0; i < scene_.ngeom; ++i) {
    mjvGeom g = scene_.geoms[i];
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < model_->ngeom) {
      const int id = g.objid;
      const bool is_static = model_->body_weldid[model_->geom_bodyid[id]] == 0;
      const bool plane = model_->geom_type[id] == mjGEOM_PLANE;
      if (!is_static && style.hide_dynamic) continue;
      if (plane && style.hide_floor) continue;
      if (is_static && style.hide_decorations && !plane && model_->geom_contype[id] == 0 &&
          model_->geom_conaffinity[id] == 0) {
        continue;
      }
      if (flat && is_static) {
        const Rgba& c = plane ? style.floor : style.obstacles;
        if (c.a > 0) {
          g.rgba[0] = c.r;
          g.rgba[1] = c.g;
          g.rgba[2] = c.b;
          g.rgba[3] = c.a;
          g.texid = -1;
        }
      }
    }
    if (flat) {
      g.emission = 1.0f;
      g.specular = 0.0f;
      g.reflectance = 0.0f;
    }
    scene_.geoms[kept++] = g;
  }
  scene_.ngeom = kept;
  // flat: one light that lights nothing (with no light at all, mjr_render adds 0.3 ambient), so that
  // emission 1 gives each geom exactly its colour
  if (flat) {
    scene_.nlight = 1;
    mjvLight& dark = scene_.lights[0];
    dark = mjvLight{};
    dark.dir[2] = -1.0f;
    dark.directional = 1;
    dark.castshadow = 0;
    dark.attenuation[0] = 1.0f;
  }

  // top-down: both eyes on the axis, near and far planes tight around the scene's heights
  if (top_down) {
    const double tan_half = std::tan(0.5 * top_down->fovy_deg * kDegToRad);
    for (mjvGLCamera& c : scene_.camera) {
      const double height = c.pos[2];
      c.pos[0] = static_cast<float>(camera.lookat[0]);
      c.pos[1] = static_cast<float>(camera.lookat[1]);
      c.forward[0] = 0.0f;
      c.forward[1] = 0.0f;
      c.forward[2] = -1.0f;
      c.up[0] = 0.0f;
      c.up[1] = 1.0f;
      c.up[2] = 0.0f;
      c.frustum_near = static_cast<float>(std::max(0.01, height - top_down->max_height_m - 1.0));
      c.frustum_far = static_cast<float>(height + 2.0);
      c.frustum_top = static_cast<float>(c.frustum_near * tan_half);
      c.frustum_bottom = -c.frustum_top;
      c.frustum_center = 0.0f;
    }
  }
  const mjvGLCamera eye = mjv_averageCamera(&scene_.camera[0], &scene_.camera[1]);
  const Eigen::Vector3d eye_pos(eye.pos[0], eye.pos[1], eye.pos[2]);

  // flat views get a background below the floor, so that beyond the map is not black
  auto append = [&](mjvGeom g) {
    const Eigen::Vector3d p(g.pos[0], g.pos[1], g.pos[2]);
    g.camdist = static_cast<float>((p - eye_pos).norm());
    g.emission = flat ? 1.0f : 0.4f;
    scene_.geoms[scene_.ngeom++] = g;
  };
  if (flat) {
    Overlay back;
    back.rectangle(Vec2(eye.pos[0], eye.pos[1]), Vec2(1e4, 1e4), 0.0, style.background, -0.05);
    append(back.geoms().front());
  }
  for (const mjvGeom& g : overlay.geoms()) append(g);

  // render
  scene_.flags[mjRND_SHADOW] = style.shadows;
  scene_.flags[mjRND_REFLECTION] = style.reflections;
  scene_.flags[mjRND_SKYBOX] = style.skybox;
  last_rect_ = rect;
  mjr_render(gl_rect(rect), &scene_, &context_);
  const Projection projection(camera_model(eye), rect);

  // labels at their projected anchors
  draw_labels(projection, overlay.labels());
  return projection;
}

void Renderer::draw_labels(const Projection& projection, const std::vector<WorldLabel>& labels) {
  for (const WorldLabel& label : labels) {
    const auto px = projection.to_pixel(label.p_W);
    if (!px) continue;
    const int w = text_width(label.text, label.font);
    const int h = line_height(label.font);
    int x = static_cast<int>(std::lround(px->x()));
    int y = static_cast<int>(std::lround(px->y()));
    switch (label.anchor) {
      case Anchor::kCenter:
        x -= w / 2;
        y -= h / 2;
        break;
      case Anchor::kAbove:
        x -= w / 2;
        y -= h + h / 2;
        break;
      case Anchor::kLeft:
        y -= h / 2;
        break;
    }
    if (label.background.a > 0) fill_rect(PixelRect{x - 3, y - 2, w + 6, h + 4}, label.background);
    draw_text(label.text, x, y, label.color, label.font);
  }
}

void Renderer::fill_rect(const PixelRect& rect, const Rgba& color) {
  gl_.make_current();
  mjr_rectangle(gl_rect(rect), color.r, color.g, color.b, color.a);
}

int Renderer::text_width(const std::string& text, Font font) const {
  int w = 0;
  for (const char c : printable(text)) {
    const auto u = static_cast<unsigned char>(c);
    w += font == Font::kBig ? context_.charWidthBig[u] : context_.charWidth[u];
  }
  return w;
}

int Renderer::line_height(Font font) const {
  return font == Font::kBig ? context_.charHeightBig : context_.charHeight;
}

void Renderer::draw_text(const std::string& text, int x, int y, const Rgba& color, Font font) {
  if (text.empty()) return;
  gl_.make_current();
  // mjr_text places text in the current viewport's unit square: set a viewport one pixel larger than the
  // text's box (an invisible rectangle does it) and start one pixel in, inside the clip volume
  const std::string s = printable(text);
  const int w = text_width(s, font) + 2;
  const int h = line_height(font) + 2;
  mjr_rectangle(mjrRect{x - 1, height_ - y - h + 1, w, h}, 0, 0, 0, 0);
  mjr_text(mj_font(font), s.c_str(), &context_, 1.0f / w, 1.0f / h, color.r, color.g, color.b);
}

Image Renderer::read(const PixelRect& rect) {
  if (rect.width <= 0 || rect.height <= 0 || rect.left < 0 || rect.top < 0 || rect.left + rect.width > width_ ||
      rect.top + rect.height > height_) {
    APLNAV_FAIL("renderer: cannot read " + std::to_string(rect.width) + " x " + std::to_string(rect.height) +
                " pixels at (" + std::to_string(rect.left) + ", " + std::to_string(rect.top) + ") of a " +
                std::to_string(width_) + " x " + std::to_string(height_) + " image");
  }
  gl_.make_current();
  std::vector<unsigned char> rgb(static_cast<std::size_t>(rect.width) * rect.height * 3);
  mjr_readPixels(rgb.data(), nullptr, gl_rect(rect), &context_);

  // OpenGL rows run bottom to top
  Image image;
  image.width = rect.width;
  image.height = rect.height;
  image.channels = 3;
  image.pixels.resize(rgb.size());
  const std::size_t row = static_cast<std::size_t>(rect.width) * 3;
  for (int y = 0; y < rect.height; ++y) {
    std::copy_n(rgb.data() + static_cast<std::size_t>(rect.height - 1 - y) * row, row, image.pixels.data() + y * row);
  }
  return image;
}

void Renderer::draw_image(const PixelRect& rect, const Image& rgb) {
  if (rgb.channels != 3 || rgb.width != rect.width || rgb.height != rect.height ||
      rgb.pixels.size() != static_cast<std::size_t>(rect.width) * rect.height * 3) {
    APLNAV_FAIL("renderer: draw_image needs an RGB image of " + std::to_string(rect.width) + " x " +
                std::to_string(rect.height) + " pixels, got " + std::to_string(rgb.width) + " x " +
                std::to_string(rgb.height) + " with " + std::to_string(rgb.channels) + " channels");
  }
  if (rect.left < 0 || rect.top < 0 || rect.left + rect.width > width_ || rect.top + rect.height > height_) {
    APLNAV_FAIL("renderer: draw_image outside the " + std::to_string(width_) + " x " + std::to_string(height_) +
                " image");
  }
  gl_.make_current();
  // OpenGL rows run bottom to top
  std::vector<unsigned char> flipped(rgb.pixels.size());
  const std::size_t row = static_cast<std::size_t>(rect.width) * 3;
  for (int y = 0; y < rect.height; ++y) {
    std::copy_n(rgb.pixels.data() + static_cast<std::size_t>(rect.height - 1 - y) * row, row, flipped.data() + y * row);
  }
  mjr_drawPixels(flipped.data(), nullptr, gl_rect(rect), &context_);
}

Image Renderer::finish() { return read(PixelRect{0, 0, width_, height_}); }

void Renderer::render_bare(unsigned char* rgb) {
  gl_.make_current();
  mjr_render(gl_rect(last_rect_), &scene_, &context_);
  mjr_readPixels(rgb, nullptr, mjrRect{0, 0, width_, height_}, &context_);
}

int Renderer::scene_geoms() const { return scene_.ngeom; }

}  // namespace aplnav::render
