// render_spatial_strip_svg: snapshots of a spatial motion by a fixed
// oblique camera (the 3-D page's first view), drawn as a wireframe.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/view/figures.hpp>

#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kinoatlas {

namespace {

using detail::Svg;

// An orthographic view from (1, -1.6, 0.9), z up on the page (SVG's y down).
struct ObliqueCamera {
  Vec3 right, up;
  ObliqueCamera() {
    const Vec3 toward_eye = Vec3(1.0, -1.6, 0.9).normalized();
    right = Vec3::UnitZ().cross(toward_eye).normalized();
    up = toward_eye.cross(right);
  }
  Vec2 operator()(const Vec3& p) const { return {p.dot(right), -p.dot(up)}; }
};

// The points whose projections' convex hull is the shape's outline.
std::vector<Vec3> outline_points(const Shape& s, const Eigen::Isometry3d& owner, const ObliqueCamera& camera) {
  const Eigen::Isometry3d pose = owner * s.pose;
  std::vector<Vec3> points;
  const auto circle = [&](const Vec3& centre, const Vec3& a, const Vec3& b, double r) {
    for (int i = 0; i < 32; ++i) {
      const double angle = 2.0 * std::numbers::pi * i / 32;
      points.push_back(centre + r * (std::cos(angle) * a + std::sin(angle) * b));
    }
  };
  const Vec3 x = pose.linear().col(0), y = pose.linear().col(1);
  switch (s.kind) {
    case ShapeKind::box:
      for (int i = 0; i < 8; ++i)
        points.push_back(pose * Vec3((i & 1 ? 0.5 : -0.5) * s.size.x(), (i & 2 ? 0.5 : -0.5) * s.size.y(),
                                     (i & 4 ? 0.5 : -0.5) * s.size.z()));
      break;
    case ShapeKind::cylinder:
      for (double end : {-0.5, 0.5}) circle(pose * Vec3(0, 0, end * s.length), x, y, s.radius);
      break;
    case ShapeKind::capsule:  // balls at the ends: circles in the view's plane
    case ShapeKind::sphere: {
      const double half = s.kind == ShapeKind::capsule ? 0.5 * s.length : 0.0;
      for (double end : {-half, half}) circle(pose * Vec3(0, 0, end), camera.right, camera.up, s.radius);
      break;
    }
  }
  return points;
}

// Andrew's monotone chain.
std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  const auto turn = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Vec2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

// The outline of a shape seen by the camera: the convex hull of its projection.
std::vector<Vec2> outline(const Shape& s, const Eigen::Isometry3d& owner, const ObliqueCamera& camera) {
  std::vector<Vec2> projected;
  for (const Vec3& p : outline_points(s, owner, camera)) projected.push_back(camera(p));
  return convex_hull(std::move(projected));
}

// With a `title`, the outline names itself (an obstacle's name, escaped).
std::string polygon(const std::vector<Vec2>& outline, const std::string& style, const std::string& title = "") {
  return fmt::format("<polygon points=\"{}\" {}>{}</polygon>\n", detail::svg_points(outline), style,
                     title.empty() ? "" : "<title>" + detail::xml_escape(title) + "</title>");
}

// The sketch's links as polylines (closed past two points) at one pose.
void draw_sketch(Svg& svg, const MechanismSketch& sketch, const std::vector<Vec3>& pose, const ObliqueCamera& camera,
                 const std::string& style) {
  for (const std::vector<int>& link : sketch.links) {
    if (link.size() < 2) continue;
    std::vector<Vec2> line;
    for (int i : link) line.push_back(camera(pose[i]));
    if (link.size() > 2) line.push_back(line.front());
    svg.polyline(line, style);
  }
}

// The start and goal poses faint, the end effector's trace up to sample k,
// the links' shapes and the sketch at sample k; `scale` sets the strokes.
void draw_pose(Svg& svg, const Model& model, const MotionFigures& motion, const ObliqueCamera& camera, std::size_t k,
               double scale) {
  const SpatialMotion& m = *motion.spatial;
  draw_sketch(svg, motion.sketch, m.start_pose, camera,
              fmt::format("stroke=\"#2ca02c\" stroke-opacity=\"0.5\" stroke-width=\"{:.4f}\"", scale));
  draw_sketch(svg, motion.sketch, m.goal_pose, camera,
              fmt::format("stroke=\"#ff7f0e\" stroke-opacity=\"0.5\" stroke-width=\"{:.4f}\"", scale));
  if (const int ee = motion.sketch.end_effector; ee >= 0) {
    std::vector<Vec2> trace;
    for (std::size_t i = 0; i <= k; ++i) trace.push_back(camera(m.poses[i][ee]));
    svg.polyline(trace, fmt::format("stroke=\"#1f77b4\" stroke-opacity=\"0.7\" stroke-width=\"{:.4f}\"", 0.8 * scale));
  }
  for (std::size_t l = 0; l < model.links.size(); ++l) {  // the base's shapes too
    Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
    frame.translation() = m.link_frames[k][l].position;
    frame.linear() = m.link_frames[k][l].rotation.toRotationMatrix();
    for (const Shape& s : model.links[l].shapes)
      svg.raw(polygon(outline(s, frame, camera),
                      fmt::format("fill=\"{}\" fill-opacity=\"0.45\" stroke=\"{}\" stroke-width=\"{:.4f}\"",
                                  detail::link_colour(l), detail::link_colour(l), 0.5 * scale)));
  }
  draw_sketch(svg, motion.sketch, m.poses[k], camera,
              fmt::format("stroke=\"#1f3b73\" stroke-width=\"{:.4f}\" stroke-linejoin=\"round\"", 2.0 * scale));
  for (int j : motion.sketch.joints) svg.circle(camera(m.poses[k][j]), 1.8 * scale, "fill=\"#1f3b73\"");
}

}  // namespace

std::string render_spatial_strip_svg(const Problem& problem, const MotionFigures& motion, int frames) {
  if (frames < 1 || frames > 100) throw InputError("", 0, "frames", "must be 1 to 100");
  if (!motion.spatial) throw InputError(problem.model.source, 0, "space", "the oblique strip draws spatial models");
  const Model& model = problem.model;
  const SpatialMotion& m = *motion.spatial;
  const ObliqueCamera camera;

  // Every drawn point, projected, for the panels' common box.
  Eigen::AlignedBox2d extent;
  for (const std::vector<Vec3>& pose : m.poses)
    for (const Vec3& p : pose) extent.extend(camera(p));
  for (const Vec3& p : m.start_pose) extent.extend(camera(p));
  for (const Vec3& p : m.goal_pose) extent.extend(camera(p));
  std::vector<std::vector<Vec2>> obstacle_outlines;
  for (const Obstacle& o : motion.obstacles) {
    obstacle_outlines.push_back(outline(o.shape, Eigen::Isometry3d::Identity(), camera));
    for (const Vec2& p : obstacle_outlines.back()) extent.extend(p);
  }
  const Vec2 margin = Vec2::Constant(0.05 * extent.diagonal().maxCoeff());
  const Vec2 lo = extent.min() - margin, size = extent.diagonal() + 2 * margin;
  const double scale = 0.004 * size.maxCoeff();
  // The obstacles do not move: the same outlines in every panel.
  std::string obstacles_svg;
  for (std::size_t o = 0; o < obstacle_outlines.size(); ++o)
    obstacles_svg += polygon(
        obstacle_outlines[o],
        fmt::format("fill=\"#bbbbbb\" fill-opacity=\"0.35\" stroke=\"#888\" stroke-width=\"{:.4f}\"", 0.5 * scale),
        motion.obstacles[o].name);

  const double panel = 260.0, caption = 20.0, panel_height = panel * size.y() / size.x();
  const int columns = std::min(frames, 6);
  const int rows = (frames + columns - 1) / columns;
  const double width = columns * panel, height = rows * (panel_height + caption);
  Svg svg(width, height, fmt::format("0 0 {:g} {:g}", width, height), false);
  svg.rect({0, 0}, width, height, "fill=\"white\"");
  const std::string view_box = fmt::format("{:.4f} {:.4f} {:.4f} {:.4f}", lo.x(), lo.y(), size.x(), size.y());
  const double t0 = motion.t.front(), t1 = motion.t.back();
  for (int f = 0; f < frames; ++f) {
    const double t = frames == 1 ? t1 : t0 + (t1 - t0) * f / (frames - 1);
    const std::size_t k =
        static_cast<std::size_t>(std::upper_bound(motion.t.begin(), motion.t.end(), t + 1e-12) - motion.t.begin() - 1);
    const double x = (f % columns) * panel, y = (f / columns) * (panel_height + caption);
    svg.open_viewport({x, y}, panel, panel_height, view_box);
    svg.raw(obstacles_svg);
    draw_pose(svg, model, motion, camera, k, scale);
    svg.close_viewport();
    svg.text({x + panel / 2, y + panel_height + 14}, fmt::format("t = {:.2f} s", motion.t[k]),
             "font-size=\"12\" text-anchor=\"middle\" fill=\"#222\"");
  }
  return svg.finish();
}

}  // namespace kinoatlas
