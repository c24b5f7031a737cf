#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/core/angle.hpp>

#include <cmath>

namespace kinoatlas {

ClosureData::ClosureData(const Model& model)
    : q(VecX::Zero(model.nq())),
      v(VecX::Zero(model.nq())),
      phi(VecX::Zero(model.ne())),
      phi_q(MatX::Zero(model.ne(), model.nq())),
      phi_q_rate_v(VecX::Zero(model.ne())),
      phi_qq(MatX::Zero(model.ne(), model.nq() * model.nq())),
      phi_q_rate(MatX::Zero(model.ne(), model.nq())),
      walk(model),
      spatial_walk(model),
      loop_phi(Vec6::Zero()),
      loop_rate(Vec6::Zero()),
      loop_jacobian(Mat6X::Zero(6, model.spatial ? model.nq() : 0)),
      loop_jacobian_rate(Mat6X::Zero(6, model.spatial ? model.nq() : 0)),
      walk_jacobian_rate(Mat6X::Zero(6, model.spatial ? model.nq() : 0)),
      loop_hessian(Mat6X::Zero(6, model.spatial ? model.nq() * model.nq() : 0)),
      jacobian_derivative(Mat6X::Zero(6, model.spatial ? model.nq() * model.nq() : 0)),
      gram(MatX::Zero(model.ne(), model.ne())),
      gram_ldlt(model.ne()),
      projection_rhs(VecX::Zero(model.ne())),
      correction(VecX::Zero(model.nq())) {}

namespace {

// The angle row measures rotation about the first joint's axis, so that a
// loop of clockwise-positive joints sums its angles with a plus sign.
double loop_angle_sign(const Model& model, const Path& loop) {
  const Joint& first = model.joints[loop.front().joint];
  return first.type == JointType::revolute ? first.axis.z() : 1.0;
}

// vee(skew(M)) = (M32 - M23, M13 - M31, M21 - M12) / 2.
Vec3 skew_part(const Mat3& m) { return 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)); }

Mat3 cross_matrix(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

// d vee(skew(R)) for dR = [w] R is (tr(R) I - R) w / 2.
Mat3 skew_part_rate(const Mat3& rotation) { return 0.5 * (rotation.trace() * Mat3::Identity() - rotation); }

// One loop's six rows (data.loop_*): the walk's position and vee(skew(R)).
void spatial_loop_rows(const Model& model, const Path& loop, const VecX& q, const VecX* v, ClosureOrder order,
                       ClosureData& data) {
  SpatialPathKinematics& walk = data.spatial_walk;
  walk_spatial_path(model, loop, Vec3::Zero(), q, v, walk);
  const Mat3& rotation = walk.rotation;
  data.loop_phi << walk.point, skew_part(rotation);
  if (order == ClosureOrder::residual) return;
  const Mat3 turn = skew_part_rate(rotation);
  data.loop_jacobian.topRows<3>() = walk.jacobian.topRows<3>();
  data.loop_jacobian.bottomRows<3>().noalias() = turn * walk.jacobian.bottomRows<3>();
  if (v) {
    const Mat3 rotation_rate = cross_matrix(walk.angular_rate) * rotation;
    const Mat3 turn_rate = skew_part_rate(rotation_rate);
    data.loop_rate << walk.jacobian_rate_times_v.head<3>(),
        turn_rate * walk.angular_rate + turn * walk.jacobian_rate_times_v.tail<3>();
    if (order == ClosureOrder::jacobian_rate) {
      // d/dt (J_p; turn J_w): the Jacobian's rate without its derivative in
      // every direction (nq times less work than the Hessian).
      spatial_jacobian_rate(model, loop, walk, data.walk_jacobian_rate);
      data.loop_jacobian_rate.topRows<3>() = data.walk_jacobian_rate.topRows<3>();
      data.loop_jacobian_rate.bottomRows<3>().noalias() = turn_rate * walk.jacobian.bottomRows<3>();
      data.loop_jacobian_rate.bottomRows<3>().noalias() += turn * data.walk_jacobian_rate.bottomRows<3>();
    }
  }
  if (order != ClosureOrder::hessian) return;
  const int nq = model.nq();
  spatial_jacobian_derivative(model, loop, walk, data.jacobian_derivative);
  data.loop_hessian.topRows<3>() = data.jacobian_derivative.topRows<3>();
  for (int k = 0; k < nq; ++k) {
    // d/dq_k of turn * a_j: R changes by [a_k] R, a_j by its own derivative.
    const Vec3 axis_k = walk.jacobian.col(k).tail<3>();
    const Mat3 turn_change = skew_part_rate(cross_matrix(axis_k) * rotation);
    for (int j = 0; j < nq; ++j) {
      data.loop_hessian.col(j * nq + k).tail<3>() =
          turn_change * walk.jacobian.col(j).tail<3>() + turn * data.jacobian_derivative.col(j * nq + k).tail<3>();
    }
  }
}

void compute_spatial_closure(const Model& model, const VecX& q, const VecX* v, ClosureOrder order, ClosureData& data) {
  const bool want_rates = v && order >= ClosureOrder::velocity;
  std::size_t next = 0;  // closure_rows is sorted: the kept rows loop by loop
  for (std::size_t l = 0; l < model.loops.size(); ++l) {
    const int first_row = 6 * static_cast<int>(l);
    if (next == model.closure_rows.size() || model.closure_rows[next] >= first_row + 6) continue;
    spatial_loop_rows(model, model.loops[l], q, want_rates ? v : nullptr, order, data);
    for (; next < model.closure_rows.size() && model.closure_rows[next] < first_row + 6; ++next) {
      const int row = static_cast<int>(next), local = model.closure_rows[next] - first_row;
      data.phi[row] = data.loop_phi[local];
      if (order == ClosureOrder::residual) continue;
      data.phi_q.row(row) = data.loop_jacobian.row(local);
      if (want_rates) data.phi_q_rate_v[row] = data.loop_rate[local];
      if (want_rates && order == ClosureOrder::jacobian_rate)
        data.phi_q_rate.row(row) = data.loop_jacobian_rate.row(local);
      if (order == ClosureOrder::hessian) data.phi_qq.row(row) = data.loop_hessian.row(local);
    }
  }
}

}  // namespace

void compute_all_spatial_closure_rows(const Model& model, const VecX& q, VecX& phi, MatX& phi_q, ClosureData& data) {
  const int rows = 6 * static_cast<int>(model.loops.size());
  phi.resize(rows);
  phi_q.resize(rows, model.nq());
  for (std::size_t l = 0; l < model.loops.size(); ++l) {
    spatial_loop_rows(model, model.loops[l], q, nullptr, ClosureOrder::jacobian, data);
    phi.segment<6>(6 * static_cast<Eigen::Index>(l)) = data.loop_phi;
    phi_q.middleRows<6>(6 * static_cast<Eigen::Index>(l)) = data.loop_jacobian;
  }
}

void compute_closure(const Model& model, const VecX& q, const VecX* v, ClosureOrder order, ClosureData& data) {
  if (!model.singularity_factor.identity()) {  // its value and rate read them (dynamics.hpp)
    data.q = q;
    if (v) data.v = *v;
  }
  if (model.spatial) return compute_spatial_closure(model, q, v, order, data);
  const bool want_rates = v && order >= ClosureOrder::velocity;
  for (std::size_t l = 0; l < model.loops.size(); ++l) {
    const Path& loop = model.loops[l];
    const int row = 3 * static_cast<int>(l);
    const double sign = loop_angle_sign(model, loop);
    walk_path(model, loop, Vec3::Zero(), q, want_rates ? v : nullptr, data.walk);
    data.phi.segment<2>(row) = data.walk.point;
    data.phi[row + 2] = sign * wrap_angle(data.walk.angle);
    if (order == ClosureOrder::residual) continue;
    data.phi_q.middleRows<2>(row) = data.walk.jacobian.topRows<2>();
    data.phi_q.row(row + 2) = sign * data.walk.jacobian.row(2);
    if (want_rates) {
      data.phi_q_rate_v.segment<2>(row) = data.walk.jacobian_rate_times_v.head<2>();
      data.phi_q_rate_v[row + 2] = 0.0;  // the angle row is linear in q
    }
    if (want_rates && order == ClosureOrder::jacobian_rate) {
      path_jacobian_rate(model, loop, data.walk, data.phi_q_rate.middleRows<2>(row));
      data.phi_q_rate.row(row + 2).setZero();
    }
    if (order == ClosureOrder::hessian) {
      data.phi_qq.row(row + 2).setZero();
      path_hessian(model, loop, data.walk, data.phi_qq.middleRows<2>(row));
    }
  }
}

void unactuated_columns(const Model& model, const MatX& phi_q, MatX& phi_r) {
  for (std::size_t i = 0; i < model.unactuated.size(); ++i)
    phi_r.col(static_cast<Eigen::Index>(i)) = phi_q.col(model.unactuated[i]);
}

}  // namespace kinoatlas
