#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kinoatlas::detail {

std::string Box::view_box() const {
  return fmt::format("{:.4f} {:.4f} {:.4f} {:.4f}", lo.x(), -hi.y(), width(), height());
}

Box workspace_box(const ReachableRegion& ws) {
  Box box{ws.origin, ws.origin + ws.cell * Vec2(ws.columns, ws.rows)};
  const double pad = 0.04 * std::max(box.width(), box.height());
  box.lo -= Vec2::Constant(pad);
  box.hi += Vec2::Constant(pad);
  return box;
}

Box scene_box(const MotionFigures& motion, const ReachableRegion& ws) {
  Box box = workspace_box(ws);
  auto include = [&](const Vec2& p) {
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  };
  for (const auto& pose : motion.poses)
    for (const Vec2& p : pose) include(p);
  if (motion.sketch.end_effector >= 0) {
    const Vec2 goal = motion.goal_pose[motion.sketch.end_effector];
    include(goal + kArrowSeconds * motion.goal_velocity);
  }
  const double pad = 0.03 * std::max(box.width(), box.height());
  box.lo -= Vec2::Constant(pad);
  box.hi += Vec2::Constant(pad);
  return box;
}

void draw_region(Svg& svg, const ReachableRegion& ws, const std::string& fill) {
  std::string path;
  for (int row = 0; row < ws.rows; ++row) {
    for (int col = 0; col < ws.columns;) {
      if (!ws.reached_at(col, row)) {
        ++col;
        continue;
      }
      const int first = col;
      while (ws.reached_at(col, row)) ++col;
      const Vec2 corner = ws.origin + ws.cell * Vec2(first, row);
      path += fmt::format("M{:.4f} {:.4f}h{:.4f}v{:.4f}h{:.4f}z", corner.x(), corner.y(), ws.cell * (col - first),
                          ws.cell, -ws.cell * (col - first));
    }
  }
  // A hairline stroke in the fill colour hides the seams between rows.
  svg.raw(fmt::format("<path d=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"{:.4f}\"/>\n", path, fill, fill,
                      0.2 * ws.cell));
}

void draw_locus(Svg& svg, const SingularityLocus& locus, const std::string& colour, double size) {
  std::string path;
  for (const Vec2& p : locus.points) path += fmt::format("M{:.4f} {:.4f}h0", p.x(), p.y());
  svg.raw(
      fmt::format("<path d=\"{}\" stroke=\"{}\" stroke-width=\"{:.4f}\" "
                  "stroke-linecap=\"round\" fill=\"none\"/>\n",
                  path, colour, size));
}

void draw_pose(Svg& svg, const MechanismSketch& sketch, const std::vector<Vec2>& pose, double scale,
               const std::string& colour, double opacity, const std::string& id_prefix) {
  auto id = [&](const std::string& what, std::size_t i) {
    return id_prefix.empty() ? std::string() : fmt::format("id=\"{}{}-{}\" ", id_prefix, what, i);
  };
  svg.open_group(fmt::format("opacity=\"{:g}\"", opacity));
  // The base: ground marks under its points, a dashed line between them.
  std::vector<Vec2> base;
  for (int i : sketch.links[0]) base.push_back(pose[i]);
  if (base.size() > 1)
    svg.polyline(base, fmt::format("stroke=\"#555\" stroke-width=\"{:.4f}\" stroke-dasharray=\"{:.4f}\"", 0.6 * scale,
                                   2 * scale));
  for (const Vec2& p : base) {
    const double s = 3.0 * scale;
    svg.raw(fmt::format("<path d=\"M{:.4f} {:.4f}l{:.4f} {:.4f}h{:.4f}z\" fill=\"#777\"/>\n", p.x(), p.y(), -s,
                        -1.6 * s, 2 * s));
  }
  for (std::size_t l = 1; l < sketch.links.size(); ++l) {
    std::vector<Vec2> outline;
    for (int i : sketch.links[l]) outline.push_back(pose[i]);
    if (outline.size() > 2) outline.push_back(outline.front());
    if (outline.size() < 2) continue;
    svg.raw(
        fmt::format("<polyline {}points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.4f}\" "
                    "stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
                    id("link", l), svg_points(outline), colour, 1.6 * scale));
  }
  for (std::size_t j = 0; j < sketch.joints.size(); ++j) {
    const Vec2 p = pose[sketch.joints[j]];
    svg.raw(
        fmt::format("<circle {}cx=\"{:.4f}\" cy=\"{:.4f}\" r=\"{:.4f}\" fill=\"white\" "
                    "stroke=\"{}\" stroke-width=\"{:.4f}\"/>\n",
                    id("joint", j), p.x(), p.y(), 1.3 * scale, colour, 0.6 * scale));
  }
  for (std::size_t k = 0; k < sketch.loads.size(); ++k) {
    const Vec2 p = pose[sketch.loads[k]];
    svg.raw(fmt::format("<circle {}cx=\"{:.4f}\" cy=\"{:.4f}\" r=\"{:.4f}\" fill=\"#444\"/>\n", id("load", k), p.x(),
                        p.y(), 3.2 * scale));
  }
  svg.close_group();
}

std::string shape_outline(const Shape& s, const std::string& style) {
  const Vec3 c = s.center(), axis = s.axis();
  const double angle = std::atan2(s.pose.linear()(1, 0), s.pose.linear()(0, 0)) * 180.0 / std::numbers::pi;
  auto circle = [&](double r) {
    return fmt::format("<circle cx=\"{:.4f}\" cy=\"{:.4f}\" r=\"{:.4f}\" {}/>\n", c.x(), c.y(), r, style);
  };
  auto rect = [&](double w, double h, double degrees) {
    return fmt::format(
        "<rect x=\"{:.4f}\" y=\"{:.4f}\" width=\"{:.4f}\" height=\"{:.4f}\" "
        "transform=\"rotate({:.3f} {:.4f} {:.4f})\" {}/>\n",
        c.x() - 0.5 * w, c.y() - 0.5 * h, w, h, degrees, c.x(), c.y(), style);
  };
  const double in_plane = std::hypot(axis.x(), axis.y());
  const double axis_degrees = std::atan2(axis.y(), axis.x()) * 180.0 / std::numbers::pi;
  switch (s.kind) {
    case ShapeKind::sphere:
      return circle(std::sqrt(std::max(0.0, s.radius * s.radius - c.z() * c.z())));
    case ShapeKind::box:
      return rect(s.size.x(), s.size.y(), angle);
    case ShapeKind::capsule: {  // a stadium: the segment with round caps of the radius
      const Vec3 a = c - 0.5 * s.length * axis, b = c + 0.5 * s.length * axis;
      return fmt::format(
          "<line x1=\"{:.4f}\" y1=\"{:.4f}\" x2=\"{:.4f}\" y2=\"{:.4f}\" stroke-width=\"{:.4f}\" "
          "stroke-linecap=\"round\" {}/>\n",
          a.x(), a.y(), b.x(), b.y(), 2.0 * s.radius, style);
    }
    case ShapeKind::cylinder:  // a post (axis along z) or its side view
      return in_plane < 1e-6
                 ? circle(s.radius)
                 : rect(s.length * in_plane + 2.0 * s.radius * std::abs(axis.z()), 2.0 * s.radius, axis_degrees);
  }
  return "";
}

void draw_obstacles(Svg& svg, const std::vector<Obstacle>& obstacles) {
  for (const Obstacle& o : obstacles) {
    svg.raw(fmt::format("<g><title>{}</title>\n", xml_escape(o.name)));
    svg.raw(shape_outline(o.shape, o.shape.kind == ShapeKind::capsule ? "stroke=\"#6b6b6b\" fill=\"none\""
                                                                      : "fill=\"#6b6b6b\" fill-opacity=\"0.8\""));
    svg.raw("</g>\n");
  }
}

void draw_link_shapes(Svg& svg, const Model& model, const std::vector<Vec3>& frames, const std::string& id_prefix) {
  for (std::size_t l = 1; l < model.links.size(); ++l) {
    if (model.links[l].shapes.empty()) continue;
    const Vec3& f = frames[l];
    svg.open_group(fmt::format("{}transform=\"translate({:.4f} {:.4f}) rotate({:.3f})\" opacity=\"0.35\"",
                               id_prefix.empty() ? "" : fmt::format("id=\"{}{}\" ", id_prefix, l), f.x(), f.y(),
                               f.z() * 180.0 / std::numbers::pi));
    for (const Shape& s : model.links[l].shapes)
      svg.raw(shape_outline(s, s.kind == ShapeKind::capsule ? "stroke=\"#7f9ccf\" fill=\"none\"" : "fill=\"#7f9ccf\""));
    svg.close_group();
  }
}

void draw_arrow(Svg& svg, Vec2 from, Vec2 to, double scale, const std::string& colour) {
  const Vec2 d = to - from;
  if (d.norm() < 1e-9) return;
  const Vec2 u = d.normalized(), n = perp(u);
  const double head = 4.0 * scale;
  svg.line(from, to - 0.8 * head * u, fmt::format("stroke=\"{}\" stroke-width=\"{:.4f}\"", colour, 0.8 * scale));
  const Vec2 a = to - head * u + 0.5 * head * n, b = to - head * u - 0.5 * head * n;
  svg.raw(fmt::format("<path d=\"M{:.4f} {:.4f}L{:.4f} {:.4f}L{:.4f} {:.4f}z\" fill=\"{}\"/>\n", to.x(), to.y(), a.x(),
                      a.y(), b.x(), b.y(), colour));
}

void draw_gravity(Svg& svg, const Model& model, const Box& box, double scale) {
  if (model.gravity.norm() < 1e-12) return;
  const double length = 0.08 * std::max(box.width(), box.height());
  const Vec2 centre = box.lo + Vec2(0.08 * box.width(), box.height() - 0.1 * box.height());
  const Vec2 g = model.gravity.head<2>().normalized();
  draw_arrow(svg, centre - 0.5 * length * g, centre + 0.5 * length * g, scale, "#333");
  const Vec2 label = centre + Vec2(0.04 * box.width(), 0.0);
  svg.raw(
      fmt::format("<text x=\"{:.4f}\" y=\"{:.4f}\" font-size=\"{:.4f}\" fill=\"#333\" "
                  "transform=\"scale(1,-1)\">g</text>\n",
                  label.x(), -label.y(), 10 * scale));
}

namespace {

double nice_step(double range, int target_ticks) {
  const double raw = range / target_ticks;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0})
    if (f * magnitude >= raw) return f * magnitude;
  return 10.0 * magnitude;
}

}  // namespace

PlotLayout plot_layout(const MotionFigures& motion, const TimePlot& plot) {
  PlotLayout layout;
  layout.t0 = motion.t.front();
  layout.t1 = std::max(motion.t.back(), layout.t0 + 1e-6);
  for (const TimeSeries& s : plot.series)
    if (!s.t.empty()) layout.t1 = std::max(layout.t1, s.t.back());
  double lo = 0.0, hi = 0.0;
  bool first = true;
  auto include = [&](double v) {
    if (!std::isfinite(v)) return;
    lo = first ? v : std::min(lo, v);
    hi = first ? v : std::max(hi, v);
    first = false;
  };
  for (const TimeSeries& s : plot.series)
    for (double v : s.values) include(v);
  for (double limit : plot.limits) include(limit);
  if (plot.band > 0) {
    include(-plot.band);
    include(plot.band);
  }
  const double pad = 0.05 * std::max(hi - lo, 1e-9);
  layout.y0 = lo - pad;
  layout.y1 = hi + pad;
  return layout;
}

void draw_plot(Svg& svg, const MotionFigures& motion, const TimePlot& plot, const PlotLayout& layout,
               const std::string& cursor_id) {
  const PlotLayout& L = layout;
  const double right = L.width - L.right, bottom = L.height - L.bottom;
  svg.rect({L.left, L.top}, right - L.left, bottom - L.top, "fill=\"#fafafa\" stroke=\"#bbb\"");
  svg.text({L.left, 15}, plot.title + (plot.unit.empty() ? "" : " [" + plot.unit + "]"),
           "font-size=\"12\" fill=\"#222\"");
  // Grid and tick labels.
  const double ty = nice_step(L.y1 - L.y0, 4);
  for (double v = std::ceil(L.y0 / ty) * ty; v <= L.y1; v += ty) {
    svg.line({L.left, L.y(v)}, {right, L.y(v)}, "stroke=\"#e4e4e4\"");
    svg.text({L.left - 4, L.y(v) + 4}, fmt::format("{:g}", std::abs(v) < 1e-12 ? 0.0 : v),
             "font-size=\"10\" fill=\"#555\" text-anchor=\"end\"");
  }
  const double tt = nice_step(L.t1 - L.t0, 8);
  for (double t = std::ceil(L.t0 / tt) * tt; t <= L.t1 + 1e-9; t += tt)
    svg.text({L.x(t), bottom + 13}, fmt::format("{:g}", t), "font-size=\"10\" fill=\"#555\" text-anchor=\"middle\"");
  svg.text({right, bottom + 24}, "t [s]", "font-size=\"10\" fill=\"#555\" text-anchor=\"end\"");
  if (plot.band > 0)
    svg.rect({L.left, L.y(plot.band)}, right - L.left, L.y(-plot.band) - L.y(plot.band),
             "fill=\"#d62728\" fill-opacity=\"0.15\"");
  for (double limit : plot.limits)
    svg.line({L.left, L.y(limit)}, {right, L.y(limit)}, "stroke=\"#d62728\" stroke-dasharray=\"5 3\"");
  // A motion drawn beside (add_beside) first, dashed and pale, each series
  // in the colour of its counterpart; one legend entry says so.
  std::size_t own = 0, other = 0;
  for (const TimeSeries& series : plot.series) {
    const std::vector<double>& t = series.t.empty() ? motion.t : series.t;
    std::vector<Vec2> points;
    for (std::size_t k = 0; k < series.values.size() && k < t.size(); ++k) {
      points.emplace_back(L.x(t[k]), L.y(series.values[k]));
      if (plot.steps && k + 1 < series.values.size()) points.emplace_back(L.x(t[k + 1]), L.y(series.values[k]));
    }
    const std::size_t s = series.beside ? other++ : own++;
    const char* colour = kPalette[s % kPalette.size()];
    if (series.beside) {
      svg.polyline(points, fmt::format("class=\"beside\" stroke=\"{}\" stroke-width=\"1\" stroke-opacity=\"0.45\" "
                                       "stroke-dasharray=\"4 2\"",
                                       colour));
      continue;
    }
    svg.polyline(points, fmt::format("stroke=\"{}\" stroke-width=\"1.3\"", colour));
    const double lx = L.left + 8 + 78.0 * s;
    svg.line({lx, L.top + 9}, {lx + 14, L.top + 9}, fmt::format("stroke=\"{}\" stroke-width=\"2\"", colour));
    svg.text({lx + 17, L.top + 13}, series.name, "font-size=\"10\" fill=\"#222\"");
  }
  if (other > 0) svg.text({L.left, bottom + 24}, "dashed: the motion beside", "font-size=\"10\" fill=\"#555\"");
  if (!cursor_id.empty())
    svg.raw(
        fmt::format("<line id=\"{}\" x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" "
                    "stroke=\"#000\" stroke-width=\"1\"/>\n",
                    cursor_id, L.x(L.t0), L.top, L.x(L.t0), bottom));
}

}  // namespace kinoatlas::detail
