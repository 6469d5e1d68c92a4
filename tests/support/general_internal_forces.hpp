#pragma once

// The optimal internal force problem (theory.md, "Optimal internal forces") handed to a general solver,
// NLopt's SLSQP, in its plain constrained form: unknowns x = [y; g], minimise sum_i g_i + lambda/2 |y|^2
// subject to every grasp's cone, tilt and pressed pads as inequality constraints, g_min <= g_i <= g_max. The
// baseline the dedicated solver is measured against (BM_InternalForcesGeneral) and checked by (its optimum is
// as good).

#include "coopmanip/control/internal_forces.hpp"

namespace coopmanip::test {

struct GeneralSolution {
  control::InternalVector y;
  std::array<double, grasp::kMaxGrasps> grip{};
  double objective = 0.0;  // sum g + lambda/2 |y|^2 at the answer (exact, not smoothed)
  int evaluations = 0;     // objective evaluations NLopt made
  int status = 0;          // NLopt's result code (> 0: success)
};

/// Solves from the warm start `start` (y, then g; its size must be unknowns + grasps, or empty for y = 0 and
/// every g at g_min).
GeneralSolution solveInternalForcesGeneral(const control::InternalForceSettings& settings,
                                           const control::InternalForceProblem& problem,
                                           const Eigen::VectorXd& start = Eigen::VectorXd());

/// The exact objective of the dedicated solver's answer: sum_i max(its grip, the least grip y needs) +
/// lambda/2 |y|^2 (its grips are smoothed, never below the need).
double exactObjective(const control::InternalForceSettings& settings,
                      const control::InternalForceProblem& problem,
                      const control::InternalForceSolution& solution);

}  // namespace coopmanip::test
