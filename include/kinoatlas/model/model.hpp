#pragma once
/// @file
/// The immutable description of a closed-chain mechanism, planar or spatial.
///
/// A Model is built once (usually by load_model) and never changes; every
/// algorithm takes it by const reference together with a data struct that
/// holds the scratch memory (ClosureData, DynamicsData, ...). Coordinates q are the joint
/// variables in the order the joints are listed in the file; the paper's
/// partition q = (a, r) is kept as two index lists (actuated, unactuated).
///
/// Geometry is stored in 3-D for both kinds. A planar model lies in z = 0:
/// its points have z = 0, its revolute axes are +z or -z, its slide
/// directions and gravity are in the plane, and only the inertias' zz entry
/// counts. Every link frame has the base's orientation at q = 0; a joint
/// turns (or slides) its child frame about (along) its axis, given in the
/// parent frame.

#include <kinoatlas/core/angle.hpp>
#include <kinoatlas/core/types.hpp>
#include <kinoatlas/model/shape.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace kinoatlas {

/// A universal joint of the file becomes two revolute joints through one
/// point with a massless cross link between them (as MuJoCo models it), so
/// that every joint owns exactly one coordinate.
enum class JointType { revolute, prismatic };

/// The most collision shapes one link may have: a clearance query visits
/// every pair of one link's shapes whose boxes overlap (100,000 capsules on
/// one link took minutes a query), so that a model is refused beyond it.
inline constexpr int kMaxLinkShapes = 64;

struct Link {
  std::string name;
  double mass = 0.0;            ///< kg
  Vec3 com = Vec3::Zero();      ///< centre of mass in the link frame, m
  Mat3 inertia = Mat3::Zero();  ///< about the centre of mass, kg m^2
  std::vector<Shape> shapes;    ///< collision geometry in the link frame (may be empty)
};

/// A rigid mass element fixed on a link: every link's own mass and every load.
/// Dynamics sums over bodies, so a load is just one more body.
struct Body {
  std::string name;
  int link = 0;
  double mass = 0.0;
  Vec3 com = Vec3::Zero();      ///< in the link frame
  Mat3 inertia = Mat3::Zero();  ///< about its own centre of mass, link axes
};

struct Joint {
  std::string name;  ///< also the name of its coordinate
  JointType type = JointType::revolute;
  int parent = 0;  ///< link index; 0 is the fixed base
  int child = 0;
  Vec3 parent_point = Vec3::Zero();  ///< joint location in the parent frame
  Vec3 child_point = Vec3::Zero();   ///< joint location in the child frame
  /// Unit vector in the parent frame: the rotation axis of a revolute joint
  /// (positive q turns the child counter-clockwise about it), the slide
  /// direction of a prismatic one (the child keeps the parent's orientation).
  /// Planar revolute joints: +z or -z, so axis.z() is the turning sign.
  Vec3 axis = Vec3::UnitZ();
  double damping = 0.0;                ///< viscous, N m s (or N s/m)
  double velocity_limit = 0.0;         ///< |dq/dt| bound, > 0
  std::optional<double> lower, upper;  ///< optional position limits
  bool actuated = false;
  double effort_limit = 0.0;  ///< |u| bound when actuated
};

/// A joint coordinate (or a difference of two) as an angle means it: wrapped
/// to [-pi, pi] for a revolute joint, unchanged for a prismatic one.
inline double wrapped(const Joint& joint, double value) {
  return joint.type == JointType::revolute ? wrap_angle(value) : value;
}

/// One step along a kinematic path: cross `joint` from its parent to its child
/// (direction = +1) or from its child to its parent (direction = -1).
struct PathStep {
  int joint = 0;
  int direction = 1;
};
using Path = std::vector<PathStep>;

struct EndEffector {
  int link = 0;
  Vec3 point = Vec3::Zero();  ///< in the link frame
};

/// A known factor of det(Phi_r), f(q) = constant prod q_j^p prod cos(q_k),
/// so that the singularity function, its margin and b bound the measure a
/// reference states, s = det(Phi_r) / f(q) (models/gough_stewart.yaml:
/// the platform's twist-to-leg-rate determinant). Powers are of prismatic
/// coordinates that stay positive, cosines of revolute ones.
struct SingularityFactor {
  double constant = 1.0;
  std::vector<std::pair<int, double>> powers;  ///< (coordinate, exponent)
  std::vector<int> cosines;                    ///< coordinates
  bool identity() const { return constant == 1.0 && powers.empty() && cosines.empty(); }
};

struct Model {
  std::string name;
  std::string source;    ///< file it was read from ("" when built in code)
  bool spatial = false;  ///< planar models keep to z = 0 (see above)
  Vec3 gravity{0.0, -9.80665, 0.0};

  std::vector<Link> links;    ///< links[0] is the fixed base
  std::vector<Joint> joints;  ///< joints[i] owns coordinate q[i]
  std::vector<Body> bodies;

  /// Each loop walks a cycle of joints and returns to the link it started
  /// from; its closure equations say that walking it is the identity motion:
  /// 3 rows per loop in the plane (x, y, angle), 6 in space (position,
  /// rotation), of which a spatial model keeps the independent ones.
  std::vector<Path> loops;
  /// Spatial models: the rows of the 6 per loop (loop l's row i is 6 l + i)
  /// that Phi keeps, in order; chosen at load (model/closure_rows.hpp).
  std::vector<int> closure_rows;
  /// The spanning-tree path from the base to every link (empty for the base).
  std::vector<Path> link_paths;

  std::vector<int> actuated;    ///< coordinate indices of a, in the order of u
  std::vector<int> unactuated;  ///< coordinate indices of r
  std::optional<EndEffector> end_effector;
  /// Coordinates whose signs (angles wrapped to (-pi, pi]) name the working
  /// mode, the inverse-kinematics branch (five-bar: the elbows q2, q4).
  /// Empty: the whole configuration space is one mode.
  std::vector<int> working_mode;
  SingularityFactor singularity_factor;  ///< identity unless the file gives one

  int nq() const { return static_cast<int>(joints.size()); }
  int na() const { return static_cast<int>(actuated.size()); }
  int rows_per_loop() const { return spatial ? 6 : 3; }
  int ne() const {  // rows of Phi
    return spatial ? static_cast<int>(closure_rows.size()) : 3 * static_cast<int>(loops.size());
  }
  int dof() const { return nq() - ne(); }  // d_C

  std::vector<std::string> coordinate_names() const;
  std::vector<std::string> actuated_names() const;
  int link_index(const std::string& name) const;   ///< -1 when absent
  int joint_index(const std::string& name) const;  ///< -1 when absent
};

/// InputError (the model file's `space`) unless the model is planar: for the
/// stages that do not handle spatial models yet (the workspace). `stage`
/// names the stage.
void require_planar(const Model& model, const std::string& stage);

/// The effort limits of the actuated coordinates, in the order of u.
inline VecX effort_limits(const Model& model) {
  VecX limits(model.na());
  for (int a = 0; a < model.na(); ++a) limits[a] = model.joints[model.actuated[a]].effort_limit;
  return limits;
}

}  // namespace kinoatlas
