#include "optimization/transcription.hpp"

#include <kinoatlas/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace kinoatlas::detail {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Central-difference steps, relative to max(1, |x|). ddq is quadratic in v
// at a fixed q (M, Phi_q and Phi_r depend on q alone), so its central
// differences in v are exact but for rounding, which a large step keeps
// small; in q the step balances truncation (step^2) against rounding. In u
// ddq is affine: its derivative is the forward dynamics' actuation map.
constexpr double kStepQ = 6e-6;
constexpr double kStepV = 1e-2;

double relative_step(double x, double step) { return step * std::max(1.0, std::abs(x)); }

}  // namespace

Transcription::Transcription(const Problem& problem, const std::vector<double>& mesh, Objective objective, double sign,
                             const VecX& seed)
    : model_(problem.model),
      avoidance_(problem.avoidance),
      layout_{problem.model.nq(), problem.model.na(), static_cast<int>(mesh.size())},
      mesh_(mesh),
      objective_(objective),
      sign_(sign),
      data_(problem.model) {
  const int nq = model_.nq(), na = model_.na();
  q_.resize(nq);
  v_.resize(nq);
  for (VecX& u : actions_) u.resize(na);
  for (MatX* m : {&ddq_a_, &plus_, &minus_, &difference_}) m->resize(na, 2);
  PointDynamics point{MatX(2 * na, 2), {MatX(2 * na, 2 * nq), MatX(2 * na, 2 * nq)}, MatX(2 * na, na)};
  nodes_.assign(layout_.intervals + 1, point);
  midpoint_ = point;
  collisions_.emplace(problem.model, problem.obstacles, problem.collisions);
  choose_clearance_pairs(seed);
}

void Transcription::choose_clearance_pairs(const VecX& seed) {
  const int pairs = static_cast<int>(collisions_->pairs().size());
  std::vector<int> all(pairs);
  for (int i = 0; i < pairs; ++i) all[i] = i;
  if (pairs > kMaxClearancePairs) {  // the closest along the seed, ties by index
    std::vector<double> least(pairs, kInfinity);
    VecX d(pairs);
    for (int p = 0; p < points(); ++p) {
      collisions_->pair_distances(q_at(seed, point_column(p)), all, d, nullptr);
      for (int i = 0; i < pairs; ++i) least[i] = std::min(least[i], d[i]);
    }
    std::stable_sort(all.begin(), all.end(), [&](int a, int b) { return least[a] < least[b]; });
    all.resize(kMaxClearancePairs);
    std::sort(all.begin(), all.end());
  }
  clearance_pairs_ = std::move(all);
  distances_.resize(clearance_rows());
}

int Transcription::jacobian_entries() const {
  const int defect_columns = 6 * layout_.nq + layout_.na + 1;
  return defect_rows() * defect_columns + points() * point_entries();
}

Bounds Transcription::variable_bounds(const VecX& start, const VecX& goal, double t_lower, double t_upper) const {
  const GridLayout& l = layout_;
  Bounds b{VecX::Constant(l.variables(), -kInfinity), VecX::Constant(l.variables(), kInfinity)};
  auto state_limits = [&](int column) {
    for (int j = 0; j < l.nq; ++j) {
      const Joint& joint = model_.joints[j];
      if (joint.lower) b.lower[column + j] = *joint.lower;
      if (joint.upper) b.upper[column + j] = *joint.upper;
      b.lower[column + l.nq + j] = -joint.velocity_limit;
      b.upper[column + l.nq + j] = joint.velocity_limit;
    }
  };
  for (int k = 0; k < l.intervals; ++k) {
    state_limits(l.node(k));
    state_limits(l.midpoint(k));
    for (int a = 0; a < l.na; ++a) {
      const double limit = model_.joints[model_.actuated[a]].effort_limit;
      b.lower[l.action(k) + a] = -limit;
      b.upper[l.action(k) + a] = limit;
    }
  }
  b.lower.segment(l.node(0), l.state()) = b.upper.segment(l.node(0), l.state()) = start;
  b.lower.segment(l.node(l.intervals), l.state()) = b.upper.segment(l.node(l.intervals), l.state()) = goal;
  b.lower[l.duration()] = t_lower;
  b.upper[l.duration()] = t_upper;
  return b;
}

Bounds Transcription::constraint_bounds() const {
  Bounds b{VecX::Zero(constraints()), VecX::Zero(constraints())};
  const int ne = model_.ne();
  for (int p = 0; p < points(); ++p) {
    const int first = defect_rows() + p * point_rows() + 2 * ne;
    if (has_sign_row()) b.lower[first] = avoidance_.margin;
    b.lower.segment(first + (has_sign_row() ? 1 : 0), clearance_rows()).setConstant(collisions_->clearance());
    b.upper.segment(first, point_rows() - 2 * ne).setConstant(kInfinity);
  }
  return b;
}

double Transcription::objective_value(const VecX& z) const {
  const GridLayout& l = layout_;
  if (objective_ == Objective::time) return z[l.duration()];
  double sum = 0.0;
  for (int k = 0; k < l.intervals; ++k) sum += mesh_[k] * z.segment(l.action(k), l.na).squaredNorm();
  return z[l.duration()] * sum;
}

void Transcription::objective_gradient(const VecX& z, VecX& gradient) const {
  const GridLayout& l = layout_;
  gradient.setZero(l.variables());
  if (objective_ == Objective::time) {
    gradient[l.duration()] = 1.0;
    return;
  }
  double sum = 0.0;
  for (int k = 0; k < l.intervals; ++k) {
    const auto u = z.segment(l.action(k), l.na);
    gradient.segment(l.action(k), l.na) = 2.0 * z[l.duration()] * mesh_[k] * u;
    sum += mesh_[k] * u.squaredNorm();
  }
  gradient[l.duration()] = sum;
}

bool Transcription::accelerations(int count, MatX& ddq_a) {
  const std::vector<int>& actuated = model_.actuated;
  try {
    const VecX& ddq = forward_dynamics(model_, q_, v_, actions_[0], data_);
    for (int a = 0; a < layout_.na; ++a) ddq_a(a, 0) = ddq[actuated[a]];
    if (count > 1) {
      const MatX& map = forward_dynamics_actuation_map(model_, data_);
      for (int a = 0; a < layout_.na; ++a)
        ddq_a(a, 1) = ddq_a(a, 0) + map.row(actuated[a]).dot(actions_[1] - actions_[0]);
    }
  } catch (const NumericalError&) {
    return false;
  }
  return ddq_a.leftCols(count).allFinite();
}

bool Transcription::dynamics(Eigen::Ref<const VecX> x, int count, PointDynamics& out, bool derivatives) {
  const int nq = layout_.nq, na = layout_.na;
  const std::vector<int>& actuated = model_.actuated;
  q_ = x.head(nq);
  v_ = x.tail(nq);
  if (!accelerations(count, ddq_a_)) return false;
  for (int i = 0; i < count; ++i) {
    for (int a = 0; a < na; ++a) out.f(a, i) = v_[actuated[a]];
    out.f.col(i).tail(na) = ddq_a_.col(i);
  }
  if (!derivatives) return true;
  // dF/du exactly, from the factorisation the forward dynamics made.
  const MatX& map = forward_dynamics_actuation_map(model_, data_);
  out.f_u.topRows(na).setZero();
  for (int a = 0; a < na; ++a) out.f_u.row(na + a) = map.row(actuated[a]);
  for (int i = 0; i < count; ++i) {
    out.f_x[i].setZero();
    for (int a = 0; a < na; ++a) out.f_x[i](a, nq + actuated[a]) = 1.0;
  }
  // Central differences of ddq_a in one coordinate, under the first
  // `actions` actions, into difference_.
  auto column = [&](VecX& variable, int j, double step, int actions) {
    const double saved = variable[j];
    const double e = relative_step(saved, step);
    variable[j] = saved + e;
    const bool ok = accelerations(actions, plus_);
    variable[j] = saved - e;
    const bool ok2 = ok && accelerations(actions, minus_);
    variable[j] = saved;
    if (ok2) difference_.leftCols(actions) = (plus_.leftCols(actions) - minus_.leftCols(actions)) / (2.0 * e);
    return ok2;
  };
  for (int j = 0; j < nq; ++j) {
    if (!column(q_, j, kStepQ, count)) return false;
    for (int i = 0; i < count; ++i) out.f_x[i].col(j).tail(na) = difference_.col(i);
    // The actuation map depends on q alone: dF/dv is the same under every action.
    if (!column(v_, j, kStepV, 1)) return false;
    for (int i = 0; i < count; ++i) out.f_x[i].col(nq + j).tail(na) = difference_.col(0);
  }
  return true;
}

bool Transcription::all_node_dynamics(const VecX& z, bool derivatives) {
  const GridLayout& l = layout_;
  for (int k = 0; k <= l.intervals; ++k) {
    int count = 0;  // the actions of the intervals before and after node k, as_first and kAsLast say
    if (k > 0) actions_[count++] = z.segment(l.action(k - 1), l.na);
    if (k < l.intervals) actions_[count++] = z.segment(l.action(k), l.na);
    if (!dynamics(z.segment(l.node(k), l.state()), count, nodes_[k], derivatives)) return false;
  }
  return true;
}

bool Transcription::midpoint_dynamics(const VecX& z, int k, bool derivatives) {
  actions_[0] = z.segment(layout_.action(k), layout_.na);
  return dynamics(z.segment(layout_.midpoint(k), layout_.state()), 1, midpoint_, derivatives);
}

void Transcription::point_values(const VecX& z, int p, Eigen::Ref<VecX> g) {
  const int ne = model_.ne(), column = point_column(p);
  q_ = q_at(z, column);
  v_ = v_at(z, column);
  if (ne > 0) {
    compute_closure(model_, q_, &v_, ClosureOrder::jacobian, data_.closure);
    g.head(ne) = data_.closure.phi;
    g.segment(ne, ne).noalias() = data_.closure.phi_q * v_;
  }
  if (has_sign_row()) g[2 * ne] = sign_ * singularity_function_from_closure(model_, data_);
  if (clearance_rows() > 0) collisions_->pair_distances(q_, clearance_pairs_, g.tail(clearance_rows()), nullptr);
}

bool Transcription::constraint_values(const VecX& z, VecX& g) {
  const GridLayout& l = layout_;
  const int na = l.na;
  g.resize(constraints());
  if (!all_node_dynamics(z, false)) return false;
  for (int k = 0; k < l.intervals; ++k) {
    if (!midpoint_dynamics(z, k, false)) return false;
    const auto f_node = nodes_[k].f.col(as_first(k)), f_end = nodes_[k + 1].f.col(kAsLast);
    const auto f_mid = midpoint_.f.col(0);
    const double h = z[l.duration()] * mesh_[k];
    auto defect = g.segment(4 * na * k, 4 * na);
    for (int a = 0; a < na; ++a) {
      const int j = model_.actuated[a];
      for (int part = 0; part < 2; ++part) {  // q_a, then v_a
        const int c = part * l.nq + j, r = part * na + a;
        const double x0 = z[l.node(k) + c], xm = z[l.midpoint(k) + c], x1 = z[l.node(k + 1) + c];
        defect[r] = xm - 0.5 * (x0 + x1) - h / 8.0 * (f_node[r] - f_end[r]);
        defect[2 * na + r] = x1 - x0 - h / 6.0 * (f_node[r] + 4.0 * f_mid[r] + f_end[r]);
      }
    }
  }
  for (int p = 0; p < points(); ++p) point_values(z, p, g.segment(defect_rows() + p * point_rows(), point_rows()));
  return g.allFinite();
}

void Transcription::jacobian_structure(std::vector<int>& rows, std::vector<int>& columns) const {
  const GridLayout& l = layout_;
  rows.clear();
  columns.clear();
  const int width = 6 * l.nq + l.na;
  for (int k = 0; k < l.intervals; ++k) {
    for (int r = 0; r < 4 * l.na; ++r) {
      for (int c = 0; c <= width; ++c) {
        rows.push_back(4 * l.na * k + r);
        columns.push_back(c < width ? l.node(k) + c : l.duration());
      }
    }
  }
  const int ne = model_.ne();
  for (int p = 0; p < points(); ++p) {
    const int first = defect_rows() + p * point_rows(), column = point_column(p);
    for (int r = 0; r < 2 * ne; ++r) {
      for (int c = 0; c < l.state(); ++c) {
        rows.push_back(first + r);
        columns.push_back(column + c);
      }
    }
    // The sign and clearance rows, in q.
    for (int r = 2 * ne; r < point_rows(); ++r) {
      for (int c = 0; c < l.nq; ++c) {
        rows.push_back(first + r);
        columns.push_back(column + c);
      }
    }
  }
}

void Transcription::point_jacobian(const VecX& z, int p, double* values) {
  const int nq = layout_.nq, ne = model_.ne(), column = point_column(p);
  q_ = q_at(z, column);
  v_ = v_at(z, column);
  if (ne > 0) compute_closure(model_, q_, &v_, ClosureOrder::hessian, data_.closure);
  const MatX& phi_q = data_.closure.phi_q;
  const MatX& phi_qq = data_.closure.phi_qq;
  for (int r = 0; r < ne; ++r) {  // Phi: [Phi_q, 0]
    for (int c = 0; c < nq; ++c) *values++ = phi_q(r, c);
    for (int c = 0; c < nq; ++c) *values++ = 0.0;
  }
  for (int r = 0; r < ne; ++r) {  // Phi_q v: [sum_j v_j d^2 Phi / dq_j dq_c, Phi_q]
    for (int c = 0; c < nq; ++c) {
      double sum = 0.0;
      for (int j = 0; j < nq; ++j) sum += v_[j] * phi_qq(r, j * nq + c);
      *values++ = sum;
    }
    for (int c = 0; c < nq; ++c) *values++ = phi_q(r, c);
  }
  if (has_sign_row()) {
    singularity_gradient_from_closure(model_, data_);
    for (int c = 0; c < nq; ++c) *values++ = sign_ * data_.det_gradient[c];
  }
  if (clearance_rows() == 0) return;
  collisions_->pair_distances(q_, clearance_pairs_, distances_, &distance_gradients_);
  for (int r = 0; r < clearance_rows(); ++r)
    for (int c = 0; c < nq; ++c) *values++ = distance_gradients_(r, c);
}

bool Transcription::jacobian_values(const VecX& z, VecX& values) {
  const GridLayout& l = layout_;
  const int nq = l.nq, na = l.na, width = 6 * nq + na;
  values.resize(jacobian_entries());
  // The selection S of the actuated rows of a state.
  auto selected = [&](int r) { return (r < na ? 0 : nq) + model_.actuated[r % na]; };
  double* out = values.data();
  MatX block(4 * na, width + 1);
  if (!all_node_dynamics(z, true)) return false;
  for (int k = 0; k < l.intervals; ++k) {
    if (!midpoint_dynamics(z, k, true)) return false;
    const PointDynamics &node = nodes_[k], &end = nodes_[k + 1];
    const auto f_node = node.f.col(as_first(k)), f_end = end.f.col(kAsLast);
    const auto f_mid = std::as_const(midpoint_).f.col(0);
    const MatX &fx_node = node.f_x[as_first(k)], &fx_end = end.f_x[kAsLast], &fx_mid = midpoint_.f_x[0];
    const MatX &fu_node = node.f_u, &fu_end = end.f_u, &fu_mid = midpoint_.f_u;
    const double h = z[l.duration()] * mesh_[k], w = mesh_[k];
    const int x0 = 0, uk = 2 * nq, xm = 2 * nq + na, x1 = 4 * nq + na;
    block.setZero();
    auto mid = block.topRows(2 * na);
    auto simpson = block.bottomRows(2 * na);
    mid.middleCols(x0, 2 * nq) = -h / 8.0 * fx_node;
    mid.middleCols(x1, 2 * nq) = h / 8.0 * fx_end;
    mid.middleCols(uk, na) = -h / 8.0 * (fu_node - fu_end);
    mid.col(width) = -w / 8.0 * (f_node - f_end);
    simpson.middleCols(x0, 2 * nq) = -h / 6.0 * fx_node;
    simpson.middleCols(xm, 2 * nq) = -4.0 * h / 6.0 * fx_mid;
    simpson.middleCols(x1, 2 * nq) = -h / 6.0 * fx_end;
    simpson.middleCols(uk, na) = -h / 6.0 * (fu_node + 4.0 * fu_mid + fu_end);
    simpson.col(width) = -w / 6.0 * (f_node + 4.0 * f_mid + f_end);
    for (int r = 0; r < 2 * na; ++r) {
      const int s = selected(r);
      mid(r, xm + s) += 1.0;
      mid(r, x0 + s) -= 0.5;
      mid(r, x1 + s) -= 0.5;
      simpson(r, x1 + s) += 1.0;
      simpson(r, x0 + s) -= 1.0;
    }
    for (int r = 0; r < 4 * na; ++r)
      for (int c = 0; c <= width; ++c) *out++ = block(r, c);
  }
  for (int p = 0; p < points(); ++p, out += point_entries()) point_jacobian(z, p, out);
  return values.allFinite();
}

}  // namespace kinoatlas::detail
