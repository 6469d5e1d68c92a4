// The stick: static friction's memory for the friction grasp (world.hpp, StickConfig). After each step a
// sticking grasp lets go when its weld's load, with its contacts' friction, leaves what the pads can carry;
// a grasp whose contacts stick engages its weld where the hand is.

#include "sim/world_internal.hpp"

namespace coopmanip::sim::detail {

StickLoad stickLoad(const ContactSum& c, const Eigen::Vector3d& f_weld, const Eigen::Vector3d& m_weld,
                    const Eigen::Vector3d& z_W, double half_side) {
  StickLoad load;
  const double face = c.face_push.norm();
  // Without palm contacts the weld's whole force counts as friction.
  const Eigen::Vector3d n = face > 1e-9 ? Eigen::Vector3d(c.face_push / face) : z_W;
  const double push = face > 1e-9 ? f_weld.dot(n) : 0.0;
  const double capacity = c.capacity + c.face_mu * push;
  const double normal = c.normal + push;
  const auto ratio = [](double demand, double limit) {
    return limit > 1e-12 ? demand / limit : demand > 1e-12 ? 1e9 : 0.0;
  };
  load.use = ratio((c.tangential + f_weld - push * n).norm(), capacity);
  const Eigen::Vector3d moment = c.m_W + m_weld;
  load.twist_use = ratio(std::abs(moment.dot(n)), c.torsion_capacity * (c.normal > 0 ? normal / c.normal : 0));
  // The tilt: what the pads' pressure carries by shifting toward their nearest edge, as the controller's pad
  // model counts it (without a pad model: toward the farthest contact).
  load.tilt_use = ratio((moment - moment.dot(n) * n).norm(), normal * (half_side > 0.0 ? half_side : c.reach));
  load.face_normal = face + push;
  return load;
}

// After a step: releases each sticking grasp whose weld, with its contacts' friction, asks for more than the
// contacts can give; engages each grasp whose contacts stick, at the pose it has now. The forces are those
// of the step's forward pass, the poses its kinematics (before the integration).
void updateSticking(const WorldModel& model, WorldData& data) {
  mjModel* m = data.stick_model.get();
  const mjData* d = data.mj.get();
  const StickConfig& cfg = model.stick;
  const GraspSums& sums = graspSums(model, data);
  const double dt = m->opt.timestep;
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const ArmIndex& arm = model.arms[i];
    const ContactSum& c = sums.contacts[i];
    const Eigen::Vector3d p_OG = graspPointOnObject(model, d, static_cast<int>(i));
    const double speed = (p_OG - data.p_OG_last[i]).norm() / dt;
    data.p_OG_last[i] = p_OG;
    if (data.sticking[i]) {
      // Static friction holds while the contacts still press (half the engaging pressure: a margin against
      // chatter), the palm is pressed, the friction and the twist are inside the limit surface of the pressure
      // left (its ellipsoidal approximation) and the tilt within what shifting the pressure to the farthest
      // contact could carry.
      Eigen::Vector3d f_weld, m_weld;
      weldWrench(model, d, sums.welds[i], sums.p_WG[i], f_weld, m_weld);
      const StickLoad load = stickLoad(c, f_weld, m_weld, sums.z_W[i], arm.pad_half_side);
      const bool holds = c.normal >= 0.5 * cfg.min_normal && load.face_normal >= 0.0 &&
                         load.use * load.use + load.twist_use * load.twist_use <= 1.0 && load.tilt_use <= 1.0;
      if (!holds) {
        m->eq_active[arm.weld] = 0;
        data.sticking[i] = false;
        ++data.stick_releases;
      }
    } else if (c.normal >= cfg.min_normal && c.tangential.norm() < cfg.engage_use * c.capacity &&
               speed < cfg.engage_speed) {
      holdRelativePose(m, d, arm.weld);  // stick where the hand is now
      m->eq_active[arm.weld] = 1;
      data.sticking[i] = true;
      ++data.stick_engagements;
    }
  }
}

}  // namespace coopmanip::sim::detail
