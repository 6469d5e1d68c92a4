#include "coopmanip/grasp/mobility.hpp"

#include <string>

#include "coopmanip/grasp/grasp_error.hpp"

namespace coopmanip::grasp {

Mobility mobility(const std::vector<int>& arm_dof) {
  const int n = static_cast<int>(arm_dof.size());
  if (n < 2) throw GraspError("the mobility count needs at least 2 arms, got " + std::to_string(n));
  Mobility m;
  m.internal = 6 * n - 6;
  for (int i = 0; i < n; ++i) {
    if (arm_dof[i] < 6)
      throw GraspError("arm " + std::to_string(i + 1) + " has " + std::to_string(arm_dof[i]) +
                           " DOF; a rigid grasp needs an arm of at least 6",
                       {i + 1});
    m.total += arm_dof[i];
    m.per_arm.push_back(arm_dof[i] - 6);
    m.redundant += arm_dof[i] - 6;
  }
  return m;
}

}  // namespace coopmanip::grasp
