#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/core/error.hpp>

namespace kinoatlas {

DynamicsData::DynamicsData(const Model& model)
    : closure(model),
      spatial_body_walk(model),
      mass(MatX::Zero(model.nq(), model.nq())),
      bias(VecX::Zero(model.nq())),
      ddq(VecX::Zero(model.nq())),
      lambda(VecX::Zero(model.ne())),
      u(VecX::Zero(model.na())),
      tangent(MatX::Zero(model.nq(), model.na())),
      phi_a(MatX::Zero(model.ne(), model.na())),
      tangent_rows(MatX::Zero(model.ne(), model.na())),
      mass_tangent(MatX::Zero(model.nq(), model.na())),
      reduced_mass(MatX::Zero(model.na(), model.na())),
      offset(VecX::Zero(model.nq())),
      offset_rows(VecX::Zero(model.ne())),
      force(VecX::Zero(model.nq())),
      reduced_force(VecX::Zero(model.na())),
      reduced_llt(model.na()),
      kkt(MatX::Zero(model.nq() + model.ne(), model.nq() + model.ne())),
      kkt_rhs(VecX::Zero(model.nq() + model.ne())),
      kkt_solution(VecX::Zero(model.nq() + model.ne())),
      kkt_lu(model.nq() + model.ne()),
      actuation_system(MatX::Zero(model.nq(), model.na() + model.ne())),
      actuation_lu(model.nq()),
      phi_r(MatX::Zero(model.ne(), model.ne())),
      phi_r_lu(model.ne()),
      phi_r_inverse(MatX::Zero(model.ne(), model.ne())),
      det_gradient(VecX::Zero(model.nq())),
      actuation_map(MatX::Zero(model.nq(), model.na())),
      reduced_inverse(MatX::Zero(model.na(), model.na())),
      kkt_actuation(MatX::Zero(model.nq() + model.ne(), model.na())),
      kkt_actuation_solution(MatX::Zero(model.nq() + model.ne(), model.na())) {}

namespace {

// A body's Jacobian is zero outside the columns of its path's joints (one
// to three of the five-bar's five, of the Delta's fifteen), so its terms of
// M and h are summed over those columns alone.

void add_planar_bodies(const Model& model, const VecX& q, const VecX& v, DynamicsData& data) {
  PathKinematics& walk = data.closure.walk;  // shared with the loops' walks
  for (const Body& body : model.bodies) {
    const Path& path = model.link_paths[body.link];
    walk_path(model, path, body.com, q, &v, walk);
    const Vec3 body_mass(body.mass, body.mass, body.inertia(2, 2));
    // M += J^T diag(m, m, I) J; h += J^T diag(m, m, I) Jdot v - J^T (m g, 0).
    Vec3 force = body_mass.cwiseProduct(walk.jacobian_rate_times_v);
    force.head<2>() -= body.mass * model.gravity.head<2>();
    for (const PathStep& a : path) {
      const Vec3 weighted = body_mass.cwiseProduct(walk.jacobian.col(a.joint));
      for (const PathStep& b : path) data.mass(b.joint, a.joint) += walk.jacobian.col(b.joint).dot(weighted);
      data.bias[a.joint] += walk.jacobian.col(a.joint).dot(force);
    }
  }
}

// Newton-Euler per body, projected on the coordinates: with Jv, Jw the
// linear and angular Jacobians of the centre of mass and I the inertia in
// base axes, M += m Jv^T Jv + Jw^T I Jw and
// h += Jv^T m (Jv' v - g) + Jw^T (I Jw' v + w x I w), the last the
// gyroscopic term.
void add_spatial_bodies(const Model& model, const VecX& q, const VecX& v, DynamicsData& data) {
  SpatialPathKinematics& walk = data.spatial_body_walk;
  for (const Body& body : model.bodies) {
    const Path& path = model.link_paths[body.link];
    walk_spatial_path(model, path, body.com, q, &v, walk);
    const Mat3 inertia = walk.rotation * body.inertia * walk.rotation.transpose();
    const Vec3& omega = walk.angular_rate;
    const Vec3 force = body.mass * (walk.jacobian_rate_times_v.head<3>() - model.gravity);
    const Vec3 torque = inertia * walk.jacobian_rate_times_v.tail<3>() + omega.cross(inertia * omega);
    for (const PathStep& a : path) {
      const auto column = walk.jacobian.col(a.joint);
      const Vec3 linear = body.mass * column.head<3>();
      const Vec3 angular = inertia * column.tail<3>();
      for (const PathStep& b : path) {
        const auto other = walk.jacobian.col(b.joint);
        data.mass(b.joint, a.joint) += other.head<3>().dot(linear) + other.tail<3>().dot(angular);
      }
      data.bias[a.joint] += column.head<3>().dot(force) + column.tail<3>().dot(torque);
    }
  }
}

}  // namespace

void compute_mass_and_bias(const Model& model, const VecX& q, const VecX& v, DynamicsData& data,
                           ClosureOrder closure_order) {
  data.mass.setZero();
  data.bias.setZero();
  if (model.spatial) {
    add_spatial_bodies(model, q, v, data);
  } else {
    add_planar_bodies(model, q, v, data);
  }
  for (int i = 0; i < model.nq(); ++i) data.bias[i] += model.joints[i].damping * v[i];
  data.phi_r_inverted = false;
  if (model.ne() > 0) compute_closure(model, q, &v, closure_order, data.closure);
}

namespace {

void require_finite(const VecX& x, const char* what) {
  if (!x.allFinite()) throw NumericalError(std::string(what) + ": result is not finite");
}

// Phi_r (from data.closure.phi_q) into data.phi_r, its inverse into
// data.phi_r_inverse; returns det(Phi_r) (the inverse is meaningless at 0).
double invert_phi_r(const Model& model, DynamicsData& data) {
  unactuated_columns(model, data.closure.phi_q, data.phi_r);
  if (data.phi_r.rows() == 3) {  // one planar loop: closed forms, several times cheaper
    const Eigen::Matrix3d phi_r = data.phi_r;
    data.phi_r_inverse = phi_r.inverse();
    data.phi_r_det = phi_r.determinant();
    data.phi_r_inverted = true;
    return data.phi_r_det;
  }
  data.phi_r_lu.compute(data.phi_r);
  // P^-1 L^-1 ... in place: Eigen's inverse() would allocate.
  const auto& rows = data.phi_r_lu.permutationP().indices();  // P moves row i to rows(i)
  data.phi_r_inverse.setZero();
  for (Eigen::Index i = 0; i < rows.size(); ++i) data.phi_r_inverse(rows(i), i) = 1.0;
  data.phi_r_lu.matrixLU().triangularView<Eigen::UnitLower>().solveInPlace(data.phi_r_inverse);
  data.phi_r_lu.matrixLU().triangularView<Eigen::Upper>().solveInPlace(data.phi_r_inverse);
  data.phi_r_det = data.phi_r_lu.determinant();
  data.phi_r_inverted = true;
  return data.phi_r_det;
}

double norm_1(const MatX& m) { return m.cwiseAbs().colwise().sum().maxCoeff(); }

// Coordinate partitioning (Wehage and Haug): where Phi_r is invertible the
// loops give v_r = G v_a, G = -Phi_r^-1 Phi_a, so v = T v_a and
// ddq = T ddq_a + c with c_r = -Phi_r^-1 d/dt(Phi_q) v. The constraint
// forces do no work along T's columns (Phi_q T = 0), so projected on them
// the dynamics are T^T M T ddq_a = T^T (B u - h - M c), and the unactuated
// rows give the multipliers: Phi_r^T lambda = (B u - h - M ddq)_r. False,
// with ddq and lambda untouched, where Phi_r is not square or is
// ill-conditioned (or T^T M T is not positive definite).
bool solve_partitioned(const Model& model, const VecX& u, DynamicsData& data) {
  const int ne = model.ne(), na = model.na();
  if (static_cast<int>(model.unactuated.size()) != ne) return false;  // Phi_r not square
  MatX& t = data.tangent;
  for (int i = 0; i < na; ++i) {
    t.row(model.actuated[i]).setZero();
    t(model.actuated[i], i) = 1.0;
  }
  data.offset.setZero();
  if (ne > 0) {
    const double det = invert_phi_r(model, data);
    if (!(det != 0.0) || !(norm_1(data.phi_r) * norm_1(data.phi_r_inverse) * kPartitionedRcond <= 1.0)) return false;
    for (int i = 0; i < na; ++i) data.phi_a.col(i) = data.closure.phi_q.col(model.actuated[i]);
    data.tangent_rows.noalias() = -data.phi_r_inverse * data.phi_a;
    data.offset_rows.noalias() = -data.phi_r_inverse * data.closure.phi_q_rate_v;
    for (int k = 0; k < ne; ++k) {
      t.row(model.unactuated[k]) = data.tangent_rows.row(k);
      data.offset[model.unactuated[k]] = data.offset_rows[k];
    }
  }
  data.mass_tangent.noalias() = data.mass * t;
  data.reduced_mass.noalias() = t.transpose() * data.mass_tangent;
  data.reduced_llt.compute(data.reduced_mass);
  if (data.reduced_llt.info() != Eigen::Success) return false;
  data.force = -data.bias;
  for (int i = 0; i < na; ++i) data.force[model.actuated[i]] += u[i];
  data.force.noalias() -= data.mass * data.offset;
  data.reduced_force.noalias() = t.transpose() * data.force;
  data.reduced_llt.solveInPlace(data.reduced_force);
  data.ddq = data.offset;
  data.ddq.noalias() += t * data.reduced_force;
  if (ne > 0) {
    data.force = -data.bias;  // B u has no unactuated rows
    data.force.noalias() -= data.mass * data.ddq;
    for (int k = 0; k < ne; ++k) data.offset_rows[k] = data.force[model.unactuated[k]];
    data.lambda.noalias() = data.phi_r_inverse.transpose() * data.offset_rows;
  }
  return true;
}

}  // namespace

const VecX& forward_dynamics(const Model& model, const VecX& q, const VecX& v, const VecX& u, DynamicsData& data) {
  compute_mass_and_bias(model, q, v, data);
  return solve_forward_dynamics(model, u, data);
}

const VecX& solve_forward_dynamics(const Model& model, const VecX& u, DynamicsData& data) {
  data.partitioned = solve_partitioned(model, u, data);
  if (data.partitioned) {
    require_finite(data.ddq, "forward dynamics");
    return data.ddq;
  }
  const int nq = model.nq(), ne = model.ne();
  data.kkt.topLeftCorner(nq, nq) = data.mass;
  data.kkt_rhs.head(nq) = -data.bias;
  for (int i = 0; i < model.na(); ++i) data.kkt_rhs[model.actuated[i]] += u[i];
  if (ne > 0) {
    data.kkt.topRightCorner(nq, ne) = data.closure.phi_q.transpose();
    data.kkt.bottomLeftCorner(ne, nq) = data.closure.phi_q;
    data.kkt.bottomRightCorner(ne, ne).setZero();
    data.kkt_rhs.tail(ne) = -data.closure.phi_q_rate_v;
  }
  data.kkt_lu.compute(data.kkt);
  data.kkt_solution = data.kkt_lu.solve(data.kkt_rhs);
  data.ddq = data.kkt_solution.head(nq);
  data.lambda = data.kkt_solution.tail(ne);
  require_finite(data.kkt_solution, "forward dynamics");
  return data.ddq;
}

const MatX& forward_dynamics_actuation_map(const Model& model, DynamicsData& data) {
  const int na = model.na();
  if (data.partitioned) {  // ddq = offset + T (T^T M T)^-1 T^T (B u - ...), and T^T B = I
    data.reduced_inverse.setIdentity();
    data.reduced_llt.solveInPlace(data.reduced_inverse);
    data.actuation_map.noalias() = data.tangent * data.reduced_inverse;
    return data.actuation_map;
  }
  data.kkt_actuation.setZero();
  for (int i = 0; i < na; ++i) data.kkt_actuation(model.actuated[i], i) = 1.0;
  data.kkt_actuation_solution = data.kkt_lu.solve(data.kkt_actuation);
  data.actuation_map = data.kkt_actuation_solution.topRows(model.nq());
  return data.actuation_map;
}

const VecX& inverse_dynamics(const Model& model, const VecX& q, const VecX& v, const VecX& ddq, DynamicsData& data) {
  compute_mass_and_bias(model, q, v, data);
  const int nq = model.nq(), ne = model.ne(), na = model.na();
  // [B  -Phi_q^T] [u; lambda] = M ddq + h: square when the model is not
  // redundantly actuated, and invertible exactly when Phi_r is.
  data.kkt_rhs.head(nq).noalias() = data.mass * ddq;
  data.kkt_rhs.head(nq) += data.bias;
  MatX& system = data.actuation_system;
  system.setZero();
  for (int i = 0; i < na; ++i) system(model.actuated[i], i) = 1.0;
  if (ne > 0) {
    system.rightCols(ne) = -data.closure.phi_q.transpose();
    unactuated_columns(model, data.closure.phi_q, data.phi_r);
    data.phi_r_lu.compute(data.phi_r);
    if (std::abs(data.phi_r_lu.determinant()) < 1e-12)
      throw NumericalError("inverse dynamics: configuration is at a forward singularity");
  }
  data.actuation_lu.compute(system);
  data.kkt_solution.head(nq) = data.actuation_lu.solve(data.kkt_rhs.head(nq));
  data.u = data.kkt_solution.head(na);
  data.lambda = data.kkt_solution.segment(na, ne);
  require_finite(data.kkt_solution.head(nq), "inverse dynamics");
  return data.u;
}

double kinetic_energy(const Model& model, const VecX& q, const VecX& v, DynamicsData& data) {
  double energy = 0.0;
  for (const Body& body : model.bodies) {
    if (model.spatial) {
      SpatialPathKinematics& walk = data.spatial_body_walk;
      walk_spatial_path(model, model.link_paths[body.link], body.com, q, &v, walk);
      const Vec3 omega = walk.rotation.transpose() * walk.angular_rate;  // in the body's axes
      energy += 0.5 * (body.mass * walk.point_rate.squaredNorm() + omega.dot(body.inertia * omega));
    } else {
      PathKinematics& walk = data.closure.walk;
      walk_path(model, model.link_paths[body.link], body.com, q, &v, walk);
      energy += 0.5 * (body.mass * walk.point_rate.squaredNorm() +
                       body.inertia(2, 2) * walk.angular_rate * walk.angular_rate);
    }
  }
  return energy;
}

double potential_energy(const Model& model, const VecX& q, DynamicsData& data) {
  double energy = 0.0;
  for (const Body& body : model.bodies) {
    if (model.spatial) {
      walk_spatial_path(model, model.link_paths[body.link], body.com, q, nullptr, data.spatial_body_walk);
      energy -= body.mass * model.gravity.dot(data.spatial_body_walk.point);
    } else {
      energy -= body.mass *
                model.gravity.head<2>().dot(link_point_position(model, body.link, body.com, q, data.closure.walk));
    }
  }
  return energy;
}

namespace {

// f(q) of the model's singularity factor, and d log|f| / dq into `gradient`.
double factor_value(const SingularityFactor& f, const VecX& q) {
  double value = f.constant;
  for (const auto& [j, p] : f.powers) value *= std::pow(q[j], p);
  for (int j : f.cosines) value *= std::cos(q[j]);
  return value;
}
double factor_log_rate(const SingularityFactor& f, const VecX& q, const VecX& v) {
  double rate = 0.0;
  for (const auto& [j, p] : f.powers) rate += p * v[j] / q[j];
  for (int j : f.cosines) rate -= std::tan(q[j]) * v[j];
  return rate;
}

}  // namespace

double singularity_function(const Model& model, const VecX& q, DynamicsData& data) {
  if (model.ne() == 0) return 1.0;
  compute_closure(model, q, nullptr, ClosureOrder::jacobian, data.closure);
  return singularity_function_from_closure(model, data);
}

double singularity_function_from_closure(const Model& model, DynamicsData& data) {
  if (model.ne() == 0) return 1.0;
  unactuated_columns(model, data.closure.phi_q, data.phi_r);
  // One loop (the common case) gives a 3 x 3 Phi_r: its determinant in
  // closed form is several times cheaper than a dynamic-size LU.
  const double scale =
      model.singularity_factor.identity() ? 1.0 : 1.0 / factor_value(model.singularity_factor, data.closure.q);
  if (data.phi_r.rows() == 3) return scale * Eigen::Matrix3d(data.phi_r).determinant();
  data.phi_r_lu.compute(data.phi_r);
  return scale * data.phi_r_lu.determinant();
}

double singularity_gradient(const Model& model, const VecX& q, DynamicsData& data) {
  if (model.ne() > 0) compute_closure(model, q, nullptr, ClosureOrder::hessian, data.closure);
  return singularity_gradient_from_closure(model, data);
}

double singularity_gradient_from_closure(const Model& model, DynamicsData& data) {
  data.det_gradient.setZero();
  if (model.ne() == 0) return 1.0;
  const double det = invert_phi_r(model, data);
  const int nq = model.nq();
  const int nr = static_cast<int>(model.unactuated.size());
  // trace(Phi_r^-1 dPhi_r/dq_k) = sum_{a,b} inv(a,b) * d phi_r(b,a)/dq_k
  for (int k = 0; k < nq; ++k) {
    double trace = 0.0;
    for (int a = 0; a < nr; ++a) {
      const int col = model.unactuated[a];  // column a of Phi_r is coordinate col
      for (int b = 0; b < model.ne(); ++b) trace += data.phi_r_inverse(a, b) * data.closure.phi_qq(b, col * nq + k);
    }
    data.det_gradient[k] = det * trace;
  }
  const SingularityFactor& f = model.singularity_factor;
  if (f.identity()) return det;
  // s = det / f: grad s = (grad det - det grad log|f|) / f.
  const VecX& q = data.closure.q;
  for (const auto& [j, p] : f.powers) data.det_gradient[j] -= det * p / q[j];
  for (int j : f.cosines) data.det_gradient[j] += det * std::tan(q[j]);
  const double value = factor_value(f, q);
  data.det_gradient /= value;
  return det / value;
}

double singularity_log_rate(const Model& model, DynamicsData& data) {
  if (model.ne() == 0) return 0.0;
  if (!data.phi_r_inverted) invert_phi_r(model, data);
  // trace(Phi_r^-1 dPhi_r/dt) = sum_{a,b} inv(a,b) * d phi_r(b,a)/dt
  double trace = 0.0;
  for (std::size_t a = 0; a < model.unactuated.size(); ++a) {
    const auto inverse_row = data.phi_r_inverse.row(static_cast<Eigen::Index>(a));
    trace += inverse_row.dot(data.closure.phi_q_rate.col(model.unactuated[a]));
  }
  if (model.singularity_factor.identity()) return trace;
  return trace - factor_log_rate(model.singularity_factor, data.closure.q, data.closure.v);
}

}  // namespace kinoatlas
