// Stepping the world: torques in, one mj_step, MuJoCo's warnings out (it resets its state silently after a
// bad number: this is how the safety monitor learns of it), and what the joint and object sensors read.

#include "sim/world_internal.hpp"

namespace coopmanip::sim {

const char* detail::warningText(int k) {
  switch (k) {
    case mjWARN_BADQACC:
      return "MuJoCo: bad number in qacc, the simulator reset its state";
    case mjWARN_BADQVEL:
      return "MuJoCo: bad number in qvel, the simulator reset its state";
    case mjWARN_BADQPOS:
      return "MuJoCo: bad number in qpos, the simulator reset its state";
    case mjWARN_BADCTRL:
      return "MuJoCo: bad number in ctrl";
    case mjWARN_CONTACTFULL:
      return "MuJoCo: contact buffer full";
    case mjWARN_CNSTRFULL:
      return "MuJoCo: constraint buffer full";
    case mjWARN_INERTIA:
      return "MuJoCo: bad inertia";
    default:
      return "MuJoCo: warning";
  }
}

void pushObject(WorldData& data, const Eigen::Vector3d& force, double until) {
  const double norm = force.norm();
  data.hand_push = norm > kMaxHandPush ? force * (kMaxHandPush / norm) : force;
  data.hand_push_until = norm > 0.0 ? until : -1.0;
}

void setTorques(const WorldModel& model, WorldData& data, int arm, const model::ArmVector& tau) {
  const ArmIndex& a = model.arms[arm];
  for (std::size_t j = 0; j < a.dof.size(); ++j) data.mj->qfrc_applied[a.dof[j]] = tau[static_cast<int>(j)];
}

std::string_view step(const WorldModel& model, WorldData& data) {
  mjData* d = data.mj.get();
  const Push& push = model.push;
  data.push_force.setZero();
  if (push.duration > 0.0 && d->time >= push.at - 1e-12 && d->time < push.at + push.duration - 1e-12)
    data.push_force += push.force;
  if (d->time < data.hand_push_until - 1e-12) data.push_force += data.hand_push;
  for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * model.object_body + k] = data.push_force[k];
  mj_step(data.stick_model ? data.stick_model.get() : model.mj.get(), d);
  ++data.steps;
  if (data.stick_model) detail::updateSticking(model, data);
  std::string_view warning;
  for (int k = 0; k < mjNWARNING; ++k) {
    if (d->warning[k].number == data.warnings_seen[k]) continue;
    data.warnings_seen[k] = d->warning[k].number;
    warning = detail::warningText(k);
  }
  return warning;
}

void armState(const WorldModel& model, const WorldData& data, int arm, control::ArmState& state) {
  const ArmIndex& a = model.arms[arm];
  const int n = static_cast<int>(a.qpos.size());
  state.q.resize(n);
  state.qd.resize(n);
  for (int j = 0; j < n; ++j) {
    state.q[j] = data.mj->qpos[a.qpos[j]];
    state.qd[j] = data.mj->qvel[a.dof[j]];
  }
}

void objectState(const WorldModel& model, const WorldData& data, model::ObjectState& state) {
  const mjtNum* qpos = data.mj->qpos + model.object_qpos;
  const mjtNum* qvel = data.mj->qvel + model.object_dof;
  state.p_WC = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  state.q_WO = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]);
  state.v_WC = Eigen::Vector3d(qvel[0], qvel[1], qvel[2]);
  const Eigen::Quaterniond q = state.q_WO.norm() > 0 ? state.q_WO.normalized() : state.q_WO;
  state.w_WO = q * Eigen::Vector3d(qvel[3], qvel[4], qvel[5]);  // free joint: angular velocity in body axes
}

}  // namespace coopmanip::sim
