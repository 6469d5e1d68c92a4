#include "coopmanip/sim/closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace coopmanip::sim {

namespace {

// A number as a person writes it: 0.068, 21.3.
std::string text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}


control::ControllerModel<kN> controllerModel(const LoopConfig& config, const WorldModel& world) {
  const int n = static_cast<int>(world.arms.size());
  if (n < 2 || n > kMaxArms)
    throw SimError("the closed loop runs 2 to " + std::to_string(kMaxArms) + " arms, the cell has " +
                   std::to_string(n));
  control::ControllerModel<kN> c;
  const mjModel* m = world.mj.get();
  const Eigen::Vector3d g_W(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  for (int i = 0; i < n; ++i) {
    const CellArm& arm = config.world.arms[i];
    c.arms.emplace_back(arm.model_file, world.arms[i].base_W, g_W, arm.names, arm.torque_limits);
    c.arm_names.push_back(arm.name);
    const model::RobotModel& robot = c.arms.back();
    const bool given = i < static_cast<int>(config.postures.size()) && config.postures[i].size() != 0;
    c.postures.push_back(given ? config.postures[i] : model::ArmVector(arm.q0.head(robot.armDof())));
  }
  c.object = config.object;
  c.object.mass = world.believed_object_mass;  // what the scenario says, not the simulated (model errors)
  c.gains = config.gains;
  c.gains.period = 1.0 / config.control_rate;
  c.gains.torque_limit = config.safety.torque_limit;
  for (std::size_t i = 0; i < config.world.arms.size(); ++i) {
    const CellArm& arm = config.world.arms[i];
    const bool own = !std::isnan(arm.gripper_force);
    c.gripper_forces.push_back(own ? arm.gripper_force : config.gains.gripper_force);
    c.settle_speeds.push_back(std::isnan(arm.settle_speed) ? config.gains.stabilise_speed : arm.settle_speed);
    const int g = c.arms[i].gripperDof();
    if (g >= 0 && world.grasp == GraspType::kFriction && c.gripper_forces[i] > c.arms[i].torqueLimits()[g])
      throw SimError((own ? "arms." + arm.name + ".gripper_force" : std::string("gripper.force")) +
                     ": expected at most " + arm.name + "'s gripper force limit " + text(c.arms[i].torqueLimits()[g]) +
                     " N, got " + text(c.gripper_forces[i]));
  }
  if (world.grasp == GraspType::kWeld) {  // the welds hold: nothing to squeeze, nothing to slip
    c.gains.gripper_force = 0.0;
    c.gripper_forces.assign(c.gripper_forces.size(), 0.0);
    c.gains.slip_reflex = false;
  }
  // The friction coefficient the controller believes: the scenario's.
  if (config.world.friction) c.gains.optimiser.friction = *config.world.friction;
  c.g_W = g_W;
  c.members = config.members;
  c.task = config.task;
  return c;
}

// Each arm's drop rule: its own opening, else the fraction of its gripper's range, else the cell's opening;
// each within its gripper's range. A welded object cannot drop: the free fingers must not be taken for a drop.
void resolveDropRules(const LoopConfig& config, const WorldModel& world,
                      const control::ControllerModel<kN>& controller, control::SafetyConfig& safety) {
  safety.drop_gripper_qs.clear();
  for (std::size_t i = 0; i < controller.arms.size(); ++i) {
    const model::RobotModel& robot = controller.arms[i];
    const int g = robot.gripperDof();
    if (g < 0 || world.grasp == GraspType::kWeld) {
      safety.drop_gripper_qs.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    const double lo = robot.lowerLimits()[g], hi = robot.upperLimits()[g];
    const double own = config.world.arms[i].drop_gripper_q;
    const bool fraction = !std::isnan(config.safety.drop_gripper_fraction);
    const double q = !std::isnan(own) ? own : fraction ? lo + config.safety.drop_gripper_fraction * (hi - lo)
                                                       : config.safety.drop_gripper_q;
    if (q < lo || q > hi) {
      const std::string field =
          !std::isnan(own) ? "arms." + config.world.arms[i].name + ".drop_gripper_q" : "safety.drop_gripper_q";
      throw SimError(field + ": expected an opening within " + controller.arm_names[i] + "'s gripper range [" +
                     text(lo) + ", " + text(hi) + "], got " + text(q));
    }
    safety.drop_gripper_qs.push_back(q);
  }
}

}  // namespace

LoopModel::LoopModel(const LoopConfig& config)
    : world(config.world),
      controller(controllerModel(config, world)),
      safety(config.safety),
      sensor_noise(config.sensor_noise) {
  resolveDropRules(config, world, controller, safety);
  // A pick and place feels its load with the wrists and closes on the object with a gripper.
  if (config.task.type == control::TaskType::kPickAndPlace)
    for (std::size_t i = 0; i < world.arms.size(); ++i) {
      if (world.arms[i].wrist_force < 0 || world.arms[i].gripper < 0)
        throw SimError("task.type: pick_and_place needs a wrist force/torque sensor and a gripper on every arm; " +
                       controller.arm_names[i] + " lacks " + (world.arms[i].gripper < 0 ? "a gripper" : "wrist sensors"));
      if (config.task.X_CG.size() != world.arms.size())
        throw SimError("task.type: pick_and_place needs every arm's grasp frame on the object");
    }
  // The stick lets go of a tilt where the controller's pad model says the pads cannot carry it.
  for (std::size_t i = 0; i < world.arms.size(); ++i)
    world.arms[i].pad_half_side = control::graspContact(controller.arms[i]).half_side;
  const double dt = world.mj->opt.timestep;
  const double ratio = 1.0 / (config.control_rate * dt);
  steps_per_cycle = static_cast<int>(std::lround(ratio));
  if (steps_per_cycle < 1 || std::abs(ratio - steps_per_cycle) > 1e-6)
    throw SimError("control rate " + std::to_string(config.control_rate) + " Hz must divide the sim rate " +
                   std::to_string(1.0 / dt) + " Hz");
  control_period = steps_per_cycle * dt;
}

LoopData::LoopData(const LoopModel& model)
    : world(model.world),
      controller(model.controller),
      safety(model.safety),
      wrenches(model.world.arms.size()),
      sensing(control::initialLayout(model.controller)),
      noise(model.sensor_noise.seed) {
  setpoint.internal_moments.setZero(sensing.internalMomentCount());  // no internal moments until asked
  events.reserve(8);
}

void reset(const LoopModel& model, LoopData& data) {
  reset(model.world, data.world);
  data.controller = control::ControllerData<kN>(model.controller);
  data.safety = control::SafetyMonitor(model.safety);
  data.events.clear();
  data.pending_warning = {};
  data.noise.seed(model.sensor_noise.seed);
}

void sense(const LoopModel& model, LoopData& data) {
  const WorldModel& world = model.world;
  control::Measurement<kN>& in = data.measurement;
  in.t = data.world.mj->time;
  for (int i = 0; i < static_cast<int>(world.arms.size()); ++i) armState(world, data.world, i, in.arms[i]);

  objectState(world, data.world, in.object);
  const int n = static_cast<int>(world.arms.size());
  in.wrist_sensed = true;
  for (int i = 0; i < n; ++i)
    in.wrist_sensed = wristReading(world, data.world, i, in.wrist[i]) && in.wrist_sensed;
  const SensorNoise& noise = model.sensor_noise;
  if (in.wrist_sensed && (noise.force > 0.0 || noise.torque > 0.0)) {
    std::normal_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        in.wrist[i].force[k] += noise.force * unit(data.noise);
        in.wrist[i].torque[k] += noise.torque * unit(data.noise);
      }
  }
  if (data.measurement_hook) data.measurement_hook(in);
}

const control::SafetyEvent* cycle(const LoopModel& model, LoopData& data) {
  sense(model, data);
  const control::Measurement<kN>& in = data.measurement;
  control::ControlOutput<kN>& out = data.output;
  control::step(model.controller, data.controller, in, data.setpoint, out);
  const control::SafetyEvent* event = nullptr;
  if (auto tripped = data.safety.check(model.controller, in, out, data.pending_warning)) {
    control::latchSafe(model.controller, data.controller, in, out);
    data.events.push_back(std::move(*tripped));
    event = &data.events.back();
  }
  data.pending_warning = {};
  actuate(model, data);
  return event;
}

void actuate(const LoopModel& model, LoopData& data) {
  const WorldModel& world = model.world;
  const control::Measurement<kN>& in = data.measurement;
  const control::ControlOutput<kN>& out = data.output;
  const int n = static_cast<int>(world.arms.size());
  for (int i = 0; i < n; ++i) setTorques(world, data.world, i, out.torques[i]);
  for (int k = 0; k < model.steps_per_cycle; ++k) {
    const std::string_view warning = step(world, data.world);
    if (!warning.empty()) data.pending_warning = warning;
  }

  // Measured internal forces: the grasp wrenches of the last step through G at the measured grasp points.
  graspWrenches(world, data.world, data.wrenches);
  Sample& s = data.sample;
  const mjData* d = data.world.mj.get();
  grasp::GraspTypes<kN>::Points p_WG(3, n), z_WG(3, n);
  grasp::GraspTypes<kN>::Stacked f(3 * n), m(3 * n);
  for (int i = 0; i < n; ++i) {
    s.grasp[i] = data.wrenches[i];
    p_WG.col(i) = data.wrenches[i].p_WG;
    const mjtNum* R = d->site_xmat + 9 * world.arms[i].grasp_site;
    z_WG.col(i) = Eigen::Vector3d(R[2], R[5], R[8]);
    f.segment<3>(3 * i) = data.wrenches[i].f_W;
    m.segment<3>(3 * i) = data.wrenches[i].m_W;
  }
  const Eigen::Vector3d p_WC(d->xipos[3 * world.object_body], d->xipos[3 * world.object_body + 1],
                             d->xipos[3 * world.object_body + 2]);
  try {
    data.sensing.update(p_WG, p_WC, z_WG);
    s.tension_meas = data.sensing.tensions(f);
    s.moments_meas = data.sensing.internalMoments(m);
  } catch (const grasp::GraspError&) {
    s.tension_meas.setZero(data.sensing.memberCount());
    s.moments_meas.setZero(data.sensing.internalMomentCount());
  }
  s.t = in.t;
  s.mode = out.mode;
  s.phase = out.phase;
  s.load_share = out.load_share;
  s.support_force = supportForce(world, data.world);
  s.push_force = data.world.push_force;
  s.object = in.object;
  s.desired = out.desired;
  // Commanded internal forces: what the cooperative controller chose; before and after, the setpoint's.
  const bool chosen = out.mode == control::Mode::kCooperative && out.model_ok &&
                      out.tensions.size() == data.sensing.memberCount();
  s.tension_cmd = chosen ? out.tensions : control::memberTensions(data.setpoint, data.sensing.memberCount());
  s.moments_cmd = chosen ? out.moments : data.setpoint.internal_moments;
  s.internal_feasible = !chosen || out.internal_feasible;
  if (chosen && out.sensed) {
    s.tension_sensed = out.tensions_sensed;
    s.moments_sensed = out.moments_sensed;
  } else {
    s.tension_sensed.resize(0);
    s.moments_sensed.resize(0);
  }
  for (int i = 0; i < n; ++i) {
    s.grip[i] = out.grip[i];
    s.torques[i] = out.torques[i];
    s.arms[i] = in.arms[i];
  }
}

int worstMember(const Sample& sample) {
  Eigen::Index worst = 0;
  const auto n = std::min(sample.tension_meas.size(), sample.tension_cmd.size());
  if (n > 0) (sample.tension_meas.head(n) - sample.tension_cmd.head(n)).cwiseAbs().maxCoeff(&worst);
  return static_cast<int>(worst);
}

std::vector<std::array<int, 2>> loopMembers(const LoopModel& model) {
  const grasp::GraspMatrix<kN> sensing(control::initialLayout(model.controller));
  std::vector<std::array<int, 2>> members;
  for (int k = 0; k < sensing.memberCount(); ++k)
    members.push_back({sensing.members()(0, k), sensing.members()(1, k)});
  return members;
}

std::vector<std::string> memberNames(const LoopModel& model) {
  std::vector<std::string> names;
  for (const auto& [a, b] : loopMembers(model))
    names.push_back(model.world.arms[a].prefix + "-" + model.world.arms[b].prefix);
  return names;
}

int worstGrasp(const Sample& sample, int arms) {
  int worst = 0;
  for (int i = 1; i < arms; ++i)
    if (sample.grasp[i].friction_use > sample.grasp[worst].friction_use) worst = i;
  return worst;
}

}  // namespace coopmanip::sim
