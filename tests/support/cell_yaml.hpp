#pragma once

// Scenario text for tests: the source tree's files, and the reference cell's arms for scenario files that a
// test writes anywhere.

#include <string>

namespace coopmanip::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(COOPMANIP_SOURCE_DIR) + "/" + relative;
}

/// The `arms:` block of a scenario file: two PUMAs of the reference cell, models by absolute path, so a
/// test's scenario file may stand anywhere.
inline std::string twoPumaArms() {
  const std::string puma = sourcePath("models/puma560_gripper.xml");
  return "arms:\n"
         "  - {name: robot1, model: " +
         puma +
         ", base: {position: [0.15, -0.6, 0]},\n"
         "     initial_q_deg: [90, -22.5, 212, 90, 100, 180]}\n"
         "  - {name: robot2, model: " +
         puma +
         ", base: {position: [0.15, 0.6, 0]},\n"
         "     initial_q_deg: [90, 202.5, -28, -90, 97, 180]}\n";
}

}  // namespace coopmanip::test
