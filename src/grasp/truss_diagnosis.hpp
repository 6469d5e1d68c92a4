#pragma once

// Error paths of the grasp analysis: finding which grasps make a layout or a member list degenerate, and saying
// so. Nothing here runs unless a check has already failed (or at construction), so it may allocate freely.

#include <Eigen/Core>
#include <vector>

namespace coopmanip::grasp::detail {

/// Throws GraspError if any two grasp points (columns, world) coincide within kDegeneracyTolerance of the
/// layout's size. O(N^2): construction only.
void checkDistinct(const Eigen::Matrix3Xd& p_W);

/// Throws "grasps i and j coincide" (0-based in, 1-based out).
[[noreturn]] void throwCoincident(int i, int j);

/// Throws "grasps ... are collinear" (0-based in).
[[noreturn]] void throwCollinear(std::vector<int> grasps);

/// Throws for grasp j whose braces (members to grasps a, b, c) are degenerate: a collinear triple if there is
/// one among them, else the four grasps are coplanar.
[[noreturn]] void throwBadBraces(const Eigen::Matrix3Xd& p_W, int j, const std::vector<int>& braced_by);

/// Throws for a member list whose E has dependent columns: finds the self-stressed members from the smallest
/// singular vector of E and names their grasps (collinear, coplanar, or a flexible linkage).
[[noreturn]] void throwFlexibleTruss(const Eigen::Matrix3Xd& p_W, const Eigen::Matrix2Xi& members);

}  // namespace coopmanip::grasp::detail
