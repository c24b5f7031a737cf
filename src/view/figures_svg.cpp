// The static figures: snapshot strips, time plots and the workspace.
#include <kinoatlas/core/error.hpp>

#include "scene.hpp"

#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>

namespace kinoatlas {

using detail::Box;
using detail::Svg;

namespace detail {

double scene_scale(const Box& box) { return 0.004 * std::max(box.width(), box.height()); }

void draw_background(Svg& svg, const Model& model, const MotionFigures& motion, const ReachableRegion& ws,
                     const Box& box, int mode, std::size_t trace_end) {
  const double scale = scene_scale(box);
  svg.open_group("transform=\"scale(1,-1)\"");
  draw_gravity(svg, model, box, scale);
  draw_region(svg, ws, "#e3e3e3");
  draw_obstacles(svg, motion.obstacles);
  for (const SingularityLocus& locus : ws.loci) {
    if (mode >= 0 && locus.mode != mode) continue;
    if (mode < 0) svg.open_group(fmt::format("id=\"locus-{}\" display=\"none\"", locus.mode));
    draw_locus(svg, locus, "#d62728", 1.6 * scale);
    if (mode < 0) svg.close_group();
  }
  const int ee = motion.sketch.end_effector;
  if (!motion.beside_trace.empty())
    svg.polyline(motion.beside_trace, fmt::format("class=\"beside\" stroke=\"#555\" stroke-width=\"{:.4f}\" "
                                                  "stroke-opacity=\"0.6\" stroke-dasharray=\"{:.4f} {:.4f}\"",
                                                  0.5 * scale, 4 * scale, 2 * scale));
  if (ee >= 0) {
    std::vector<Vec2> trace;
    for (std::size_t k = 0; k < std::min(trace_end, motion.poses.size()); ++k) trace.push_back(motion.poses[k][ee]);
    svg.polyline(trace, fmt::format("stroke=\"#1f77b4\" stroke-width=\"{:.4f}\" stroke-opacity=\"0.6\"", 0.6 * scale));
  }
  draw_pose(svg, motion.sketch, motion.start_pose, scale, "#2ca02c", 0.35);
  draw_pose(svg, motion.sketch, motion.goal_pose, scale, "#ff7f0e", 0.35);
  if (ee >= 0) {
    const Vec2 goal = motion.goal_pose[ee];
    draw_arrow(svg, goal, goal + kArrowSeconds * motion.goal_velocity, scale, "#ff7f0e");
  }
  svg.close_group();
}

}  // namespace detail

std::string render_strip_svg(const Problem& problem, const MotionFigures& motion, const ReachableRegion& ws,
                             int frames) {
  if (frames < 1 || frames > 100) throw InputError("", 0, "frames", "must be 1 to 100");
  const Box box = detail::scene_box(motion, ws);
  const double panel = 260.0, caption = 34.0;
  const double panel_height = panel * box.height() / box.width();
  const int columns = std::min(frames, 6);
  const int rows = (frames + columns - 1) / columns;
  Svg svg(columns * panel, rows * (panel_height + caption),
          fmt::format("0 0 {:g} {:g}", columns * panel, rows * (panel_height + caption)), false);
  svg.rect({0, 0}, columns * panel, rows * (panel_height + caption), "fill=\"white\"");
  const double t0 = motion.t.front(), t1 = motion.t.back();
  for (int f = 0; f < frames; ++f) {
    const double t = frames == 1 ? t1 : t0 + (t1 - t0) * f / (frames - 1);
    // The last sample at or before t.
    const std::size_t k =
        static_cast<std::size_t>(std::upper_bound(motion.t.begin(), motion.t.end(), t + 1e-12) - motion.t.begin() - 1);
    const double x = (f % columns) * panel, y = (f / columns) * (panel_height + caption);
    svg.open_viewport({x, y}, panel, panel_height, box.view_box());
    detail::draw_background(svg, problem.model, motion, ws, box, motion.modes[k], k + 1);
    svg.open_group("transform=\"scale(1,-1)\"");
    detail::draw_link_shapes(svg, problem.model, motion.link_frames[k]);
    detail::draw_pose(svg, motion.sketch, motion.poses[k], detail::scene_scale(box), "#1f3b73", 1.0);
    svg.close_group();
    svg.close_viewport();
    svg.text({x + panel / 2, y + panel_height + 14}, fmt::format("t = {:.2f} s", motion.t[k]),
             "font-size=\"12\" text-anchor=\"middle\" fill=\"#222\"");
    svg.text({x + panel / 2, y + panel_height + 28}, "mode " + working_mode_label(problem.model, motion.modes[k]),
             "font-size=\"11\" text-anchor=\"middle\" fill=\"#666\"");
  }
  return svg.finish();
}

std::string render_plot_svg(const MotionFigures& motion, const std::string& kind, const std::string& field) {
  for (const TimePlot& plot : motion.plots) {
    if (plot.kind != kind) continue;
    const detail::PlotLayout layout = detail::plot_layout(motion, plot);
    Svg svg(layout.width, layout.height, fmt::format("0 0 {:g} {:g}", layout.width, layout.height), false);
    svg.rect({0, 0}, layout.width, layout.height, "fill=\"white\"");
    detail::draw_plot(svg, motion, plot, layout);
    return svg.finish();
  }
  if (kind == "clearance")
    throw InputError("command line", 0, field, "the problem checks no collision pairs: there is no clearance to plot");
  throw InputError("command line", 0, field, fmt::format("unknown plot '{}' ({})", kind, fmt::join(kPlotKinds, ", ")));
}

std::string render_workspace_svg(const Model& model, const ReachableRegion& ws,
                                 const std::vector<Obstacle>& obstacles) {
  const Box box = detail::workspace_box(ws);
  const double panel = 420.0, header = 28.0, legend = 24.0;
  const double panel_height = panel * box.height() / box.width();
  const double width = 2 * panel, height = header + panel_height + legend;
  Svg svg(width, height, fmt::format("0 0 {:g} {:g}", width, height), false);
  svg.rect({0, 0}, width, height, "fill=\"white\"");
  const double scale = detail::scene_scale(box);
  for (int p = 0; p < 2; ++p) {
    svg.text({p * panel + panel / 2, 18}, p == 0 ? "Forward singularities" : "Forward singularities by working mode",
             "font-size=\"13\" text-anchor=\"middle\" fill=\"#222\"");
    svg.open_viewport({p * panel, header}, panel, panel_height, box.view_box());
    svg.open_group("transform=\"scale(1,-1)\"");
    detail::draw_region(svg, ws, "#d9d9d9");
    detail::draw_obstacles(svg, obstacles);
    for (const SingularityLocus& locus : ws.loci)
      detail::draw_locus(svg, locus, p == 0 ? "#d62728" : detail::kPalette[locus.mode % 8], 1.6 * scale);
    svg.close_group();
    svg.close_viewport();
  }
  for (const SingularityLocus& locus : ws.loci) {
    const double x = panel + 12 + 100.0 * locus.mode, y = header + panel_height + 14;
    svg.rect({x, y - 8}, 10, 10, fmt::format("fill=\"{}\"", detail::kPalette[locus.mode % 8]));
    svg.text({x + 14, y + 1}, locus.label, "font-size=\"11\" fill=\"#222\"");
  }
  svg.text({12, header + panel_height + 15},
           fmt::format("{}: end effector reachable (grey), det(Phi_r) = 0 (colours)", model.name),
           "font-size=\"11\" fill=\"#444\"");
  return svg.finish();
}

}  // namespace kinoatlas
