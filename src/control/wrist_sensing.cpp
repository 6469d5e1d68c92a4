#include "coopmanip/control/wrist_sensing.hpp"

namespace coopmanip::control {

namespace {

// MuJoCo stores xmat row-major.
Eigen::Matrix3d rotation(const mjtNum* xmat) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
}
Eigen::Vector3d vec3(const mjtNum* p) { return Eigen::Map<const Eigen::Vector3d>(p); }

}  // namespace

model::Vector6 sensedGraspWrench(const model::RobotModel& robot, const model::RobotData& data,
                                 const WristReading& reading, const Eigen::Vector3d& g_W,
                                 const HandMotion& motion, const Eigen::Vector3d& p_WG) {
  const mjModel* m = robot.mj();
  const mjData* d = data.mj.get();
  const Eigen::Matrix3d& R_WB = robot.X_WB().linear();
  const int site = robot.wristSite();
  const Eigen::Matrix3d R_WS = R_WB * rotation(d->site_xmat + 9 * site);
  const Eigen::Vector3d p_WS = robot.X_WB() * vec3(d->site_xpos + 3 * site);
  Eigen::Vector3d f = R_WS * reading.force;
  Eigen::Vector3d n = R_WS * reading.torque;  // about p_WS
  const Eigen::Vector3d a = motion.acceleration.head<3>(), alpha = motion.acceleration.tail<3>();
  const Eigen::Vector3d& w = motion.w;
  for (const int b : robot.handBodies()) {
    const double mass = m->body_mass[b];
    const Eigen::Vector3d c = robot.X_WB() * vec3(d->xipos + 3 * b);
    const Eigen::Vector3d r = c - motion.p_W;
    const Eigen::Vector3d a_b = a + alpha.cross(r) + w.cross(w.cross(r));
    const Eigen::Vector3d load =
        mass * (g_W - a_b);  // what the body's weight and motion leave for the object
    const Eigen::Matrix3d R_WI = R_WB * rotation(d->ximat + 9 * b);
    const Eigen::Matrix3d I = R_WI * vec3(m->body_inertia + 3 * b).asDiagonal() * R_WI.transpose();
    f += load;
    n += (c - p_WS).cross(load) - I * alpha - w.cross(I * w);
  }
  model::Vector6 wrench;
  wrench << f, n + (p_WS - p_WG).cross(f);
  return wrench;
}

}  // namespace coopmanip::control
