// What the pictures of a study show on the map, on plain types: traffic rules (roads green with
// direction arrows, avoid zones red, speed zones yellow, as in the paper's Figs. 1, 5 and 6), paths,
// start and goal markers, highlighted violated rules, and legend entries. Sizes are given in pixels and
// converted with the view's metres per pixel, so that pictures of any map look alike.
#pragma once

#include <string>
#include <vector>

#include "render/overlay.h"
#include "render/renderer.h"
#include "worlds/geometry.h"
#include "worlds/rules.h"

namespace aplnav::render {

// One traffic rule as drawn.
struct RuleDrawing {
  std::string id;
  RuleType kind = RuleType::kAvoid;
  Polygon polygon;                // [m]
  Vec2 direction = Vec2::Zero();  // roads: direction of travel (any length > 0)
  // importance left after learning, in [0, 1]: 1 drawn fully, 0 faded almost away (Fig. 1b)
  double strength = 1.0;
};

// One path as drawn.
struct PathDrawing {
  std::string name;                    // "A", "B", "initial", ...
  std::vector<Vec2> points;            // [m], start to goal
  double duration_s = 0.0;             // t(P)
  std::vector<std::string> violated;   // ids of the rules it violates
  Rgba color{0, 0, 1, 1};
  // per violated rule, how much (violation_note); when given, shown instead of the bare ids
  std::vector<std::string> violation_notes;
};

// How much a path breaks a rule, in words: "avoid1: 3.2 m inside" for an avoid zone, "road1: 4.0 m
// against its direction" for a road, "slow1: 2.1 s above the limit (3.4 m)" for a speed limit; the
// length and time of the path's edges in the rule's penalty constraints
// (planner::ConstraintSet::rule_violations).
std::string violation_note(const Rule& rule, double length_m, double time_s);

// The colours of the pictures.
namespace palette {
inline constexpr Rgba kRoad{0.10f, 0.62f, 0.20f, 1.0f};
inline constexpr Rgba kAvoid{0.86f, 0.12f, 0.12f, 1.0f};
inline constexpr Rgba kSpeed{0.96f, 0.78f, 0.05f, 1.0f};
inline constexpr Rgba kPathA{0.10f, 0.33f, 0.95f, 1.0f};
inline constexpr Rgba kPathB{0.85f, 0.10f, 0.68f, 1.0f};
inline constexpr Rgba kText{0.08f, 0.08f, 0.08f, 1.0f};
inline constexpr Rgba kMutedText{0.38f, 0.38f, 0.38f, 1.0f};
inline constexpr Rgba kPanel{0.96f, 0.96f, 0.95f, 1.0f};
inline constexpr Rgba kMarker{0.05f, 0.05f, 0.05f, 1.0f};
inline constexpr Rgba kWhite{1.0f, 1.0f, 1.0f, 1.0f};
}  // namespace palette

// The colour of a kind of rule (its name for people is rule_kind(type).label, worlds/rules.h).
Rgba rule_color(RuleType type);

// Heights of the layers [m]: low enough to sit on the floor under obstacles, apart enough for the
// depth buffer of a top-down view.
namespace layer {
inline constexpr double kFill = 0.010;
inline constexpr double kOutline = 0.020;
inline constexpr double kArrow = 0.030;
inline constexpr double kHighlight = 0.040;
inline constexpr double kPath = 0.050;  // + 0.01 per path
inline constexpr double kMarker = 0.090;
}  // namespace layer

// A rule: translucent fill, outline, and for roads direction arrows along the road; faded by strength.
void draw_rule(Overlay& overlay, const RuleDrawing& rule, double m_per_px);
// A violated rule's boundary highlighted in a path's colour, `width_px` wide.
void draw_highlight(Overlay& overlay, const Polygon& polygon, const Rgba& color, double width_px, double m_per_px,
                    double z);
// A path as a band `width_px` wide.
void draw_path(Overlay& overlay, const PathDrawing& path, double width_px, double m_per_px, double z);
// A start or goal marker with its label above it ("S west", "G east").
void draw_endpoint(Overlay& overlay, const Vec2& p, const std::string& label, bool start, double m_per_px);

// The arrows draw_rule puts on a road: (tail, head) pairs [m], spaced about `spacing` [m] apart
// along the road's centre line, both ways on a two-way road, all inside the polygon.
std::vector<std::pair<Vec2, Vec2>> road_arrows(const RuleDrawing& road, double spacing, double length);

// Legend and text helpers for the side panels, in pixels from the image's top-left corner.
// A colour swatch followed by text; returns the height used.
int draw_swatch_line(Renderer& renderer, int x, int y, const Rgba& swatch, const std::string& text,
                     const Rgba& text_color = palette::kText, bool outline_only = false);
// Text broken into lines no wider than max_width at spaces (after ", " separators too); returns the
// height used.
int draw_wrapped(Renderer& renderer, const std::string& text, int x, int y, int max_width, const Rgba& color,
                 Font font = Font::kNormal);
// "42.3 s", "1 min 05.2 s"
std::string format_duration(double seconds);

}  // namespace aplnav::render
