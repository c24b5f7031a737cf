#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/model/kinematics.hpp>
#include <kinoatlas/model/spatial_kinematics.hpp>

#include <fcl/fcl.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace kinoatlas {

namespace {

std::shared_ptr<fcl::CollisionGeometryd> fcl_geometry(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::capsule:
      return std::make_shared<fcl::Capsuled>(s.radius, s.length);
    case ShapeKind::box:
      return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case ShapeKind::sphere:
      return std::make_shared<fcl::Sphered>(s.radius);
    case ShapeKind::cylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
  }
  return nullptr;
}

// One shape as FCL sees it: which entity it belongs to and where it sits
// in that entity's frame.
struct ShapeObject {
  int entity = 0;
  Eigen::Isometry3d local;
  std::unique_ptr<fcl::CollisionObjectd> object;
};

}  // namespace

struct CollisionChecker::Impl {
  Impl(const Model& m, const std::vector<Obstacle>& o, const CollisionSettings& settings)
      : model(m),
        obstacles(o),
        clearance(settings.clearance),
        pairs(checked_pairs(m, o, settings)),
        walk(m),
        spatial_walk(m),
        jacobian_a(3, m.nq()),
        jacobian_b(3, m.nq()) {
    const int links = static_cast<int>(m.links.size());
    const int entities = links + static_cast<int>(o.size());
    // The checked pairs as sorted keys: memory in the pairs, not in the
    // square of the entities (47,000 obstacles overflowed an int).
    for (const EntityPair& p : pairs) {
      checked.push_back(key(p.a, p.b));
      checked.push_back(key(p.b, p.a));
    }
    std::sort(checked.begin(), checked.end());
    std::vector<bool> in_pair(entities, false);
    for (const EntityPair& p : pairs) in_pair[p.a] = in_pair[p.b] = true;
    reach.assign(entities, 0.0);
    speed.assign(entities, 0.0);
    for (int e = 0; e < entities; ++e) {
      if (!in_pair[e]) continue;
      for (const Shape& s : entity_shapes(m, o, e)) {
        ShapeObject so{e, s.pose, std::make_unique<fcl::CollisionObjectd>(fcl_geometry(s))};
        so.object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(e)));
        so.object->setTransform(s.pose);  // the base and obstacles stay where they are
        so.object->computeAABB();
        reach[e] = std::max(reach[e], s.reach());
        shapes.push_back(std::move(so));
      }
      if (e > 0 && e < links) moving.push_back(e);
    }
    shape_begin.assign(entities + 1, 0);  // an entity's shapes are consecutive
    for (const ShapeObject& s : shapes) ++shape_begin[s.entity + 1];
    for (int e = 0; e < entities; ++e) shape_begin[e + 1] += shape_begin[e];
    // The links' shapes and the obstacles' in trees of their own: a query
    // refits only the links' and never visits a pair of obstacles (with one
    // tree for all, 10,000 obstacles made a query cost milliseconds). All at
    // once: FCL then builds a balanced tree (inserted one by one, 60,000
    // obstacles in a row took 30 s).
    std::vector<fcl::CollisionObjectd*> link_objects, obstacle_objects;
    for (ShapeObject& s : shapes) (s.entity < links ? link_objects : obstacle_objects).push_back(s.object.get());
    for (auto [manager, objects] : {std::pair{&link_manager, &link_objects}, {&obstacle_manager, &obstacle_objects}})
      if (!objects->empty()) {
        manager->registerObjects(*objects);
        manager->setup();
      }
  }

  // The frame of a link at q, in the world (the same walks as the dynamics).
  Eigen::Isometry3d link_frame(int link, const VecX& q) {
    Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
    if (model.spatial) {
      walk_spatial_path(model, model.link_paths[link], Vec3::Zero(), q, nullptr, spatial_walk);
      frame.translation() = spatial_walk.point;
      frame.linear() = spatial_walk.rotation;
    } else {
      walk_path(model, model.link_paths[link], Vec3::Zero(), q, nullptr, walk);
      frame.translation() << walk.point.x(), walk.point.y(), 0.0;
      frame.linear() = Eigen::AngleAxisd(walk.angle, Vec3::UnitZ()).toRotationMatrix();
    }
    return frame;
  }

  // An upper bound on how fast any point of a link's shapes moves: its
  // origin's speed plus its angular rate times the shapes' reach.
  double link_speed(int link, const VecX& q, const VecX& v) {
    if (model.spatial) {
      walk_spatial_path(model, model.link_paths[link], Vec3::Zero(), q, &v, spatial_walk);
      return spatial_walk.point_rate.norm() + spatial_walk.angular_rate.norm() * reach[link];
    }
    walk_path(model, model.link_paths[link], Vec3::Zero(), q, &v, walk);
    return walk.point_rate.norm() + std::abs(walk.angular_rate) * reach[link];
  }

  // Link frames at q into the shapes' transforms (one walk a link: a link's
  // shapes are consecutive), with their bounding boxes on request.
  void move_links(const VecX& q, bool boxes) {
    int placed = -1;
    Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
    for (ShapeObject& s : shapes) {
      if (s.entity == 0 || s.entity >= static_cast<int>(model.links.size())) continue;
      if (s.entity != placed) frame = link_frame(placed = s.entity, q);
      s.object->setTransform(frame * s.local);
      if (boxes) s.object->computeAABB();
    }
  }

  // The shapes moved to q and the tree refitted.
  void place(const VecX& q) {
    move_links(q, true);
    link_manager.update();
  }

  // d(p)/dq of the world point p carried by entity e (zero for the base and
  // the obstacles): the walk to p in its link's frame.
  void point_jacobian(int e, const Vec3& p, const VecX& q, Mat3X& jacobian) {
    jacobian.setZero();
    if (e == 0 || e >= static_cast<int>(model.links.size())) return;
    Vec3 local = link_frame(e, q).inverse() * p;
    if (model.spatial) {
      walk_spatial_path(model, model.link_paths[e], local, q, nullptr, spatial_walk);
      jacobian = spatial_walk.jacobian.topRows(3);
    } else {
      local.z() = 0.0;
      walk_path(model, model.link_paths[e], local, q, nullptr, walk);
      jacobian.topRows(2) = walk.jacobian.topRows(2);
    }
  }

  // The least distance over the shapes of entities a and b as they are
  // placed, with its witness points (the centres where two shapes overlap).
  double closest_shapes(int a, int b, Vec3& point_a, Vec3& point_b) {
    double least = std::numeric_limits<double>::infinity();
    for (int i = shape_begin[a]; i < shape_begin[a + 1]; ++i)
      for (int j = shape_begin[b]; j < shape_begin[b + 1]; ++j) {
        fcl::DistanceResultd result;
        const fcl::CollisionObjectd &sa = *shapes[i].object, &sb = *shapes[j].object;
        double d = fcl::distance(&sa, &sb, witness_request, result);
        if (d < 0.0) {  // FCL: -1 on overlap
          d = 0.0;
          result.nearest_points[0] = sa.getTranslation();
          result.nearest_points[1] = sb.getTranslation();
        }
        if (d >= least) continue;
        least = d;
        point_a = result.nearest_points[0];
        point_b = result.nearest_points[1];
      }
    return least;
  }

  static int entity_of(const fcl::CollisionObjectd* o) {
    return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
  }

  // Broadphase callback: measures a candidate pair when it is checked.
  static bool closest_pair(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data, double& dist) {
    Impl& impl = *static_cast<Impl*>(data);
    const int a = entity_of(o1), b = entity_of(o2);
    if (!std::binary_search(impl.checked.begin(), impl.checked.end(), impl.key(a, b))) return false;
    fcl::DistanceResultd result;
    const double d = std::max(0.0, fcl::distance(o1, o2, impl.request, result));  // FCL: -1 on overlap
    if (d < impl.best.distance) {
      impl.best.distance = d;
      impl.best.pair = a < b ? EntityPair{a, b} : EntityPair{b, a};
    }
    dist = std::min(dist, impl.best.distance);  // the closest of both trees' queries bounds the search
    return d <= 0.0;                            // nothing is closer than an overlap
  }

  int entity_count() const { return static_cast<int>(model.links.size() + obstacles.size()); }
  std::uint64_t key(int a, int b) const { return entity_pair_key(a, b, entity_count()); }

  const Model& model;
  const std::vector<Obstacle>& obstacles;
  double clearance;
  std::vector<EntityPair> pairs;
  std::vector<std::uint64_t> checked;  // key(a, b) of each checked pair, both ways, sorted
  std::vector<double> reach, speed;    // per entity
  std::vector<int> moving;             // links in a pair, other than the base
  std::vector<ShapeObject> shapes;
  std::vector<int> shape_begin;  // entity e's shapes: [shape_begin[e], shape_begin[e + 1])
  fcl::DynamicAABBTreeCollisionManagerd link_manager, obstacle_manager;
  PathKinematics walk;
  SpatialPathKinematics spatial_walk;
  // Exact GJK (libccd's is off by about 1e-4 m on a capsule and a box).
  fcl::DistanceRequestd request{false, false, 1e-8, 1e-6, 1e-6, fcl::GST_INDEP};
  // The optimizer's: its gradients come from the witness points, which GJK
  // finds less accurately than the distance (at 1e-9, to about 1e-5).
  fcl::DistanceRequestd witness_request{true, false, 1e-8, 1e-6, 1e-12, fcl::GST_INDEP};
  Mat3X jacobian_a, jacobian_b;
  Clearance best;
};

CollisionChecker::CollisionChecker(const Model& model, const std::vector<Obstacle>& obstacles,
                                   const CollisionSettings& settings)
    : impl_(std::make_unique<Impl>(model, obstacles, settings)) {}
CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

bool CollisionChecker::active() const { return !impl_->pairs.empty(); }
double CollisionChecker::clearance() const { return impl_->clearance; }
const std::vector<EntityPair>& CollisionChecker::pairs() const { return impl_->pairs; }

Clearance CollisionChecker::distance(const VecX& q) {
  Impl& impl = *impl_;
  impl.best = Clearance{};
  if (!active()) return impl.best;
  impl.place(q);
  impl.link_manager.distance(&impl, Impl::closest_pair);  // link against link
  if (impl.best.distance > 0.0 && !impl.obstacle_manager.empty() && !impl.link_manager.empty())
    impl.link_manager.distance(&impl.obstacle_manager, &impl, Impl::closest_pair);  // link against obstacle
  return impl.best;
}

double CollisionChecker::approach_speed(const VecX& q, const VecX& v) {
  Impl& impl = *impl_;
  for (int link : impl.moving) impl.speed[link] = impl.link_speed(link, q, v);
  double fastest = 0.0;
  for (const EntityPair& p : impl.pairs) fastest = std::max(fastest, impl.speed[p.a] + impl.speed[p.b]);
  return fastest;
}

void CollisionChecker::pair_distances(const VecX& q, const std::vector<int>& pairs, Eigen::Ref<VecX> distances,
                                      MatX* gradients) {
  Impl& impl = *impl_;
  impl.move_links(q, false);
  if (gradients) gradients->resize(static_cast<Eigen::Index>(pairs.size()), impl.model.nq());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const EntityPair& p = impl.pairs.at(pairs[i]);
    Vec3 point_a, point_b;
    distances[i] = impl.closest_shapes(p.a, p.b, point_a, point_b);
    if (!gradients) continue;
    const Vec3 apart = point_a - point_b;
    const double length = apart.norm();
    const Vec3 n = length > 0.0 ? Vec3(apart / length) : Vec3::Zero();
    impl.point_jacobian(p.a, point_a, q, impl.jacobian_a);
    impl.point_jacobian(p.b, point_b, q, impl.jacobian_b);
    gradients->row(i) = n.transpose() * (impl.jacobian_a - impl.jacobian_b);
  }
}

std::string CollisionChecker::pair_label(const EntityPair& pair) const {
  return fmt::format("{} and {}", entity_label(impl_->model, impl_->obstacles, pair.a),
                     entity_label(impl_->model, impl_->obstacles, pair.b));
}

}  // namespace kinoatlas
