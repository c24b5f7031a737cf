// Constrained dynamics against closed forms, the reference tables, energy
// balance and finite differences.
#include "test_support.hpp"

#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/manifold/projected_rk4.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace kinoatlas {
namespace {

using testing::shipped_model;

double total_energy(const Model& model, const VecX& q, const VecX& v, DynamicsData& data) {
  return kinetic_energy(model, q, v, data) + potential_energy(model, q, data);
}

TEST(FiveBarReference, Energies) {
  const Model model = shipped_model("five_bar");
  DynamicsData data(model);
  const VecX zero = VecX::Zero(5);
  EXPECT_NEAR(total_energy(model, testing::five_bar_start_q(), zero, data), -40.136398, 1e-5);
  EXPECT_NEAR(total_energy(model, testing::five_bar_goal_q(), testing::five_bar_goal_v(), data), 112.399515, 1e-5);
}

TEST(FourBarReference, Energies) {
  const Model model = shipped_model("four_bar");
  DynamicsData data(model);
  const VecX zero = VecX::Zero(4);
  EXPECT_NEAR(total_energy(model, testing::four_bar_start_q(), zero, data), -31.006839, 1e-5);
  EXPECT_NEAR(total_energy(model, testing::four_bar_goal_q(), zero, data), 20.593965, 1e-5);
}

TEST(FiveBarReference, HoldingTorquesAtTheStart) {
  const Model model = shipped_model("five_bar");
  DynamicsData data(model);
  const VecX zero = VecX::Zero(5);
  const VecX& u = inverse_dynamics(model, testing::five_bar_start_q(), zero, zero, data);
  EXPECT_NEAR(u[0], -4.573409, 1e-5);
  EXPECT_NEAR(u[1], -2.694671, 1e-5);
  // ... and the robot indeed stays at rest under them.
  const VecX ddq = forward_dynamics(model, testing::five_bar_start_q(), zero, VecX(u), data);
  EXPECT_LT(ddq.norm(), 1e-9);
}

TEST(Pendulum, AccelerationIsTheClosedForm) {
  Model model = shipped_model("pendulum");
  DynamicsData data(model);
  const double g = 9.80665, l = 1.0, m = 1.0;
  for (double c : {0.0, 0.3}) {
    model.joints[0].damping = c;
    for (double theta : {-2.5, -0.4, 0.0, 0.7, 3.0}) {
      for (double omega : {0.0, 1.5}) {
        const VecX q = VecX::Constant(1, theta), v = VecX::Constant(1, omega);
        const double ddq = forward_dynamics(model, q, v, VecX::Zero(1), data)[0];
        EXPECT_NEAR(ddq, -(g / l) * std::sin(theta) - c * omega / (m * l * l), 1e-12);
      }
    }
  }
}

// With no damping and no torque, the largest relative change of the energy
// over a swing of `seconds` from (q, v) in RK4 steps of h; it must swing.
double undamped_energy_drift(Model model, VecX q, VecX v, double seconds, double h) {
  for (Joint& joint : model.joints) joint.damping = 0.0;
  DynamicsData data(model);
  ProjectedRk4 rk4(model);
  const VecX u = VecX::Zero(model.na());
  const double e0 = total_energy(model, q, v, data);
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(std::lround(seconds / h)); ++i) {
    rk4.step(model, q, v, u, h);
    worst = std::max(worst, std::abs(total_energy(model, q, v, data) - e0));
  }
  EXPECT_GT(v.norm(), 0.1);
  return worst / std::abs(e0);
}

TEST(FiveBar, UndampedSwingConservesEnergy) {
  EXPECT_LT(undamped_energy_drift(shipped_model("five_bar"), testing::five_bar_start_q(), VecX::Zero(5), 2.0, 1e-3),
            1e-6);
}

// In space, from the Delta's start (the belt's velocity): the drift is the
// integrator's alone, falling as h^4 (measured 2.7e-6, 1.5e-7, 9e-9 at 1,
// 0.5, 0.25 ms): gyroscopic and velocity terms agree with the energy.
TEST(Delta, UndampedSwingConservesEnergy) {
  const Vec3 p = testing::delta_start_position();
  const VecX q = testing::delta_configuration(p), v = testing::delta_rates(p, testing::delta_start_velocity());
  const double coarse = undamped_energy_drift(shipped_model("delta"), q, v, 0.4, 5e-4);
  const double fine = undamped_energy_drift(shipped_model("delta"), q, v, 0.4, 2.5e-4);
  EXPECT_LT(fine, 3e-8);
  EXPECT_GT(coarse / fine, 10.0);  // fourth order: 16
}

class ShippedModel : public ::testing::TestWithParam<std::string> {};

// check(q, v, u, trial) at `trials` random states of `model` (q closing its
// loops, v tangent to them, u within the effort limits), drawn from `seed`.
template <class Check>
void at_random_states(const Model& model, unsigned seed, int trials, Check check) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    const VecX u = testing::random_action(model, rng);
    check(q, v, u, trial);
  }
}

// dE/dt = u . d(a)/dt - sum c_i v_i^2, with dE/dt from finite differences
// of the energy along (v, ddq).
TEST_P(ShippedModel, PowerBalanceAtRandomStates) {
  const Model model = shipped_model(GetParam());
  DynamicsData data(model);
  const double eps = 1e-6;
  at_random_states(model, 21, 10, [&](const VecX& q, const VecX& v, const VecX& u, int trial) {
    const VecX ddq = forward_dynamics(model, q, v, u, data);
    const double rate = (total_energy(model, q + eps * v, v + eps * ddq, data) -
                         total_energy(model, q - eps * v, v - eps * ddq, data)) /
                        (2 * eps);
    double power = 0.0;
    for (int i = 0; i < model.na(); ++i) power += u[i] * v[model.actuated[i]];
    for (int i = 0; i < model.nq(); ++i) power -= model.joints[i].damping * v[i] * v[i];
    EXPECT_NEAR(rate, power, 1e-5 * (1 + std::abs(power))) << "trial " << trial;
  });
}

// The velocity-product part of h is dM/dt v - 1/2 d(v^T M v)/dq, the
// Lagrangian's derivative terms, computed here by finite differences of M.
TEST_P(ShippedModel, VelocityProductsAreTheMassMatrixDerivatives) {
  Model model = shipped_model(GetParam());
  for (Joint& joint : model.joints) joint.damping = 0.0;
  DynamicsData data(model);
  std::mt19937 rng(22);
  const double eps = 1e-6;
  const int nq = model.nq();
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = testing::random_configuration(model, testing::seed_configuration(model), rng);
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    compute_mass_and_bias(model, q, VecX::Zero(nq), data);
    const VecX gravity_part = data.bias;
    compute_mass_and_bias(model, q, v, data);
    const VecX velocity_products = data.bias - gravity_part;

    compute_mass_and_bias(model, q + eps * v, v, data);
    const MatX m_plus = data.mass;
    compute_mass_and_bias(model, q - eps * v, v, data);
    const VecX m_dot_v = (m_plus - data.mass) / (2 * eps) * v;
    VecX dT_dq(nq);
    for (int k = 0; k < nq; ++k) {
      VecX qp = q, qm = q;
      qp[k] += eps;
      qm[k] -= eps;
      // kinetic energy as a function of the coordinates, at fixed v
      dT_dq[k] = (kinetic_energy(model, qp, v, data) - kinetic_energy(model, qm, v, data)) / (2 * eps);
    }
    EXPECT_LT((velocity_products - (m_dot_v - dT_dq)).norm(), 1e-6 * (1 + velocity_products.norm()))
        << "trial " << trial;
  }
}

TEST_P(ShippedModel, InverseDynamicsReturnsTheAppliedForces) {
  const Model model = shipped_model(GetParam());
  DynamicsData data(model);
  at_random_states(model, 23, 10, [&](const VecX& q, const VecX& v, const VecX& u, int trial) {
    const VecX ddq = forward_dynamics(model, q, v, u, data);
    const VecX recovered = inverse_dynamics(model, q, v, ddq, data);
    EXPECT_LT((recovered - u).norm(), 1e-9 * (1 + u.norm())) << "trial " << trial;
  });
}

TEST_P(ShippedModel, AccelerationsSatisfyTheConstraints) {
  const Model model = shipped_model(GetParam());
  DynamicsData data(model);
  at_random_states(model, 24, 10, [&](const VecX& q, const VecX& v, const VecX& u, int trial) {
    const VecX ddq = forward_dynamics(model, q, v, u, data);
    if (model.ne() == 0) return;
    EXPECT_LT((data.closure.phi_q * ddq + data.closure.phi_q_rate_v).norm(), 1e-10) << "trial " << trial;
  });
}

// ddq is affine in u: the actuation map of one solve gives the
// accelerations under other forces, each checked by its own forward dynamics.
void expect_actuation_map_gives_other_forces(const Model& model, const VecX& q, const VecX& v, const VecX& u,
                                             std::mt19937& rng, DynamicsData& data) {
  const VecX ddq = forward_dynamics(model, q, v, u, data);
  const MatX map = forward_dynamics_actuation_map(model, data);
  ASSERT_EQ(map.rows(), model.nq());
  ASSERT_EQ(map.cols(), model.na());
  for (int trial = 0; trial < 3; ++trial) {
    const VecX other = testing::random_action(model, rng);
    const VecX expected = forward_dynamics(model, q, v, other, data);
    EXPECT_LT((ddq + map * (other - u) - expected).norm(), 1e-9 * (1.0 + expected.norm()));
  }
}

TEST_P(ShippedModel, ActuationMapGivesTheAccelerationsUnderOtherForces) {
  const Model model = shipped_model(GetParam());
  DynamicsData data(model);
  std::mt19937 rng(27);
  at_random_states(model, 25, 10, [&](const VecX& q, const VecX& v, const VecX& u, int) {
    expect_actuation_map_gives_other_forces(model, q, v, u, rng, data);
  });
}

// The Lagrange system [M Phi_q^T; Phi_q 0] [ddq; lambda] = [B u - h; -Phi_q' v]
// of the terms compute_mass_and_bias left in `data`, solved by a full-pivot LU.
VecX lagrange_solution(const Model& model, const VecX& u, const DynamicsData& data) {
  const int nq = model.nq(), ne = model.ne();
  MatX system = MatX::Zero(nq + ne, nq + ne);
  VecX rhs(nq + ne);
  system.topLeftCorner(nq, nq) = data.mass;
  rhs.head(nq) = -data.bias;
  for (int i = 0; i < model.na(); ++i) rhs[model.actuated[i]] += u[i];
  if (ne > 0) {
    system.topRightCorner(nq, ne) = data.closure.phi_q.transpose();
    system.bottomLeftCorner(ne, nq) = data.closure.phi_q;
    rhs.tail(ne) = -data.closure.phi_q_rate_v;
  }
  return system.fullPivLu().solve(rhs);
}

// The accelerations and the multipliers (the loops' internal forces) are the
// Lagrange system's, solved here by another factorisation.
TEST_P(ShippedModel, AccelerationsAndMultipliersSolveTheLagrangeSystem) {
  const Model model = shipped_model(GetParam());
  DynamicsData data(model);
  at_random_states(model, 25, 20, [&](const VecX& q, const VecX& v, const VecX& u, int trial) {
    const VecX ddq = forward_dynamics(model, q, v, u, data);
    const VecX expected = lagrange_solution(model, u, data);
    const double scale = 1.0 + expected.norm();
    EXPECT_LT((ddq - expected.head(model.nq())).norm(), 1e-10 * scale) << "trial " << trial;
    EXPECT_LT((data.lambda - expected.tail(model.ne())).norm(), 1e-10 * scale) << "trial " << trial;
  });
}

// The five-bar with its distal links aligned (q3 = 0) and link 2 at q1:
// elbow B is where link 5 (1.14 m from J5) meets the aligned distal links
// (1.8 m from elbow A). Angles are clockwise-positive, link k pointing
// along (cos phi_k, -sin phi_k) with phi2 = q1, phi3 = q1 + q2, ...
VecX five_bar_with_aligned_distal_links(double q1) {
  const Vec2 j5(0.0, 0.0), j1(0.6472, 0.0);
  const auto direction = [](const Vec2& from, const Vec2& to) {
    return -std::atan2(to.y() - from.y(), to.x() - from.x());
  };
  const Vec2 a = j1 + 1.14 * Vec2(std::cos(q1), -std::sin(q1));
  const double d = (a - j5).norm(), r5 = 1.14, r34 = 1.8;
  const double along = (d * d + r5 * r5 - r34 * r34) / (2 * d);
  const Vec2 axis = (a - j5) / d;
  const Vec2 b = j5 + along * axis - std::sqrt(r5 * r5 - along * along) * Vec2(-axis.y(), axis.x());
  const double phi3 = direction(a, b), phi5 = direction(b, j5);
  VecX q(5);
  q << q1, phi3 - q1, 0.0, phi5 - phi3, 0.0;
  q[4] = std::remainder(-q.head(4).sum(), 2 * std::numbers::pi);
  return q;
}

// d/dt log|det(Phi_r)| from d/dt(Phi_q) (planar models) is Jacobi's formula
// with the Hessian, grad(det) . v / det, and the finite difference of
// log|det| along v; with the inverse the partitioned solve left and without.
TEST_P(ShippedModel, LogRateOfTheSingularityFunctionIsJacobisFormula) {
  const Model model = shipped_model(GetParam());
  if (model.ne() == 0) GTEST_SKIP() << "no loops";
  DynamicsData data(model), reference(model);
  const double eps = 1e-6;
  at_random_states(model, 27, 10, [&](const VecX& q, const VecX& v, const VecX& u, int trial) {
    const double det = singularity_gradient(model, q, reference);
    const double expected = reference.det_gradient.dot(v) / det;
    const double fd = (std::log(std::abs(singularity_function(model, q + eps * v, reference))) -
                       std::log(std::abs(singularity_function(model, q - eps * v, reference)))) /
                      (2 * eps);
    EXPECT_NEAR(expected, fd, 1e-6 * (1 + std::abs(fd))) << "trial " << trial;
    for (const bool solved : {false, true}) {
      compute_mass_and_bias(model, q, v, data, ClosureOrder::jacobian_rate);
      if (solved) solve_forward_dynamics(model, u, data);
      EXPECT_EQ(data.phi_r_inverted, solved);
      const double rate = singularity_log_rate(model, data);
      EXPECT_NEAR(data.phi_r_det, det, 1e-12 * std::abs(det)) << "trial " << trial;
      EXPECT_NEAR(rate, expected, 1e-10 * (1 + std::abs(expected))) << "trial " << trial << ", solved " << solved;
    }
    // d/dt(Phi_q) is the Hessian contracted with v: sum_k Phi_qq(:, j, k) v_k.
    const int nq = model.nq();
    compute_closure(model, q, &v, ClosureOrder::hessian, reference.closure);
    MatX contracted = MatX::Zero(model.ne(), nq);
    for (int j = 0; j < nq; ++j)
      for (int k = 0; k < nq; ++k) contracted.col(j) += v[k] * reference.closure.phi_qq.col(j * nq + k);
    const double size = 1.0 + contracted.cwiseAbs().maxCoeff();
    EXPECT_LT((data.closure.phi_q_rate - contracted).cwiseAbs().maxCoeff(), 1e-12 * size) << "trial " << trial;
  });
}

// At a forward singularity Phi_r is singular, but Phi_q is not: the
// Lagrange system stays well posed, and forward dynamics gives its
// accelerations (what the planner's margin avoids is the actuators losing
// control there, not the dynamics failing).
TEST(FiveBar, AccelerationsAtAForwardSingularity) {
  const Model model = shipped_model("five_bar");
  DynamicsData data(model);
  std::mt19937 rng(26);
  for (const double q1 : {-2.0, -1.5, -1.0, -0.5}) {
    const VecX q = five_bar_with_aligned_distal_links(q1);
    compute_closure(model, q, nullptr, ClosureOrder::residual, data.closure);
    ASSERT_LT(data.closure.phi.norm(), 1e-12) << "q1 = " << q1;
    ASSERT_LT(std::abs(singularity_function(model, q, data)), 1e-12);
    const VecX v = testing::random_tangent_velocity(model, q, rng);
    const VecX u = testing::random_action(model, rng);
    const VecX ddq = forward_dynamics(model, q, v, u, data);
    const VecX expected = lagrange_solution(model, u, data);
    EXPECT_LT((ddq - expected.head(model.nq())).norm(), 1e-8 * (1.0 + expected.norm()));
    EXPECT_LT((data.closure.phi_q * ddq + data.closure.phi_q_rate_v).norm(), 1e-10);
    EXPECT_FALSE(data.partitioned);  // the KKT system's solve, whose actuation map follows
    expect_actuation_map_gives_other_forces(model, q, v, u, rng, data);
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, ShippedModel,
                         ::testing::Values("five_bar", "four_bar", "pendulum", "three_rrr", "delta"));

}  // namespace
}  // namespace kinoatlas
