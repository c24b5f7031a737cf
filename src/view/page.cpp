// render_page_html: the self-contained page of a plan.
#include <kinoatlas/view/figures.hpp>

#include "scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <filesystem>

namespace kinoatlas {

namespace detail {

double rounded(double x) { return std::round(x * 1e4) / 1e4; }

void replace_all(std::string& text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
}

}  // namespace detail

namespace {

using detail::replace_all;
using detail::rounded;
using detail::Svg;

nlohmann::json page_data(const Problem& problem, const MotionFigures& motion, const detail::PlotLayout& layout) {
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& pose : motion.poses) {
    nlohmann::json flat = nlohmann::json::array();
    for (const Vec2& p : pose) {
      flat.push_back(rounded(p.x()));
      flat.push_back(rounded(p.y()));
    }
    poses.push_back(std::move(flat));
  }
  nlohmann::json labels = nlohmann::json::array();
  for (int m = 0; m < working_mode_count(problem.model); ++m) labels.push_back(working_mode_label(problem.model, m));
  nlohmann::json links = nlohmann::json::array();
  for (const auto& link : motion.sketch.links) links.push_back(link);
  links[0] = nlohmann::json::array();  // the base does not move
  nlohmann::json kinds = nlohmann::json::array();
  for (const TimePlot& plot : motion.plots) kinds.push_back(plot.kind);
  // Frames of the links with shapes, (x, y, angle in degrees) per sample.
  nlohmann::json shaped = nlohmann::json::array(), frames = nlohmann::json::array();
  for (std::size_t l = 1; l < problem.model.links.size(); ++l)
    if (!problem.model.links[l].shapes.empty()) shaped.push_back(l);
  for (const auto& sample : motion.link_frames) {
    nlohmann::json flat = nlohmann::json::array();
    for (const auto& l : shaped) {
      const Vec3& f = sample[l.get<std::size_t>()];
      for (double value : {f.x(), f.y(), f.z() * 180.0 / std::numbers::pi}) flat.push_back(rounded(value));
    }
    frames.push_back(std::move(flat));
  }
  return {{"frames", {{"t", motion.t}, {"poses", poses}, {"modes", motion.modes}, {"shapes", frames}}},
          {"sketch",
           {{"links", links}, {"joints", motion.sketch.joints}, {"loads", motion.sketch.loads}, {"shaped", shaped}}},
          {"mode_labels", labels},
          {"plots", kinds},
          // The cursor spans this motion's time (a motion beside may be longer).
          {"cursor", {{"left", layout.x(layout.t0)}, {"right", layout.x(motion.t.back())}}}};
}

std::string row(const std::string& name, const std::string& value) {
  return "<tr><td>" + detail::xml_escape(name) + "</td><td>" + value + "</td></tr>\n";
}

}  // namespace

namespace detail {

std::string stats_table(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                        const MotionFigures& motion, const CheckReport& check) {
  std::string rows;
  rows += row("duration", fmt::format("{:.3f} s ({} samples)", motion.t.back() - motion.t.front(), motion.t.size()));
  if (stats) {
    rows += row("planning time", fmt::format("{:.2f} s", stats->planning_time_s));
    rows += row("nodes", std::to_string(stats->nodes));
    rows += row("charts", std::to_string(stats->charts));
    rows += row("seed", std::to_string(stats->seed));
  }
  if (trajectory.junction) rows += row("junction gap", fmt::format("{:.3g} (metric)", trajectory.junction->gap));
  rows += row("goal error", fmt::format("{:.3g} (tolerance {:.3g})", check.goal_error, check.tolerances.goal));
  rows += row("min |det(Phi_r)|",
              fmt::format("{:.4f}{}", check.min_abs_det_resimulated,
                          problem.avoidance.enabled ? fmt::format(" (margin {:g})", problem.avoidance.margin)
                                                    : std::string(" (no avoidance)")));
  rows += row("det(Phi_r) changes sign", check.det_sign_changes ? "yes" : "no");
  std::string verdict = check.passed() ? "<span class=\"pass\">passes</span>" : "<span class=\"fail\">fails</span>";
  for (const std::string& failure : check.failures) verdict += "<br>" + detail::xml_escape(failure);
  rows += row("kinoatlas check", verdict);
  return "<table id=\"stats\">\n" + rows + "</table>";
}

std::string plot_svgs(const MotionFigures& motion, PlotLayout& layout) {
  std::string plots;
  for (const TimePlot& plot : motion.plots) {
    layout = plot_layout(motion, plot);
    Svg svg(layout.width, layout.height, fmt::format("0 0 {:g} {:g}", layout.width, layout.height), true);
    draw_plot(svg, motion, plot, layout, "cursor-" + plot.kind);
    plots += svg.finish();
  }
  return plots;
}

void fill_page(std::string& page, const Problem& problem, const std::string& subtitle, const std::string& stats,
               std::string json) {
  const std::string problem_name = std::filesystem::path(problem.source).stem().string();
  replace_all(page, "<!--KINOATLAS:TITLE-->",
              xml_escape("kinoatlas: " + (problem_name.empty() ? problem.model.name : problem_name)));
  replace_all(page, "<!--KINOATLAS:SUBTITLE-->", xml_escape(subtitle));
  replace_all(page, "<!--KINOATLAS:STATS-->", stats);
  // No '<' at all in the data (only strings can hold one): nothing from a
  // file can close the script element or open a comment inside it.
  replace_all(json, "<", "\\u003c");
  replace_all(page, "<!--KINOATLAS:DATA-->", json);
}

}  // namespace detail

std::string render_page_html(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                             const MotionFigures& motion, const ReachableRegion& ws, const CheckReport& check) {
  const Model& model = problem.model;
  const detail::Box box = detail::scene_box(motion, ws);
  const double height = 600.0, width = height * box.width() / box.height();
  Svg scene(width, height, box.view_box(), true, "scene");
  detail::draw_background(scene, model, motion, ws, box, -1, motion.poses.size());
  scene.open_group("transform=\"scale(1,-1)\"");
  detail::draw_link_shapes(scene, model, motion.link_frames.front(), "pose-shapes-");
  detail::draw_pose(scene, motion.sketch, motion.poses.front(), detail::scene_scale(box), "#1f3b73", 1.0, "pose-");
  scene.close_group();

  detail::PlotLayout layout;
  const std::string plots = detail::plot_svgs(motion, layout);
  std::string page = detail::kPageTemplate;
  // Scene, plots and script first: the data and text from files go in last,
  // where no later replacement can find a marker inside them.
  replace_all(page, "<!--KINOATLAS:SCENE-->", scene.finish());
  replace_all(page, "<!--KINOATLAS:PLOTS-->", plots);
  replace_all(page, "<!--KINOATLAS:SCRIPT-->", std::string(detail::kPagePlayer) + detail::kPagePlane);
  detail::fill_page(page, problem,
                    fmt::format("model {}; start green, goal orange (arrow: end-effector velocity over {:g} s), "
                                "end-effector trace blue{}, reachable region grey",
                                model.name, detail::kArrowSeconds,
                                motion.beside_trace.empty() ? "" : " (the motion beside: dashed grey)"),
                    detail::stats_table(problem, trajectory, stats, motion, check),
                    page_data(problem, motion, layout).dump());
  return page;
}

}  // namespace kinoatlas
