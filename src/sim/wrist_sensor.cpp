// The wrist force/torque sensors, as a real one reads them: MuJoCo 2.2.2's reading of a hand with an active
// weld put right (docs/models.md).

#include "sim/world_internal.hpp"

namespace coopmanip::sim {

bool wristReading(const WorldModel& model, const WorldData& data, int arm, control::WristReading& reading) {
  const ArmIndex& a = model.arms[arm];
  if (a.wrist_force < 0) return false;
  const mjData* d = data.mj.get();
  const mjtNum* f = d->sensordata + a.wrist_force;
  const mjtNum* t = d->sensordata + a.wrist_torque;
  reading.force = Eigen::Vector3d(f[0], f[1], f[2]);
  reading.torque = Eigen::Vector3d(t[0], t[1], t[2]);
  // MuJoCo 2.2.2's force and torque sensors take an active weld's rotational rows' raw forces for a torque on
  // its first body (world axes) instead of the torque those rows apply (measured: docs/models.md). What a
  // real sensor reads, for a weld on this hand: that torque put right.
  const bool weld_rows = a.weld >= 0 && (model.grasp == GraspType::kWeld || data.stick_model);
  if (weld_rows) {
    const WeldRows& rows = graspSums(model, data).welds[arm];
    if (rows.raw_rotational.squaredNorm() > 0.0) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WS(d->site_xmat + 9 * a.wrist_site);
      reading.torque += R_WS.transpose() * (rows.raw_rotational + R_WO * rows.rotational_moment);
    }
  }
  return true;
}

}  // namespace coopmanip::sim
