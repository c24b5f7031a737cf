#include <kinoatlas/view/sketch.hpp>

namespace kinoatlas {

namespace {

// Index of (link, local) in the sketch, adding it when new.
int point_index(MechanismSketch& sketch, int link, const Vec3& local) {
  for (int i : sketch.links[link])
    if ((sketch.points[i].local - local).norm() < 1e-12) return i;
  sketch.points.push_back({link, local});
  const int index = static_cast<int>(sketch.points.size()) - 1;
  sketch.links[link].push_back(index);
  return index;
}

}  // namespace

MechanismSketch sketch_mechanism(const Model& model) {
  MechanismSketch sketch;
  sketch.links.resize(model.links.size());
  for (const Joint& joint : model.joints) {
    point_index(sketch, joint.parent, joint.parent_point);
    sketch.joints.push_back(point_index(sketch, joint.child, joint.child_point));
  }
  for (const Body& body : model.bodies) {
    const Link& link = model.links[body.link];
    const bool own_mass = body.name == link.name;
    if (!own_mass) sketch.loads.push_back(point_index(sketch, body.link, body.com));
  }
  if (model.end_effector)
    sketch.end_effector = point_index(sketch, model.end_effector->link, model.end_effector->point);
  return sketch;
}

void sketch_positions(const Model& model, const MechanismSketch& sketch, const VecX& q, std::vector<Vec2>& out,
                      PathKinematics& scratch) {
  out.resize(sketch.points.size());
  for (std::size_t i = 0; i < sketch.points.size(); ++i)
    out[i] = link_point_position(model, sketch.points[i].link, sketch.points[i].local, q, scratch);
}

void sketch_positions(const Model& model, const MechanismSketch& sketch, const VecX& q, std::vector<Vec3>& out,
                      SpatialPathKinematics& scratch) {
  out.resize(sketch.points.size());
  for (std::size_t i = 0; i < sketch.points.size(); ++i) {
    const MechanismSketch::Point& p = sketch.points[i];
    walk_spatial_path(model, model.link_paths[p.link], p.local, q, nullptr, scratch);
    out[i] = scratch.point;
  }
}

}  // namespace kinoatlas
