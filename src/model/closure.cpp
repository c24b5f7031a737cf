#include <kinoatlas/model/closure.hpp>

#include <cmath>
#include <numbers>

namespace kinoatlas {

ClosureData::ClosureData(const Model& model)
    : phi(VecX::Zero(model.ne())),
      phi_q(MatX::Zero(model.ne(), model.nq())),
      phi_q_rate_v(VecX::Zero(model.ne())),
      phi_qq(MatX::Zero(model.ne(), model.nq() * model.nq())),
      walk(model) {}

namespace {

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// The angle row measures rotation about the first joint's axis, so that a
// loop of clockwise-positive joints sums its angles with a plus sign.
double loop_angle_sign(const Model& model, const Path& loop) {
  const Joint& first = model.joints[loop.front().joint];
  return first.type == JointType::revolute ? first.axis_sign : 1.0;
}

}  // namespace

void compute_closure(const Model& model, const VecX& q, const VecX* v, ClosureOrder order,
                     ClosureData& data) {
  const bool want_rates = v && order >= ClosureOrder::velocity;
  for (std::size_t l = 0; l < model.loops.size(); ++l) {
    const Path& loop = model.loops[l];
    const int row = 3 * static_cast<int>(l);
    const double sign = loop_angle_sign(model, loop);
    walk_path(model, loop, Vec2::Zero(), q, want_rates ? v : nullptr, data.walk);
    data.phi.segment<2>(row) = data.walk.point;
    data.phi[row + 2] = sign * wrap_angle(data.walk.angle);
    if (order == ClosureOrder::residual) continue;
    data.phi_q.middleRows<2>(row) = data.walk.jacobian.topRows<2>();
    data.phi_q.row(row + 2) = sign * data.walk.jacobian.row(2);
    if (want_rates) {
      data.phi_q_rate_v.segment<2>(row) = data.walk.jacobian_rate_times_v.head<2>();
      data.phi_q_rate_v[row + 2] = 0.0;  // the angle row is linear in q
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
