// Composing the query image: one top-down view of the map plus a text panel on the right.
#include "render/query_image.h"

#include <algorithm>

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

}  // namespace

int query_panel_width(int image_width) { return std::clamp(image_width * 27 / 100, 200, 420); }

QueryImage render_query_image(Renderer& renderer, const World& world, const QueryScene& scene,
                              const QueryImageOptions& options) {
  // the paths, named and coloured
  PathDrawing a = scene.a, b = scene.b;
  if (a.name.empty()) a.name = "A";
  if (b.name.empty()) b.name = "B";
  a.color = palette::kPathA;
  b.color = palette::kPathB;
  check_path(a, scene.rules, a.name);
  check_path(b, scene.rules, b.name);

  // layout: the map on the left, the panel on the right
  const int panel_w = query_panel_width(options.width);
  QueryImage out;
  out.map_rect = PixelRect{0, 0, options.width - panel_w, options.height};
  const TopDownView view = whole_map_view(world);
  out.m_per_px = top_down_metres_per_pixel(out.map_rect, view);
  const double mpp = out.m_per_px;

  // every rule, then the violated ones highlighted: A's wide band under B's narrow one
  Overlay overlay;
  for (const RuleDrawing& rule : scene.rules) draw_rule(overlay, rule, mpp);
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

  // the map
  renderer.begin(options.width, options.height, palette::kPanel);
  SceneStyle style;
  style.hide_dynamic = true;
  out.map = renderer.draw_scene(out.map_rect, view, style, overlay);

  // the panel: title, the two paths with duration and violations, then the legend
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

  out.image = renderer.finish();
  return out;
}

}  // namespace aplnav::render
