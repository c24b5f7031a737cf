#include <kinoatlas/model/constraint_projection.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <cmath>

namespace kinoatlas {

ProjectedRk4::ProjectedRk4(const Model& model) : dynamics(model), q_stage(model.nq()), v_stage(model.nq()) {
  for (int i = 0; i < 4; ++i) {
    kq[i] = VecX::Zero(model.nq());
    kv[i] = VecX::Zero(model.nq());
  }
}

void ProjectedRk4::step_unprojected(const Model& model, VecX& q, VecX& v, const VecX& u, double h) {
  static constexpr double stage_weight[4] = {0.0, 0.5, 0.5, 1.0};
  for (int s = 0; s < 4; ++s) {
    q_stage = q;
    v_stage = v;
    if (s > 0) {
      q_stage.noalias() += stage_weight[s] * h * kq[s - 1];
      v_stage.noalias() += stage_weight[s] * h * kv[s - 1];
    }
    kq[s] = v_stage;
    kv[s] = forward_dynamics(model, q_stage, v_stage, u, dynamics);
  }
  q.noalias() += (h / 6.0) * (kq[0] + 2.0 * kq[1] + 2.0 * kq[2] + kq[3]);
  v.noalias() += (h / 6.0) * (kv[0] + 2.0 * kv[1] + 2.0 * kv[2] + kv[3]);
}

void ProjectedRk4::step(const Model& model, VecX& q, VecX& v, const VecX& u, double h) {
  step_unprojected(model, q, v, u, h);
  project_state(model, q, v, dynamics.closure);
}

}  // namespace kinoatlas
