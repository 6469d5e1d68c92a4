#pragma once

// A grasp-analysis problem read from YAML (the schema is in README.md, "coopmanip grasp"):
//
//   reference: [0, 0, 0]                      # optional; default: centroid of the grasp points
//   grasps:                                   # at least two
//     - {name: alice, position: [x, y, z], z_axis: [0, 0, 1], arm_dof: 7}   # name, z_axis, arm_dof optional
//   members: [[1, 2], [1, 3], [2, 3]]         # optional, 1-based
//   resultant: {force: [0, 0, 100], moment: [0, 0, 0]}                     # optional; default zero
//   internal: {tensions: [-5, -5, -5], moments: [...]}                      # optional; default zero

#include <Eigen/Core>
#include <string>
#include <vector>

#include "coopmanip/grasp/grasp_layout.hpp"

namespace coopmanip::io {

struct GraspProblem {
  std::string source;                           // file name, for messages
  std::vector<std::string> names;               // one per grasp ("grasp1", ... when not given)
  grasp::GraspLayout<grasp::kDynamic> layout;   // points; O, z axes and members (0-based) when given
  std::vector<int> arm_dof;                     // one per grasp, or empty
  Eigen::Matrix<double, 6, 1> resultant = Eigen::Matrix<double, 6, 1>::Zero();  // [F_r (N); M_r (N m)] about O
  Eigen::VectorXd tensions;                     // one per member (N), + is tension
  Eigen::VectorXd internal_moments;             // 5 for N = 2, 3N for N >= 3 (N m)
};

/// Parses YAML text; source names it in messages. Throws InputError naming the field and what was expected.
GraspProblem parseGraspProblem(const std::string& yaml_text, const std::string& source);

/// Reads and parses a file. Throws InputError (also when the file cannot be read).
GraspProblem loadGraspProblem(const std::string& path);

}  // namespace coopmanip::io
