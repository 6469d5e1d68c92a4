#pragma once

// Internal forces that keep every grasp inside its friction cone (theory.md, "Optimal internal forces").
//
// Every cycle the controller knows the wrench the object needs, F_L. The grasp matrix splits it into grasp
// wrenches that are affine in the internal forces y = [t; tau] (member tensions, internal moments):
//   w_i(y) = [f_i; m_i] = G^-1 [F_L; 0; 0] + G^-1 [0; y]
// A gripper squeezing with g holds w_i while its pads' friction carries the tangential load:
//   sqrt(|f_i - (n.f_i) n|^2 + (n.m_i / r)^2) <= eta mu N_i,   N_i = 2 g_i (+ n.f_i for a palm gripper)
//   |m_i - (n.m_i) n| <= eta a N_i   (the tilting moments, within the pads' pressure)
// (n the closing axis, r the pads' torsion radius, a their half-side, eta the margin). The optimiser chooses y and the grip forces
// g_i with the least squeeze:
//   minimise  sum_i g_i + (lambda / 2) |y|^2   subject to the cones, g_min <= g_i <= g_max
// For a given y each g_i is the least that satisfies its cone (a convex function of y), so the problem is the
// unconstrained convex minimisation of sum_i g_i(y) + lambda/2 |y|^2, solved by Newton's method on a smoothed
// form (kinks rounded by a fraction of a newton), warm-started from the last cycle. Sizes are bounded: nothing
// allocates.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <limits>

#include "coopmanip/grasp/grasp_layout.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::control {

/// Most internal forces (tensions and internal moments) of a linkage of kMaxGrasps grasps.
inline constexpr int kMaxInternalForces =
    grasp::memberCount(grasp::kMaxGrasps) + grasp::internalMomentCount(grasp::kMaxGrasps);

using InternalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxInternalForces, 1>;
using InternalMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxInternalForces, kMaxInternalForces>;
/// What loads a grasp's pads, its wrench [f; m] (world, about the grasp point), as an affine function a + B y
/// of the internal forces.
using PadLoadMap = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxInternalForces>;

/// How one gripper holds the object, from its arm model's pads.
struct GraspContact {
  Eigen::Vector3d n_E = Eigen::Vector3d::UnitZ();  // closing axis, end-effector frame (palm to finger), unit
  // true: one pad is fixed to the hand, so the normal load it carries adds to the squeeze (N = 2 g + n.f,
  // with n.f >= -g); false: two squeezing fingers (N = 2 g, |n.f| <= 2 g).
  bool palm = false;
  double torsion_radius = 0.0;  // m: a moment about n costs the friction of a force |n.m| / r; 0: not counted
  double half_side = 0.0;  // m: the pads' pressure holds a tilting moment up to this times the normal force
  double grip_max = std::numeric_limits<double>::infinity();  // N, the gripper's force limit
  bool has_pads = false;  // false: no pads found (a welded or tool-mounted grasp); the grasp puts no limit
};

/// The contact model of an arm's gripper: its pads are the colliding geoms (contype or conaffinity bit 0) of
/// the end-effector body and the bodies below it, one pad per body. Two pads are expected: one on the hand
/// and one on a finger (a palm gripper), or one on each of two fingers. A pad's face is the points its geoms
/// press with (a box's face corners, a sphere's centre, a capsule's ends); it holds a tilting moment up to
/// the normal force times its centre's distance to the nearest tipping edge (half_side). The torsion radius
/// is, for one box, 2/3 of its smaller half-side (a uniformly pressed disc's torsional friction), for several
/// geoms their points' mean distance from the centre. grip_max is the gripper joint's force limit.
GraspContact graspContact(const model::RobotModel& robot);

/// Settings of the optimiser.
struct InternalForceSettings {
  double friction = 0.5;   // mu the controller believes
  double margin = 0.7;     // eta: the largest friction use allowed
  double grip_min = 5.0;   // N: the least grip force of any gripper
  double weight = 1e-3;    // lambda, 1/N: what a newton (N m) of internal force costs against one of squeeze
  double smoothing = 0.05;  // N: the kinks of the maxima and norms are rounded by this much
  int max_iterations = 20;
  double tolerance = 1e-9;  // N: stop when the Newton decrement says the objective is this close
};

/// One cycle's problem: per grasp its pad load map and contact.
struct InternalForceProblem {
  int grasps = 0;
  int unknowns = 0;  // members + internal moments
  std::array<model::Vector6, grasp::kMaxGrasps> a;  // pad load with y = 0
  std::array<PadLoadMap, grasp::kMaxGrasps> B;       // its change per internal force
  std::array<Eigen::Vector3d, grasp::kMaxGrasps> n_W;  // closing axes, world
  std::array<GraspContact, grasp::kMaxGrasps> contact;
};

/// The optimiser's answer.
struct InternalForceSolution {
  InternalVector y;  // tensions then internal moments; also the warm start of the next solve
  std::array<double, grasp::kMaxGrasps> grip{};          // N, per grasp
  std::array<double, grasp::kMaxGrasps> friction_use{};  // predicted, per grasp
  int iterations = 0;
  bool feasible = true;  // false: some grasp needs more than its grip_max (then held at grip_max)
  bool converged = true;
};

/// Solves the problem from the warm start in `solution.y` (zero when its size does not match). Never returns
/// non-finite numbers: on non-finite input the solution is y = 0, every grip at grip_min, converged false.
void solveInternalForces(const InternalForceSettings& settings, const InternalForceProblem& problem,
                         InternalForceSolution& solution);

/// The least grip force grasp i needs at internal forces y (unclamped, unsmoothed) and the friction use it
/// would have at grip g: for tests and reports.
double neededGrip(const InternalForceSettings& settings, const InternalForceProblem& problem, int i,
                  const InternalVector& y);
double frictionUse(const InternalForceSettings& settings, const InternalForceProblem& problem, int i,
                   const InternalVector& y, double grip);

/// The same for a grasp of contact c with closing axis n_W (world) holding the wrench w = [f; m] (world,
/// about the grasp point): a measured one, for the slip reflex.
double neededGrip(const InternalForceSettings& settings, const GraspContact& c, const Eigen::Vector3d& n_W,
                  const model::Vector6& w);
double frictionUse(const InternalForceSettings& settings, const GraspContact& c, const Eigen::Vector3d& n_W,
                   const model::Vector6& w, double grip);

/// The problem of a grasp matrix G (at this cycle's grasp points) carrying the object wrench F_O about its
/// reference point: each grasp's wrench as a + B y, with the contacts and the closing axes n_W (world) of its
/// grasps (G.graspCount() of each). f and m are scratch. Allocates nothing; instantiated for N = 2 and kBounded.
template <int N>
void internalForceProblem(const grasp::GraspMatrix<N>& G, const model::Vector6& F_O, const GraspContact* contacts,
                          const Eigen::Vector3d* n_W, InternalForceProblem& problem,
                          typename grasp::GraspTypes<N>::Stacked& f, typename grasp::GraspTypes<N>::Stacked& m);

}  // namespace coopmanip::control
