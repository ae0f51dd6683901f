// Composing the grid map: a title row with the scale bar, the map with its grid lines in a frame,
// ticks and coordinates below and left of the frame, the areas labelled.
#include "render/grid_map_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "worlds/errors.h"

namespace aplnav::render {
namespace {

// The frame around the map for one step, and where it goes in the image.
struct Layout {
  double step = 0;
  Vec2 lo = Vec2::Zero();  // the frame [m]
  Vec2 hi = Vec2::Zero();
  PixelRect rect;          // the frame in the image
  double m_per_px = 0;
  double spacing_px = 0;   // between grid lines
  long long lines = 0;     // both directions
  int x_label_w = 0;       // the widest coordinate label of each axis [px]
  int y_label_w = 0;
  int avail_w = 0;         // room for the frame [px]
  int avail_h = 0;
};

constexpr int kTick = 5;  // [px]
constexpr double kFloor = 0.002;
constexpr int kMinFramePx = 100;  // the least room for the map each way [px]  // the floor's height [m], under every drawing
constexpr Rgba kFrame{0.25f, 0.25f, 0.25f, 1.0f};

// 1, 2 or 5 times 10^k: the k-th of them counted from 1 m (k may be negative).
double nice_step(int k) {
  static constexpr double kMantissa[] = {1, 2, 5};
  const int decade = static_cast<int>(std::floor(k / 3.0));
  return kMantissa[k - 3 * decade] * std::pow(10.0, decade);
}

// The largest 1, 2 or 5 times 10^k at most `v` (v > 0).
double nice_floor(double v) {
  int k = 3 * static_cast<int>(std::floor(std::log10(v)));
  while (nice_step(k + 1) <= v * (1 + 1e-12)) ++k;
  while (nice_step(k) > v * (1 + 1e-12)) --k;
  return nice_step(k);
}

Layout layout_for(const Renderer& renderer, const World& world, double step, const GridMapOptions& o) {
  Layout l;
  l.step = step;
  // the frame: the map's extent in the map frame
  l.lo = world.grid.rect().bounds_min();
  l.hi = world.grid.rect().bounds_max();
  const double tol = 1e-9;
  const Vec2 first(std::ceil(l.lo.x() / step - tol), std::ceil(l.lo.y() / step - tol));
  const Vec2 last(std::floor(l.hi.x() / step + tol), std::floor(l.hi.y() / step + tol));

  // margins for the coordinates: the widest labels are those of the ends (most digits, the sign)
  l.x_label_w = std::max(renderer.text_width(grid_label(first.x() * step, step)),
                         renderer.text_width(grid_label(last.x() * step, step)));
  l.y_label_w = std::max(renderer.text_width(grid_label(first.y() * step, step)),
                         renderer.text_width(grid_label(last.y() * step, step)));
  const int lh = renderer.line_height();
  // (the top coordinate reaches half a line above the frame)
  const int top = lh + 16 + lh / 2;
  const int bottom = kTick + 4 + lh + 8;
  const int left = kTick + 6 + l.y_label_w + 10;
  const int right = std::max(12, l.x_label_w / 2 + 10);
  l.avail_w = o.width - left - right;
  l.avail_h = o.height - top - bottom;
  const int avail_w = std::max(8, l.avail_w);
  const int avail_h = std::max(8, l.avail_h);

  // the frame as large as fits, centred in what is left
  const Vec2 size = l.hi - l.lo;
  l.m_per_px = std::max(size.x() / avail_w, size.y() / avail_h);
  l.rect.width = std::clamp(static_cast<int>(std::lround(size.x() / l.m_per_px)), 1, avail_w);
  l.rect.height = std::clamp(static_cast<int>(std::lround(size.y() / l.m_per_px)), 1, avail_h);
  l.rect.left = left + (avail_w - l.rect.width) / 2;
  l.rect.top = top + (avail_h - l.rect.height) / 2;
  l.spacing_px = step / l.m_per_px;
  l.lines = std::llround(last.x() - first.x()) + std::llround(last.y() - first.y()) + 2;
  return l;
}

// The automatic step: the smallest nice one with few enough lines far enough apart.
Layout auto_layout(const Renderer& renderer, const World& world, const GridMapOptions& o) {
  const double extent = std::max(world.grid.rect().bounds_max().x() - world.grid.rect().bounds_min().x(),
                                 world.grid.rect().bounds_max().y() - world.grid.rect().bounds_min().y());
  // from a step of a thousandth of the map up to one as large as the map
  const int first = 3 * static_cast<int>(std::floor(std::log10(extent))) - 9;
  Layout l;
  for (int k = first; k <= first + 15; ++k) {
    l = layout_for(renderer, world, nice_step(k), o);
    if (l.lines <= kMaxAutoGridLines && l.spacing_px >= kMinAutoGridSpacingPx) break;
  }
  return l;
}

// Every how many lines a label fits: 1, 2, 5, 10, ...
int label_every(double spacing_px, double needed_px) {
  for (int k = 0;; ++k) {
    const double every = nice_step(k);
    if (every * spacing_px >= needed_px || every >= 1e6) return static_cast<int>(every);
  }
}

bool labelled(double value, double step, int every) {
  return std::llabs(std::llround(value / step)) % every == 0;
}

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The areas: a translucent fill (darker for impassable ones), an outline, the point of interest as a
// ringed dot, and the id above it.
void add_areas(Overlay& overlay, const World& world, double mpp) {
  for (const Area& a : world.areas) {
    const Rgba fill = a.impassable ? Rgba{0.2f, 0.2f, 0.2f, 0.35f} : palette::kArea.with_alpha(0.15f);
    overlay.fill_polygon(a.polygon, fill, layer::kFill - 0.005, mpp);
    overlay.outline_polygon(a.polygon, 2.0 * mpp, palette::kArea, layer::kHighlight);
    overlay.disc(a.poi, 4.5 * mpp, palette::kArea, layer::kMarker);
    overlay.disc(a.poi, 2.0 * mpp, palette::kWhite, layer::kMarker + 0.005);
  }
}

// Each area's display name (its id when it has none) above its point of interest (below it at the frame's top), kept inside the frame so
// that it covers no coordinate.
void label_areas(Renderer& renderer, const World& world, const Projection& map, const PixelRect& r) {
  const int h = renderer.line_height();
  for (const Area& a : world.areas) {
    const auto p = map.to_pixel(a.poi);
    if (!p) continue;
    const std::string& label = a.display_name();
    const int w = renderer.text_width(label);
    const int px = static_cast<int>(std::lround(p->x())), py = static_cast<int>(std::lround(p->y()));
    int x = px - w / 2;
    int y = py - h - h / 2;
    if (y - 2 < r.top) y = py + h / 2;
    x = std::max(r.left + 3, std::min(x, r.left + r.width - w - 3));
    y = std::max(r.top + 2, std::min(y, r.top + r.height - h - 2));
    renderer.fill_rect(PixelRect{x - 3, y - 2, w + 6, h + 4}, Rgba{1, 1, 1, 0.85f});
    renderer.draw_text(label, x, y, palette::kArea.mixed(palette::kText, 0.5f));
  }
}

}  // namespace

std::vector<double> grid_values(double lo, double hi, double step) {
  std::vector<double> out;
  const double tol = 1e-9;
  const long long first = static_cast<long long>(std::ceil(lo / step - tol));
  const long long last = static_cast<long long>(std::floor(hi / step + tol));
  for (long long k = first; k <= last; ++k) out.push_back(static_cast<double>(k) * step);
  return out;
}

std::string grid_label(double value, double step) {
  // the decimals of the step: 5 -> 0, 0.5 -> 1, 0.25 -> 2
  int decimals = 0;
  while (decimals < 9 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) >
                             1e-6 * step * std::pow(10.0, decimals)) {
    ++decimals;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  // no "-0" or "-0.0"
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

GridMapImage render_grid_map_image(Renderer& renderer, const World& world, const std::vector<RuleDrawing>& rules,
                                   const GridMapOptions& options) {
  if (!std::isfinite(options.step_m) || options.step_m < 0) {
    throw InputError("grid step " + metres(options.step_m) + " m: give a step of more than 0 m, or 0 to choose one");
  }

  // the step and the frame
  Layout l;
  if (options.step_m > 0) {
    const Vec2 size = world.grid.rect().bounds_max() - world.grid.rect().bounds_min();
    // the scale of the picture, judged with a step no finer than the least spacing (a step far below a
    // pixel would ask for billions of lines)
    const double rough_mpp = std::max(size.x() / options.width, size.y() / options.height);
    l = layout_for(renderer, world, std::max(options.step_m, kMinGridSpacingPx * rough_mpp), options);
    if (l.step != options.step_m) {
      l.step = options.step_m;
      l.spacing_px = options.step_m / l.m_per_px;
    }
    if (l.spacing_px < kMinGridSpacingPx) {
      // the least step, rounded up to two digits
      const double least = 1.05 * kMinGridSpacingPx * l.m_per_px;
      const double digit = std::pow(10.0, std::floor(std::log10(least)) - 1);
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "grid step %s m: its lines would lie %.2g px apart in this %d x %d picture of the %s x %s m map; "
                    "give a step of at least %g m (lines %g px apart), or a larger picture",
                    metres(options.step_m).c_str(), l.spacing_px, options.width, options.height,
                    metres(size.x()).c_str(), metres(size.y()).c_str(), std::ceil(least / digit) * digit,
                    kMinGridSpacingPx);
      throw InputError(buf);
    }
    l = layout_for(renderer, world, options.step_m, options);
  } else {
    l = auto_layout(renderer, world, options);
  }
  if (l.avail_w < kMinFramePx || l.avail_h < kMinFramePx) {
    throw InputError("a " + std::to_string(options.width) + " x " + std::to_string(options.height) +
                     " picture leaves " + std::to_string(std::max(0, l.avail_w)) + " x " +
                     std::to_string(std::max(0, l.avail_h)) + " px for the map beside its title and coordinates; " +
                     "the grid picture needs " + std::to_string(kMinFramePx) +
                     " px each way: give a larger picture (--width, --height)");
  }
  GridMapImage out;
  out.step_m = l.step;
  out.min_corner = l.lo;
  out.max_corner = l.hi;
  out.map_rect = l.rect;
  out.xs = grid_values(l.lo.x(), l.hi.x(), l.step);
  out.ys = grid_values(l.lo.y(), l.hi.y(), l.step);
  if (options.step_m > 0 && (out.xs.size() < 2 || out.ys.size() < 2)) {
    const Vec2 size = l.hi - l.lo;
    throw InputError("grid step " + metres(options.step_m) + " m draws fewer than two lines across the " +
                     metres(size.x()) + " x " + metres(size.y()) + " m map, too few to read coordinates off; give a " +
                     "step of at most " + metres(nice_floor(0.5 * std::min(size.x(), size.y()))) + " m");
  }
  const int lh = renderer.line_height();
  out.label_every_x = label_every(l.spacing_px, l.x_label_w + 10);
  out.label_every_y = label_every(l.spacing_px, lh + 4);

  // the map, its rules and areas (their ids wait for the grid lines)
  renderer.begin(options.width, options.height, palette::kPanel);
  TopDownView view;
  view.min_corner = l.lo;
  view.max_corner = l.hi;
  view.margin_px = 0;
  const double mpp = top_down_metres_per_pixel(l.rect, view);
  // the map's own floor: the scene's reaches beyond the map, which must not look like free space
  Overlay overlay;
  overlay.fill_polygon(Polygon{world.grid.rect().corners()}, palette::kWhite, kFloor, mpp);
  for (const RuleDrawing& rule : rules) draw_rule(overlay, rule, mpp);
  add_areas(overlay, world, mpp);
  SceneStyle style;
  style.hide_dynamic = true;
  style.hide_floor = true;
  out.map = renderer.draw_scene(l.rect, view, style, overlay);
  const PixelRect& r = l.rect;
  auto column = [&](double x) {
    return std::clamp(grid_line_pixel(out.map.to_pixel(Vec2(x, l.lo.y()))->x()), r.left, r.left + r.width - 1);
  };
  auto row = [&](double y) {
    return std::clamp(grid_line_pixel(out.map.to_pixel(Vec2(l.lo.x(), y))->y()), r.top, r.top + r.height - 1);
  };

  // grid lines over everything on the map, those through the map frame's origin darker
  for (const double x : out.xs) {
    renderer.fill_rect(PixelRect{column(x), r.top, 1, r.height}, x == 0.0 ? palette::kGridZero : palette::kGrid);
  }
  for (const double y : out.ys) {
    renderer.fill_rect(PixelRect{r.left, row(y), r.width, 1}, y == 0.0 ? palette::kGridZero : palette::kGrid);
  }
  label_areas(renderer, world, out.map, r);

  // the frame, ticks at every line and the coordinates of every labelled one
  renderer.fill_rect(PixelRect{r.left - 1, r.top - 1, r.width + 2, 1}, kFrame);
  renderer.fill_rect(PixelRect{r.left - 1, r.top + r.height, r.width + 2, 1}, kFrame);
  renderer.fill_rect(PixelRect{r.left - 1, r.top, 1, r.height}, kFrame);
  renderer.fill_rect(PixelRect{r.left + r.width, r.top, 1, r.height}, kFrame);
  for (const double x : out.xs) {
    const int c = column(x);
    const bool text = labelled(x, l.step, out.label_every_x);
    renderer.fill_rect(PixelRect{c, r.top + r.height + 1, 1, text ? kTick : kTick - 2}, kFrame);
    if (!text) continue;
    const std::string s = grid_label(x, l.step);
    renderer.draw_text(s, c - renderer.text_width(s) / 2, r.top + r.height + kTick + 4, palette::kText);
  }
  for (const double y : out.ys) {
    const int c = row(y);
    const bool text = labelled(y, l.step, out.label_every_y);
    const int tick = text ? kTick : kTick - 2;
    renderer.fill_rect(PixelRect{r.left - 1 - tick, c, tick, 1}, kFrame);
    if (!text) continue;
    const std::string s = grid_label(y, l.step);
    renderer.draw_text(s, r.left - kTick - 6 - renderer.text_width(s), c - lh / 2, palette::kText);
  }

  // the scale bar at the right of the title row: about a quarter of the frame's width
  const double px_per_m = 1.0 / out.map.metres_per_pixel();
  out.scale_bar_m = nice_floor(0.25 * (l.hi.x() - l.lo.x()));
  const std::string bar_label = metres(out.scale_bar_m) + " m";
  const int label_x = options.width - 10 - renderer.text_width(bar_label);
  const int bar_px = std::max(1, static_cast<int>(std::lround(out.scale_bar_m * px_per_m)));
  out.scale_bar = PixelRect{label_x - 8 - bar_px, 8 + lh / 2 - 2, bar_px, 5};
  renderer.fill_rect(out.scale_bar, palette::kText);
  renderer.fill_rect(PixelRect{out.scale_bar.left, out.scale_bar.top - 4, 1, 13}, palette::kText);
  renderer.fill_rect(PixelRect{out.scale_bar.left + bar_px - 1, out.scale_bar.top - 4, 1, 13}, palette::kText);
  renderer.draw_text(bar_label, label_x, 8, palette::kText);

  // the title, as much of it as fits before the scale bar
  const std::string step = metres(l.step) + " m";
  std::vector<std::string> titles = {
      world.name + ": grid of the map frame every " + step + ", x right, y up",
      world.name + ": map frame, grid " + step,
      "grid " + step,
  };
  if (world.grid.yaw() != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (the map is turned by yaw %.3g rad)", world.grid.yaw());
    titles.insert(titles.begin(), titles.front() + buf);
  }
  for (const std::string& title : titles) {
    if (12 + renderer.text_width(title) + 16 <= out.scale_bar.left || &title == &titles.back()) {
      renderer.draw_text(title, 12, 8, palette::kText);
      break;
    }
  }

  out.image = renderer.finish();
  return out;
}

}  // namespace aplnav::render
