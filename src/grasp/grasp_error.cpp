#include "coopmanip/grasp/grasp_error.hpp"

#include <algorithm>

namespace coopmanip::grasp {

namespace {
std::vector<int> sortedUnique(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}
}  // namespace

GraspError::GraspError(const std::string& message, std::vector<int> grasps)
    : std::invalid_argument(message), grasps_(sortedUnique(std::move(grasps))) {}

std::string listGrasps(const std::vector<int>& grasps_1based) {
  std::string out;
  for (std::size_t i = 0; i < grasps_1based.size(); ++i) {
    if (i > 0) out += (i + 1 == grasps_1based.size()) ? " and " : ", ";
    out += std::to_string(grasps_1based[i]);
  }
  return out;
}

}  // namespace coopmanip::grasp
