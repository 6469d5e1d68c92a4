#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace coopmanip::grasp {

/// Raised for a grasp layout the virtual linkage cannot describe (coincident, collinear or coplanar grasps, a
/// flexible or ill-formed member list, a z axis along the grasp line, non-finite numbers) and for inputs of the
/// wrong size; what() says what is wrong and grasps() lists the grasps at fault, 1-based.
class GraspError : public std::invalid_argument {
 public:
  explicit GraspError(const std::string& message, std::vector<int> grasps = {});

  /// Grasps at fault, 1-based, ascending; empty when the error is not about particular grasps.
  const std::vector<int>& grasps() const noexcept { return grasps_; }

 private:
  std::vector<int> grasps_;
};

/// "1, 2 and 3": 1-based grasp numbers joined for a message.
std::string listGrasps(const std::vector<int>& grasps_1based);

}  // namespace coopmanip::grasp
