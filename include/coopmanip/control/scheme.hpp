#pragma once

// Which control scheme carries the object in the cooperative phase (docs/theory.md, "Control schemes"), and
// how the schemes that distribute an object wrench split it between the grasps.
//
//   augmented_object  the centralized augmented object (Khatib 1995) with the virtual linkage's internal
//                     forces (Williams & Khatib 1993): the default
//   decentralized     each arm its own operational-space controller on its grasp frame's share of the
//                     object path, an equal share of the object's weight fed forward; no object model
//   leader_follower   the first arm so; every other arm a Cartesian impedance holding its grasp frame where
//                     it was relative to the leader's at the start (both measured by the arms' encoders)
//   object_impedance  a 6-D impedance between the desired and the estimated object pose (estimated from the
//                     grasp frames), its wrench distributed to the grasps, the squeeze from virtual springs
//                     between each grasp and the grasps' centroid (Wimböck, Ott et al.)

#include <string_view>

namespace coopmanip::control {

enum class Scheme { kAugmentedObject, kDecentralized, kLeaderFollower, kObjectImpedance };
inline constexpr Scheme kSchemes[] = {Scheme::kAugmentedObject, Scheme::kDecentralized, Scheme::kLeaderFollower,
                                      Scheme::kObjectImpedance};

/// How an object wrench W is split between the grasps (the schemes that distribute one).
enum class LoadDistribution {
  kVirtualLinkage,  // G^-1 [W; t; tau]: no internal force but the ones asked
  kPseudoInverse,   // the minimum-norm G^+ W (about the object COM), then the asked internal forces on top
};
inline constexpr LoadDistribution kLoadDistributions[] = {LoadDistribution::kVirtualLinkage,
                                                          LoadDistribution::kPseudoInverse};

/// "augmented_object", "decentralized", "leader_follower", "object_impedance"; parse returns false for
/// anything else.
std::string_view schemeName(Scheme scheme);
bool parseScheme(std::string_view name, Scheme& scheme);

/// "virtual_linkage", "pseudo_inverse"; parse returns false for anything else.
std::string_view loadDistributionName(LoadDistribution distribution);
bool parseLoadDistribution(std::string_view name, LoadDistribution& distribution);

/// Whether a scheme splits an object wrench between the grasps (so a load distribution applies to it).
constexpr bool distributesWrench(Scheme scheme) {
  return scheme == Scheme::kAugmentedObject || scheme == Scheme::kObjectImpedance;
}

/// A Cartesian impedance: a spring and a damper on position and on orientation.
struct Impedance {
  double stiffness = 1000.0;            // N/m
  double damping = 100.0;               // N s/m
  double rotational_stiffness = 50.0;   // N m/rad
  double rotational_damping = 5.0;      // N m s/rad
};

}  // namespace coopmanip::control
