// Composing the query image: one top-down view of the map plus a text panel on the right.
#include "render/query_image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>

#include "worlds/errors.h"

namespace aplnav::render {
namespace {

const RuleDrawing* find_rule(const std::vector<RuleDrawing>& rules, const std::string& id) {
  for (const RuleDrawing& r : rules) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

void check_path(const PathDrawing& path, const std::vector<RuleDrawing>& rules, const std::string& which) {
  if (path.points.size() < 2) {
    throw InputError("query image: path " + which + " has " + std::to_string(path.points.size()) +
                     " point(s); a path needs at least its start and its goal");
  }
  for (const std::string& id : path.violated) {
    if (!find_rule(rules, id)) {
      throw InputError("query image: path " + which + " violates rule '" + id +
                       "', which is not in the specification; the violated rules must be ids of its rules");
    }
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Where the parts of a query image go, and the metres per pixel of its map.
struct Layout {
  int panel_w = 0;
  PixelRect map_rect;
  TopDownView view;
  double m_per_px = 0;
};

Layout layout(const World& world, const QueryImageOptions& options) {
  Layout l;
  l.panel_w = query_panel_width(options.width);
  l.map_rect = PixelRect{0, 0, options.width - l.panel_w, options.height};
  l.view = whole_map_view(world);
  l.m_per_px = top_down_metres_per_pixel(l.map_rect, l.view);
  return l;
}

// The scene's paths, named and coloured as the image shows them, checked against its rules.
std::pair<PathDrawing, PathDrawing> named_paths(const QueryScene& scene) {
  PathDrawing a = scene.a, b = scene.b;
  if (a.name.empty()) a.name = "A";
  if (b.name.empty()) b.name = "B";
  a.color = palette::kPathA;
  b.color = palette::kPathB;
  check_path(a, scene.rules, a.name);
  check_path(b, scene.rules, b.name);
  return {std::move(a), std::move(b)};
}

// Every rule of the specification: the part of the map that depends on the rule set only.
void add_rules(Overlay& overlay, const std::vector<RuleDrawing>& rules, double mpp) {
  for (const RuleDrawing& rule : rules) draw_rule(overlay, rule, mpp);
}

// The query's own part of the map, above every rule: the violated rules highlighted, the paths, start
// and goal.
void add_query(Overlay& overlay, const QueryScene& scene, const PathDrawing& a, const PathDrawing& b, double mpp) {
  // the violated ones highlighted: A's wide band under B's narrow one
  for (const std::string& id : a.violated) {
    draw_highlight(overlay, find_rule(scene.rules, id)->polygon, a.color, 8.0, mpp, layer::kHighlight);
  }
  for (const std::string& id : b.violated) {
    draw_highlight(overlay, find_rule(scene.rules, id)->polygon, b.color, 3.5, mpp, layer::kHighlight + 0.005);
  }

  // the paths: A wider and below, B narrower on top, so that shared stretches show both colours
  draw_path(overlay, a, 9.0, mpp, layer::kPath);
  draw_path(overlay, b, 4.0, mpp, layer::kPath + 0.01);
  draw_endpoint(overlay, scene.start, "S  " + scene.start_label, true, mpp);
  draw_endpoint(overlay, scene.goal, "G  " + scene.goal_label, false, mpp);
}

SceneStyle map_style() {
  SceneStyle style;
  style.hide_dynamic = true;
  return style;
}

// The side panel: title, the two paths with duration and violations, then the legend.
void draw_panel(Renderer& renderer, const QueryScene& scene, const PathDrawing& a, const PathDrawing& b,
                const QueryImageOptions& options, int panel_w) {
  const PixelRect panel{options.width - panel_w, 0, panel_w, options.height};
  renderer.fill_rect(PixelRect{panel.left, 0, 2, options.height}, Rgba{0.7f, 0.7f, 0.7f, 1});
  const int x = panel.left + 16;
  const int text_w = panel_w - 32;
  int y = 14;
  const Font title_font = renderer.text_width(scene.title, Font::kBig) <= text_w ? Font::kBig : Font::kNormal;
  y += draw_wrapped(renderer, scene.title, x, y, text_w, palette::kText, title_font) + 4;
  if (!scene.subtitle.empty()) y += draw_wrapped(renderer, scene.subtitle, x, y, text_w, palette::kMutedText) + 4;
  y += 10;
  for (const PathDrawing* p : {&a, &b}) {
    y += draw_swatch_line(renderer, x, y, p->color, "Path " + p->name + "   " + format_duration(p->duration_s));
    if (!p->violation_notes.empty()) {
      // each broken rule with how much of it
      y += draw_wrapped(renderer, "violates:", x + 36, y, text_w - 36, palette::kText);
      for (const std::string& note : p->violation_notes) {
        y += draw_wrapped(renderer, note, x + 48, y, text_w - 48, palette::kText);
      }
    } else {
      const std::string v = p->violated.empty() ? "violates no rule" : "violates: " + join(p->violated);
      y += draw_wrapped(renderer, v, x + 36, y, text_w - 36, p->violated.empty() ? palette::kMutedText : palette::kText);
    }
    y += 12;
  }

  // legend of the map's symbols, as far as it fits
  y += 6;
  const int line = renderer.line_height() + 6;
  auto fits = [&] { return y + line <= options.height - 4; };
  if (fits()) {
    renderer.draw_text("Legend", x, y, palette::kMutedText);
    y += line + 2;
  }
  const struct {
    Rgba color;
    const char* text;
    bool outline;
  } entries[] = {{palette::kRoad, "road, arrow: direction", false},
                 {palette::kAvoid, "avoid zone", false},
                 {palette::kSpeed, "speed limit", false},
                 {a.color, "rule violated by A", true},
                 {b.color, "rule violated by B", true}};
  for (const auto& e : entries) {
    if (!fits()) break;
    y += draw_swatch_line(renderer, x, y, e.color, e.text, palette::kText, e.outline);
  }
  if (fits()) renderer.draw_text("S start   G goal", x, y + 4, palette::kMutedText);
}

// The rule set as drawn, as bytes: equal keys draw equal maps.
std::string rules_key(const std::vector<RuleDrawing>& rules) {
  std::string key;
  const auto put = [&key](const auto& value) { key.append(reinterpret_cast<const char*>(&value), sizeof value); };
  for (const RuleDrawing& r : rules) {
    put(r.id.size());
    key += r.id;
    put(static_cast<int>(r.kind));
    put(r.polygon.points.size());
    for (const Vec2& p : r.polygon.points) {
      put(p.x());
      put(p.y());
    }
    put(r.direction.x());
    put(r.direction.y());
    put(r.strength);
  }
  return key;
}

// A colour channel as the 8-bit framebuffer holds it.
std::uint8_t to_byte(float c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

// A key colour that no geom of `shapes` has, or nullopt if one of them is not opaque (it would blend
// with the key) or every candidate is taken.
std::optional<Rgba> key_colour(const Overlay& shapes) {
  for (const mjvGeom& g : shapes.geoms()) {
    if (g.rgba[3] < 0.995f) return std::nullopt;  // mjr_render's test for transparency
  }
  static constexpr Rgba kCandidates[] = {{0, 1, 1, 1}, {1, 0, 1, 1}, {0, 1, 0, 1}, {1, 1, 0, 1}};
  for (const Rgba& key : kCandidates) {
    const bool taken = std::any_of(shapes.geoms().begin(), shapes.geoms().end(), [&](const mjvGeom& g) {
      return to_byte(g.rgba[0]) == to_byte(key.r) && to_byte(g.rgba[1]) == to_byte(key.g) &&
             to_byte(g.rgba[2]) == to_byte(key.b);
    });
    if (!taken) return key;
  }
  return std::nullopt;
}

}  // namespace

int query_panel_width(int image_width) { return std::clamp(image_width * 27 / 100, 200, 420); }

QueryImage render_query_image(Renderer& renderer, const World& world, const QueryScene& scene,
                              const QueryImageOptions& options) {
  const auto [a, b] = named_paths(scene);
  const Layout l = layout(world, options);
  QueryImage out;
  out.map_rect = l.map_rect;
  out.m_per_px = l.m_per_px;

  // every rule, then the query's part above them
  Overlay overlay;
  add_rules(overlay, scene.rules, l.m_per_px);
  add_query(overlay, scene, a, b, l.m_per_px);

  // the map, then the panel
  renderer.begin(options.width, options.height, palette::kPanel);
  out.map = renderer.draw_scene(out.map_rect, l.view, map_style(), overlay);
  draw_panel(renderer, scene, a, b, options, l.panel_w);
  out.image = renderer.finish();
  return out;
}

QueryImageCache::QueryImageCache(Renderer& renderer, const World& world, QueryImageOptions options,
                                 std::size_t capacity)
    : renderer_(renderer), world_(world), options_(options), capacity_(capacity) {
  if (capacity_ == 0) APLNAV_FAIL("query image cache: the capacity must be at least one rule set");
}

const Image& QueryImageCache::map_of(const QueryScene& scene) {
  // a kept map, now the most recently used
  std::string key = rules_key(scene.rules);
  for (auto it = maps_.begin(); it != maps_.end(); ++it) {
    if (it->key == key) {
      maps_.splice(maps_.begin(), maps_, it);
      return maps_.front().pixels;
    }
  }

  // else drawn: the map with every rule and nothing of a query, in place of the least recently used
  const Layout l = layout(world_, options_);
  Overlay rules;
  add_rules(rules, scene.rules, l.m_per_px);
  renderer_.begin(options_.width, options_.height, palette::kPanel);
  renderer_.draw_scene(l.map_rect, l.view, map_style(), rules);
  if (maps_.size() >= capacity_) maps_.pop_back();
  maps_.push_front(Map{std::move(key), renderer_.read(l.map_rect)});
  ++maps_drawn_;
  return maps_.front().pixels;
}

QueryImage QueryImageCache::render(const QueryScene& scene) {
  const auto [a, b] = named_paths(scene);
  const Layout l = layout(world_, options_);
  Overlay query;
  add_query(query, scene, a, b, l.m_per_px);
  const Overlay shapes = query.shapes();

  // the key, unless this image cannot be composed exactly
  const std::optional<Rgba> key = renderer_.samples() == 0 ? key_colour(shapes) : std::nullopt;
  if (!key) {
    ++full_images_;
    return render_query_image(renderer_, world_, scene, options_);
  }
  const Image& map = map_of(scene);

  // the query's shapes over the obstacles (which may cover them), the key wherever neither is
  QueryImage out;
  out.map_rect = l.map_rect;
  out.m_per_px = l.m_per_px;
  SceneStyle style = map_style();
  style.hide_floor = true;
  style.obstacles = *key;
  style.background = *key;
  renderer_.begin(options_.width, options_.height, palette::kPanel);
  out.map = renderer_.draw_scene(l.map_rect, l.view, style, shapes);
  Image composed = renderer_.read(l.map_rect);

  // the kept map wherever the key shows; the map's corner lies in its margin, where no shape reaches,
  // so a corner off the key means the key does not come out as itself: then the image in full
  const std::uint8_t k[3] = {to_byte(key->r), to_byte(key->g), to_byte(key->b)};
  if (std::memcmp(composed.pixels.data(), k, 3) != 0) {
    ++full_images_;
    return render_query_image(renderer_, world_, scene, options_);
  }
  APLNAV_DEMAND(map.pixels.size() == composed.pixels.size());
  std::uint8_t* px = composed.pixels.data();
  const std::uint8_t* kept = map.pixels.data();
  for (std::size_t i = 0; i < composed.pixels.size(); i += 3) {
    if (px[i] == k[0] && px[i + 1] == k[1] && px[i + 2] == k[2]) std::memcpy(px + i, kept + i, 3);
  }

  // the composed map back into the image, then the labels and the panel as render_query_image draws them
  renderer_.draw_image(l.map_rect, composed);
  renderer_.draw_labels(out.map, query.labels());
  draw_panel(renderer_, scene, a, b, options_, l.panel_w);
  out.image = renderer_.finish();
  return out;
}

}  // namespace aplnav::render
