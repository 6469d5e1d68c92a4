#pragma once

// The virtual linkage analysis of a grasp problem, and its two renderings: a text report a student checks
// their hand calculation against, and one JSON object for programs.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/grasp/mobility.hpp"
#include "io/grasp_problem.hpp"

namespace coopmanip::io {

struct GraspAnalysis {
  GraspProblem problem;
  grasp::GraspMatrix<grasp::kDynamic> grasp;
  Eigen::VectorXd f_W, m_W;                      // grasp forces (N) and moments (N m), world, stacked per grasp
  Eigen::Matrix<double, 6, 1> resultant_back;    // W [f; m], recomputed
  Eigen::VectorXd tensions_back, moments_back;   // Ebar f and Itilde m, recomputed
  std::optional<grasp::Mobility> mobility;       // when arm DOFs were given
};

/// Solves the problem: builds G, the grasp wrenches, and decomposes them back. Throws grasp::GraspError for a
/// degenerate layout.
GraspAnalysis analyse(const GraspProblem& problem);

/// The human report: G's blocks with dimensions and numbers, the symbolic forms, the wrenches, the mobility.
std::string textReport(const GraspAnalysis& analysis);

/// One JSON object: n, members, W, E, Ebar, Itilde, G, wrenches, resultant, internal, mobility (when known).
nlohmann::json jsonReport(const GraspAnalysis& analysis);

}  // namespace coopmanip::io
