#pragma once
// Drawing pieces shared by the SVG figures and the page (internal).
//
// Scenes are drawn in world metres inside a group flipped to y up; plots in
// pixels.

#include <kinoatlas/view/figures.hpp>

#include "svg.hpp"

#include <array>

namespace kinoatlas::detail {

inline constexpr std::array<const char*, 8> kPalette = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                                        "#9467bd", "#8c564b", "#e377c2", "#17becf"};
// A link's shapes' colour, the same in every figure.
inline const char* link_colour(std::size_t link) { return kPalette[link % kPalette.size()]; }

struct Box {
  Vec2 lo{0.0, 0.0}, hi{1.0, 1.0};
  double width() const { return hi.x() - lo.x(); }
  double height() const { return hi.y() - lo.y(); }
  // viewBox of the flipped world group.
  std::string view_box() const;
};

// The region every drawing of the scene fits in: workspace, poses, goal arrow.
Box scene_box(const MotionFigures& motion, const ReachableRegion& workspace);
Box workspace_box(const ReachableRegion& workspace);

inline constexpr double kArrowSeconds = 0.1;  // the goal velocity arrow shows 0.1 s of motion

void draw_region(Svg& svg, const ReachableRegion& workspace, const std::string& fill);
void draw_locus(Svg& svg, const SingularityLocus& locus, const std::string& colour, double size);
// With `id_prefix` non-empty every element gets an id the page's script moves.
void draw_pose(Svg& svg, const MechanismSketch& sketch, const std::vector<Vec2>& pose, double scale,
               const std::string& colour, double opacity, const std::string& id_prefix = "");
// A shape's cut by the plane z = 0, in its owner's frame (docs/COLLISIONS.md).
std::string shape_outline(const Shape& shape, const std::string& style);
// The obstacles, hatched grey, in world coordinates.
void draw_obstacles(Svg& svg, const std::vector<Obstacle>& obstacles);
// Every link's shapes placed by `frames` (x, y, angle per link); with
// `id_prefix` each link's group gets an id the page's script moves.
void draw_link_shapes(Svg& svg, const Model& model, const std::vector<Vec3>& frames, const std::string& id_prefix = "");
void draw_arrow(Svg& svg, Vec2 from, Vec2 to, double scale, const std::string& colour);
// A gravity arrow and "g" in the box's upper-left corner.
void draw_gravity(Svg& svg, const Model& model, const Box& box, double scale);

// Line widths and marks scale with the scene.
double scene_scale(const Box& box);
// ReachableRegion, loci, the end-effector trace (samples [0, trace_end)), start and
// goal poses and the goal velocity, in a y-up group. `mode` >= 0 draws that
// working mode's locus; -1 draws every mode's locus as a hidden group with
// id locus-<mode> for the page to show.
void draw_background(Svg& svg, const Model& model, const MotionFigures& motion, const ReachableRegion& workspace,
                     const Box& box, int mode, std::size_t trace_end);

// Pixel layout of a time plot.
struct PlotLayout {
  double width = 560, height = 146, left = 62, right = 12, top = 22, bottom = 26;
  double t0 = 0.0, t1 = 1.0, y0 = 0.0, y1 = 1.0;
  double x(double t) const { return left + (t - t0) / (t1 - t0) * (width - left - right); }
  double y(double v) const { return height - bottom - (v - y0) / (y1 - y0) * (height - top - bottom); }
};

PlotLayout plot_layout(const MotionFigures& motion, const TimePlot& plot);
// The plot; with `cursor_id` a vertical cursor line the page moves.
void draw_plot(Svg& svg, const MotionFigures& motion, const TimePlot& plot, const PlotLayout& layout,
               const std::string& cursor_id = "");

// The page's template and scripts (src/view/page/) and Debian's three.js
// with its orbit controls (examples/js/controls/OrbitControls.js), embedded
// by CMake (cmake/EmbedText.cmake).
extern const char* const kPageTemplate;
extern const char* const kPagePlayer;
extern const char* const kPagePlane;
extern const char* const kPageSpace;
extern const char* const kThreeScript;
extern const char* const kOrbitControls;

// The pieces both pages share (page.cpp).
double rounded(double x);  // to 1e-4, for the page's data
void replace_all(std::string& text, const std::string& key, const std::string& value);
std::string stats_table(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                        const MotionFigures& motion, const CheckReport& check);
// Every plot with its cursor; `layout` is left at the last one's.
std::string plot_svgs(const MotionFigures& motion, PlotLayout& layout);
// Title, subtitle, statistics and the data (JSON text) into a page's
// markers, escaped: no marker can be spelled inside them.
void fill_page(std::string& page, const Problem& problem, const std::string& subtitle, const std::string& stats,
               std::string json);

}  // namespace kinoatlas::detail
