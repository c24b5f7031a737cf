// render_spatial_page_html: the self-contained page of a spatial plan, a
// three.js scene (Debian's libjs-three, embedded at build time) to orbit.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/view/figures.hpp>

#include "scene.hpp"

#include <nlohmann/json.hpp>

namespace kinoatlas {

namespace {

using detail::rounded;
using nlohmann::json;

constexpr const char* kObstacleColour = "#888888";

json flat(const std::vector<Vec3>& points) {
  json out = json::array();
  for (const Vec3& p : points)
    for (int i = 0; i < 3; ++i) out.push_back(rounded(p[i]));
  return out;
}

json vec(const Vec3& v) { return {rounded(v.x()), rounded(v.y()), rounded(v.z())}; }

json quaternion(const Eigen::Quaterniond& r) {
  return {rounded(r.x()), rounded(r.y()), rounded(r.z()), rounded(r.w())};
}

// A shape in its owner's frame: `owner` a moving link, or -1 for the world
// (an obstacle, or the base's), drawn in `colour`.
json shape_json(const Shape& s, int owner, const std::string& colour) {
  const Eigen::Quaterniond r(s.pose.linear());
  return {{"owner", owner},
          {"colour", colour},
          {"kind", to_string(s.kind)},
          {"radius", s.radius},
          {"length", s.length},
          {"size", vec(s.size)},
          {"center", vec(s.center())},
          {"rotation", {r.x(), r.y(), r.z(), r.w()}}};
}

json page_data(const Problem& problem, const MotionFigures& motion, const detail::PlotLayout& layout) {
  const Model& model = problem.model;
  const SpatialMotion& m = *motion.spatial;
  json shapes = json::array(), shaped = json::array();
  for (std::size_t l = 0; l < model.links.size(); ++l) {
    for (const Shape& s : model.links[l].shapes)
      shapes.push_back(shape_json(s, l == 0 ? -1 : static_cast<int>(l), detail::link_colour(l)));
    if (l > 0 && !model.links[l].shapes.empty()) shaped.push_back(l);
  }
  for (const Obstacle& o : motion.obstacles) shapes.push_back(shape_json(o.shape, -1, kObstacleColour));
  // Per sample: the sketch's points, (x, y, z, qx, qy, qz, qw) of each
  // shaped link, and the end effector link's orientation (its frame drawn
  // at the end effector).
  json points = json::array(), frames = json::array(), orientations = json::array();
  for (std::size_t k = 0; k < m.poses.size(); ++k) {
    points.push_back(flat(m.poses[k]));
    json f = json::array();
    for (const json& l : shaped) {
      const SpatialMotion::Frame& frame = m.link_frames[k][l.get<std::size_t>()];
      for (int i = 0; i < 3; ++i) f.push_back(rounded(frame.position[i]));
      for (const json& c : quaternion(frame.rotation)) f.push_back(c);
    }
    frames.push_back(std::move(f));
    if (model.end_effector) orientations.push_back(quaternion(m.link_frames[k][model.end_effector->link].rotation));
  }
  json kinds = json::array();
  for (const TimePlot& plot : motion.plots) kinds.push_back(plot.kind);
  return {{"frames", {{"t", motion.t}, {"points", points}, {"links", frames}, {"end_effector", orientations}}},
          {"sketch",
           {{"links", motion.sketch.links},
            {"joints", motion.sketch.joints},
            {"loads", motion.sketch.loads},
            {"end_effector", motion.sketch.end_effector},
            {"shaped", shaped}}},
          {"shapes", shapes},
          {"start", flat(m.start_pose)},
          {"goal", flat(m.goal_pose)},
          {"goal_arrow", vec(detail::kArrowSeconds * m.goal_velocity)},
          {"goal_orientation", quaternion(m.goal_orientation)},
          {"gravity", vec(model.gravity)},
          {"plots", kinds},
          {"cursor", {{"left", layout.x(layout.t0)}, {"right", layout.x(motion.t.back())}}}};  // this motion's time
}

}  // namespace

std::string render_spatial_page_html(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                                     const MotionFigures& motion, const CheckReport& check) {
  if (!motion.spatial) throw InputError(problem.model.source, 0, "space", "the 3-D page draws spatial models");
  detail::PlotLayout layout;
  const std::string plots = detail::plot_svgs(motion, layout);
  std::string page = detail::kPageTemplate;
  detail::replace_all(page, "<!--KINOATLAS:SCENE-->", "<div id=\"scene3d\"></div>");
  detail::replace_all(page, "<!--KINOATLAS:PLOTS-->", plots);
  detail::fill_page(page, problem,
                    fmt::format("model {} in 3-D (drag to orbit, wheel to zoom); start green, goal orange "
                                "(arrow: end-effector velocity over {:g} s), end-effector trace blue and its frame "
                                "(x red, y green, z blue), obstacles grey",
                                problem.model.name, detail::kArrowSeconds),
                    detail::stats_table(problem, trajectory, stats, motion, check),
                    page_data(problem, motion, layout).dump());
  // The scripts last: nothing is looked for inside three.js.
  const std::string scripts = std::string(detail::kThreeScript) + "\n" + detail::kOrbitControls + "\n" +
                              detail::kPagePlayer + detail::kPageSpace;
  detail::replace_all(page, "<!--KINOATLAS:SCRIPT-->", scripts);
  return page;
}

}  // namespace kinoatlas
