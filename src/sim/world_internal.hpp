#pragma once

// What the world's files share (src/sim/world_*.cpp, grasp_sums.cpp, stick.cpp, wrist_sensor.cpp): small
// MuJoCo helpers and the stages step() runs.

#include <mujoco/mujoco.h>

#include "coopmanip/sim/world.hpp"

namespace coopmanip::sim::detail {

inline Eigen::Map<const Eigen::Vector3d> vec3(const mjtNum* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

/// True when `body` is `root` or below it.
bool inSubtree(const mjModel* m, int body, int root);

/// Sets weld `eq` of m to hold its two bodies as they are in d.
void holdRelativePose(mjModel* m, const mjData* d, int eq);

/// Arm `arm`'s grasp point in the object's axes (m).
Eigen::Vector3d graspPointOnObject(const WorldModel& model, const mjData* d, int arm);

/// The geoms whose sliding friction the friction settings change: every arm's pads and the object's.
std::vector<int> frictionGeoms(const WorldModel& world, const mjModel* m);

/// The world departs from the scenario: config.errors applied to m, after every override (world_errors.cpp).
void applyModelErrors(const WorldConfig& config, const WorldModel& world, mjModel* m);

/// A sticking weld's load on its grasp, as static friction. Its force splits into a push along the palm's
/// contact normal (carried as more, or less, palm pressure) and the rest, which adds to the contacts' friction.
/// The grasp's whole moment splits into a twist about that normal, which friction carries, and a tilt, which
/// the pads' pressure carries by shifting toward an edge.
struct StickLoad {
  double use = 0.0;                // |friction| / what the pressure (with the weld's push) allows
  double twist_use = 0.0;          // |twist| / the pads' torsional friction
  double tilt_use = 0.0;           // |tilt| / (pressure * the pads' tilt lever)
  double face_normal = 0.0;        // N: the palm's pressure with the weld's push (negative: it would pull)
};

StickLoad stickLoad(const ContactSum& c, const Eigen::Vector3d& f_weld, const Eigen::Vector3d& m_weld,
                    const Eigen::Vector3d& z_W, double half_side);

/// What a weld's rows apply to the object: a force (world) and a moment about p_WG (world).
void weldWrench(const WorldModel& model, const mjData* d, const WeldRows& rows, const Eigen::Vector3d& p_WG,
                Eigen::Vector3d& f_W, Eigen::Vector3d& m_W);

/// After a step: the stick's releases and engagements (stick.cpp).
void updateSticking(const WorldModel& model, WorldData& data);

/// The name of MuJoCo warning k (mjtWarning).
const char* warningText(int k);

}  // namespace coopmanip::sim::detail
