// Rules, paths, markers and legend lines for the study's pictures.
#include "render/map_drawing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace aplnav::render {

Rgba rule_color(RuleType type) {
  switch (type) {
    case RuleType::kOneWayRoad:
    case RuleType::kTwoWayRoad: return palette::kRoad;
    case RuleType::kSpeedLimit: return palette::kSpeed;
    case RuleType::kAvoid: break;
  }
  return palette::kAvoid;
}

std::vector<std::pair<Vec2, Vec2>> road_arrows(const RuleDrawing& road, double spacing, double length) {
  std::vector<std::pair<Vec2, Vec2>> out;
  if (road.direction.norm() <= 0 || road.polygon.points.size() < 3) return out;
  const Vec2 d = road.direction.normalized();
  const Vec2 n(-d.y(), d.x());
  const Vec2 c = road.polygon.centroid();

  // the road's extent along and across its direction
  double smin = 1e300, smax = -1e300, tmin = 1e300, tmax = -1e300;
  for (const Vec2& p : road.polygon.points) {
    smin = std::min(smin, (p - c).dot(d));
    smax = std::max(smax, (p - c).dot(d));
    tmin = std::min(tmin, (p - c).dot(n));
    tmax = std::max(tmax, (p - c).dot(n));
  }
  const double span = smax - smin;
  const double len = std::min(length, 0.6 * span);
  const double tmid = 0.5 * (tmin + tmax);

  // lanes: of a two-way road, travel along d on its right half and against d on its left half; a
  // one-way road wide enough gets two rows of arrows (paths often run along a road's centre line and
  // would hide a single row), a narrow one a row on its centre line
  std::vector<std::pair<double, double>> lanes;  // (lateral offset, sign of direction)
  const double quarter = 0.25 * (tmax - tmin);
  if (road.kind == RuleType::kTwoWayRoad) {
    lanes = {{tmid - quarter, 1.0}, {tmid + quarter, -1.0}};
  } else if (tmax - tmin > 0.9 * length) {
    lanes = {{tmid - quarter, 1.0}, {tmid + quarter, 1.0}};
  } else {
    lanes = {{tmid, 1.0}};
  }
  const int count = std::max(1, static_cast<int>(std::floor(span / spacing)));
  for (const auto& [t, sign] : lanes) {
    for (int k = 0; k < count; ++k) {
      const double s = smin + span * (k + 0.5) / count;
      const Vec2 mid = c + s * d + t * n;
      const Vec2 tail = mid - 0.5 * len * sign * d;
      const Vec2 head = mid + 0.5 * len * sign * d;
      if (road.polygon.contains(tail) && road.polygon.contains(head)) out.emplace_back(tail, head);
    }
  }
  return out;
}

void draw_rule(Overlay& overlay, const RuleDrawing& rule, double m_per_px) {
  const double s = std::clamp(rule.strength, 0.0, 1.0);
  const float fade = static_cast<float>(1.0 - s);
  const Rgba base = rule_color(rule.kind);
  const float fill_alpha = (rule.kind == RuleType::kSpeedLimit ? 0.45f : 0.35f) * (0.25f + 0.75f * float(s));

  // fill and outline, mixed towards white as the rule loses importance
  overlay.fill_polygon(rule.polygon, base.mixed(palette::kWhite, 0.75f * fade).with_alpha(fill_alpha), layer::kFill,
                       m_per_px);
  overlay.outline_polygon(rule.polygon, 2.0 * m_per_px, base.mixed(palette::kWhite, 0.7f * fade), layer::kOutline);

  // direction arrows along roads
  if (rule.kind == RuleType::kOneWayRoad || rule.kind == RuleType::kTwoWayRoad) {
    const Rgba dark{base.r * 0.6f, base.g * 0.6f, base.b * 0.6f, 1.0f};
    const Rgba arrow_color = dark.mixed(palette::kWhite, 0.7f * fade);
    for (const auto& [tail, head] : road_arrows(rule, 110.0 * m_per_px, 36.0 * m_per_px)) {
      overlay.arrow(tail, head, 2.5 * m_per_px, 9.0 * m_per_px, arrow_color, layer::kArrow);
    }
  }
}

void draw_highlight(Overlay& overlay, const Polygon& polygon, const Rgba& color, double width_px, double m_per_px,
                    double z) {
  overlay.outline_polygon(polygon, width_px * m_per_px, color, z);
}

void draw_path(Overlay& overlay, const PathDrawing& path, double width_px, double m_per_px, double z) {
  overlay.polyline(path.points, width_px * m_per_px, path.color, z);
}

void draw_endpoint(Overlay& overlay, const Vec2& p, const std::string& label, bool start, double m_per_px) {
  // start: a black disc with a white centre; goal: a black and white bullseye
  overlay.disc(p, 9.0 * m_per_px, palette::kMarker, layer::kMarker);
  overlay.disc(p, 6.0 * m_per_px, palette::kWhite, layer::kMarker + 0.005);
  if (!start) overlay.disc(p, 3.5 * m_per_px, palette::kMarker, layer::kMarker + 0.01);
  overlay.label(p, label, palette::kText, layer::kMarker, Rgba{1, 1, 1, 0.85f}, Font::kNormal, Anchor::kAbove);
}

int draw_swatch_line(Renderer& renderer, int x, int y, const Rgba& swatch, const std::string& text,
                     const Rgba& text_color, bool outline_only) {
  const int h = renderer.line_height();
  const int sw = 26, sh = std::max(8, h - 6);
  const int sy = y + (h - sh) / 2;
  if (outline_only) {
    const int t = 3;
    renderer.fill_rect(PixelRect{x, sy, sw, t}, swatch);
    renderer.fill_rect(PixelRect{x, sy + sh - t, sw, t}, swatch);
    renderer.fill_rect(PixelRect{x, sy, t, sh}, swatch);
    renderer.fill_rect(PixelRect{x + sw - t, sy, t, sh}, swatch);
  } else {
    renderer.fill_rect(PixelRect{x, sy, sw, sh}, swatch);
  }
  renderer.draw_text(text, x + sw + 10, y, text_color);
  return h + 6;
}

int draw_wrapped(Renderer& renderer, const std::string& text, int x, int y, int max_width, const Rgba& color,
                 Font font) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  const int h = renderer.line_height(font) + 4;
  int used = 0;
  std::string line;
  auto emit = [&] {
    renderer.draw_text(line, x, y + used, color, font);
    used += h;
    line.clear();
  };
  for (const std::string& w : words) {
    const std::string candidate = line.empty() ? w : line + " " + w;
    if (!line.empty() && renderer.text_width(candidate, font) > max_width) {
      emit();
      line = w;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) emit();
  return used;
}

std::string format_duration(double seconds) {
  char buf[64];
  if (seconds < 60.0) {
    std::snprintf(buf, sizeof(buf), "%.1f s", seconds);
  } else {
    const int minutes = static_cast<int>(seconds / 60.0);
    std::snprintf(buf, sizeof(buf), "%d min %04.1f s", minutes, seconds - 60.0 * minutes);
  }
  return buf;
}

std::string violation_note(const Rule& rule, double length_m, double time_s) {
  char buf[96];
  switch (rule.type) {
    case RuleType::kAvoid:
      std::snprintf(buf, sizeof buf, ": %.1f m inside", length_m);
      break;
    case RuleType::kOneWayRoad:
    case RuleType::kTwoWayRoad:
      std::snprintf(buf, sizeof buf, ": %.1f m against its direction", length_m);
      break;
    case RuleType::kSpeedLimit:
      std::snprintf(buf, sizeof buf, ": %.1f s above the limit (%.1f m)", time_s, length_m);
      break;
  }
  return rule.id + buf;
}

}  // namespace aplnav::render
