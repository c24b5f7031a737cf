#pragma once
// The optimizer's nonlinear program (optimize.hpp): variables, bounds,
// constraints and their sparse Jacobian, independent of the solver.
//
// Variables, interval by interval: X_k (2 nq: q, v at node k), U_k (na),
// M_k (2 nq: the midpoint's state); then X_N and the duration T. Interval
// k lasts h_k = T w_k, with the mesh's fixed fractions w_k (sum 1).
//
// Constraints: for each interval the Hermite-Simpson defects of the
// actuated rows S x = (q_a, v_a), with F(x, u) = (v_a, ddq_a):
//   S M_k - (S X_k + S X_k+1) / 2 - h/8 (F(X_k) - F(X_k+1))     = 0  (2 na)
//   S X_k+1 - S X_k - h/6 (F(X_k) + 4 F(M_k) + F(X_k+1))         = 0  (2 na)
// all under U_k; then for every midpoint and every inner node the closure
// Phi(q) = 0, Phi_q v = 0 (2 ne), with avoidance sign * s(q) >= margin, and
// with obstacles or checked link pairs the distance of each pair >= the
// clearance (one row a pair, the kMaxClearancePairs closest along the seed).

#include <kinoatlas/collision/collision_checker.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/optimization/optimize.hpp>

#include <array>
#include <optional>
#include <vector>

namespace kinoatlas::detail {

struct GridLayout {
  int nq = 0, na = 0, intervals = 0;

  int state() const { return 2 * nq; }
  int block() const { return 4 * nq + na; }  // X_k, U_k, M_k
  int node(int k) const { return k * block(); }
  int action(int k) const { return k * block() + state(); }
  int midpoint(int k) const { return k * block() + state() + na; }
  int duration() const { return intervals * block() + state(); }
  int variables() const { return duration() + 1; }
};

// A lower and an upper bound per entry (infinite where there is none).
struct Bounds {
  VecX lower, upper;
};

class Transcription {
 public:
  // `problem` is the planning problem (effort limits with the reserve
  // applied, its clearance the constraints' bound); `mesh` the intervals'
  // fractions of the duration; `sign` that of the seed's s(q); `seed` the
  // variables the pairs with clearance rows are chosen along.
  Transcription(const Problem& problem, const std::vector<double>& mesh, Objective objective, double sign,
                const VecX& seed);
  Transcription(Problem&&, const std::vector<double>&, Objective, double, const VecX&) = delete;  // would dangle

  const GridLayout& layout() const { return layout_; }
  const std::vector<double>& mesh() const { return mesh_; }
  int constraints() const { return defect_rows() + points() * point_rows(); }
  int jacobian_entries() const;
  const Objective& objective() const { return objective_; }
  // The checked pairs (indices into CollisionChecker::pairs()) with a row.
  const std::vector<int>& clearance_pairs() const { return clearance_pairs_; }

  // Bounds of the variables: the start and goal fixed, limits, T within
  // [t_lower, t_upper] (equal to fix it).
  Bounds variable_bounds(const VecX& start, const VecX& goal, double t_lower, double t_upper) const;
  Bounds constraint_bounds() const;

  double objective_value(const VecX& z) const;
  void objective_gradient(const VecX& z, VecX& gradient) const;
  // False where the dynamics fail (a singular system, a non-finite result).
  bool constraint_values(const VecX& z, VecX& g);
  // Row and column of every Jacobian entry, in the order of the values.
  void jacobian_structure(std::vector<int>& rows, std::vector<int>& columns) const;
  bool jacobian_values(const VecX& z, VecX& values);

  // The state of node or midpoint columns, as (q, v).
  auto q_at(const VecX& z, int column) const { return z.segment(column, layout_.nq); }
  auto v_at(const VecX& z, int column) const { return z.segment(column + layout_.nq, layout_.nq); }

 private:
  int defect_rows() const { return 4 * layout_.na * layout_.intervals; }
  int points() const { return 2 * layout_.intervals - 1; }  // midpoints and inner nodes
  int point_rows() const { return 2 * model_.ne() + (has_sign_row() ? 1 : 0) + clearance_rows(); }
  int clearance_rows() const { return static_cast<int>(clearance_pairs_.size()); }
  // Jacobian entries of a point: the closure's in (q, v), the others' in q.
  int point_entries() const {
    return 2 * model_.ne() * layout_.state() + (point_rows() - 2 * model_.ne()) * layout_.nq;
  }
  bool has_sign_row() const { return avoidance_.enabled && model_.ne() > 0; }
  // The state column of point p: midpoint p / 2 (even p), node (p + 1) / 2.
  int point_column(int p) const { return p % 2 == 0 ? layout_.midpoint(p / 2) : layout_.node((p + 1) / 2); }

  // F = (v_a, ddq_a) at one state under one or two actions: a node's
  // under the actions of the intervals before and after it.
  struct PointDynamics {
    MatX f;                   // 2 na x 2: column i under action i
    std::array<MatX, 2> f_x;  // dF/dx under action i, 2 na x 2 nq
    MatX f_u;                 // dF/du, 2 na x na: F is affine in u, the same under every action
  };
  // F(x, actions_[i]) for i < count into out; with `derivatives`, its
  // derivatives too.
  bool dynamics(Eigen::Ref<const VecX> x, int count, PointDynamics& out, bool derivatives);
  // ddq_a under actions_[i], i < count, into column i of ddq_a (at q_, v_):
  // one forward dynamics, and the actuation map for the second action.
  bool accelerations(int count, MatX& ddq_a);
  // The column of nodes_[k].f (and f_x) under interval k's action (k is
  // the interval's first node) or under interval k - 1's (its last).
  static int as_first(int k) { return k > 0 ? 1 : 0; }
  static constexpr int kAsLast = 0;
  // Every node's F (nodes_); interval k's midpoint's (midpoint_).
  bool all_node_dynamics(const VecX& z, bool derivatives);
  bool midpoint_dynamics(const VecX& z, int k, bool derivatives);
  void point_values(const VecX& z, int p, Eigen::Ref<VecX> g);
  void point_jacobian(const VecX& z, int p, double* values);
  void choose_clearance_pairs(const VecX& seed);

  const Model& model_;
  SingularityAvoidance avoidance_;
  GridLayout layout_;
  std::vector<double> mesh_;
  Objective objective_;
  double sign_;
  std::optional<CollisionChecker> collisions_;
  std::vector<int> clearance_pairs_;
  VecX distances_;
  MatX distance_gradients_;
  DynamicsData data_;
  VecX q_, v_;
  std::array<VecX, 2> actions_;
  MatX ddq_a_, plus_, minus_, difference_;  // na x 2
  std::vector<PointDynamics> nodes_;        // per node
  PointDynamics midpoint_;                  // of the interval at hand
};

}  // namespace kinoatlas::detail
