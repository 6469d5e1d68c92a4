#pragma once

// Scenario text for tests: the source tree's files, and the reference cell's arms for scenario files that a
// test writes anywhere.

#include <fstream>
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

/// The reference scene with its cell built from its task: the box's grasps declared on its two side faces
/// (at the homework's grasp points, as offsets from the faces' centres) and no joint angles, which coopmanip
/// then solves. Models by absolute path.
inline std::string referenceBoxFromGrasps() {
  std::ifstream in(sourcePath("scenarios/two_puma_box.yaml"));
  std::string text, line;
  while (std::getline(in, line)) {
    if (line.find("initial_q_deg:") != std::string::npos) continue;
    const auto models = line.find("../models/");
    if (models != std::string::npos) line.replace(models, 10, sourcePath("models/"));
    text += line + "\n";
    if (line.rfind("  position: [0, 0.005, 0.405]", 0) == 0)
      text +=
          "  grasps:\n"
          "    robot1: {face: -y, offset: [0, 0.0124, -0.0044]}\n"
          "    robot2: {face: +y, offset: [0, -0.012, -0.0014]}\n";
  }
  return text;
}

}  // namespace coopmanip::test
