// A pick and place's phases (control/task.hpp): the independent arms' stage, the object's desired state in
// the cooperative phases, and the transitions between phases.

#include "coopmanip/control/task.hpp"

#include <algorithm>
#include <cmath>

#include "coopmanip/control/controller_stages.hpp"
#include "named.hpp"

namespace coopmanip::control {

using model::ArmVector;
using model::Vector6;

std::string_view taskTypeName(TaskType type) { return type == TaskType::kPickAndPlace ? "pick_and_place" : "carry"; }

bool parseTaskType(std::string_view name, TaskType& type) {
  if (name == "carry")
    type = TaskType::kCarry;
  else if (name == "pick_and_place")
    type = TaskType::kPickAndPlace;
  else
    return false;
  return true;
}

std::string_view taskPhaseName(TaskPhase phase) {
  static constexpr std::string_view names[] = {"approach", "grasp",  "load",    "lift",    "carry",
                                               "place",    "unload", "release", "retreat", "done"};
  const int k = static_cast<int>(phase);
  return k >= 0 && k < kTaskPhaseCount ? names[k] : "?";
}

bool parseTaskPhase(std::string_view name, TaskPhase& phase) {
  return detail::parseNamed(name, kTaskPhases, taskPhaseName, phase);
}

namespace {

using detail::pose;

// How long a move from a to b takes at these mean speeds (at least half a second).
double moveTime(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double speed, double turn_speed) {
  const double distance = (b.translation() - a.translation()).norm();
  const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return std::max({0.5, distance / speed, angle / turn_speed});
}

// A minimum-jerk path through `poses` from t = 0 (each leg timed by moveTime; a leg shorter than 0.1 mm and
// 0.01 deg is skipped); a hold of the first when it is the only one.
TrajectoryConfig pathThrough(const std::vector<Eigen::Isometry3d>& poses, double speed, double turn_speed) {
  std::vector<PoseSample> points;
  for (const Eigen::Isometry3d& X : poses) {
    if (!points.empty()) {
      const Eigen::Isometry3d last = pose(points.back().p_WO, points.back().q_WO);
      if ((X.translation() - last.translation()).norm() < 1e-4 &&
          Eigen::AngleAxisd(last.linear().transpose() * X.linear()).angle() < 1.7e-4)
        continue;
    }
    const double t = points.empty() ? 0.0 : points.back().t + moveTime(pose(points.back().p_WO, points.back().q_WO), X, speed, turn_speed);
    points.push_back({t, X.translation(), Eigen::Quaterniond(X.linear())});
  }
  TrajectoryConfig path;
  path.center = points.front().p_WO;
  path.orientation = points.front().q_WO;
  if (points.size() == 1) {
    path.type = TrajectoryType::kHold;
    return path;
  }
  path.type = TrajectoryType::kWaypoints;
  path.path = std::make_shared<const PosePath>(PosePath::throughWaypoints(std::move(points)));
  return path;
}

TrajectoryConfig holdAt(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  TrajectoryConfig path;
  path.type = TrajectoryType::kHold;
  path.center = p;
  path.orientation = q;
  return path;
}

double pathEnd(const TrajectoryConfig& path) { return path.path ? path.path->endTime() : 0.0; }

// The pose error x_d - x: position (m) and the rotation's log (rad), world.
Vector6 poseError(const DesiredState& d, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Vector6 e;
  e.head<3>() = d.p - p;
  e.tail<3>() = logRotation(d.q_WO * q.conjugate());
  return e;
}

bool arrived(const Vector6& e, const PickPlaceTask& plan, double scale = 1.0) {
  return e.head<3>().norm() < scale * plan.reach_tolerance && e.tail<3>().norm() < scale * plan.reach_angle;
}

void enter(TaskState& task, TaskPhase phase, double t) {
  task.phase = phase;
  task.since = t;
  task.count = 0;
}

// Counts the cycles `condition` held in a row; true once it held `cycles` of them.
bool heldFor(TaskState& task, bool condition, int cycles) {
  task.count = condition ? task.count + 1 : 0;
  return task.count >= cycles;
}

// The grip each phase of the independent arms asks: closed on the object in grasp, else open.
double phaseGrip(const PickPlaceTask& plan, TaskPhase phase, double grip) {
  return phase == TaskPhase::kGrasp ? grip : -plan.open_force;
}

}  // namespace

TrajectoryConfig plannedObjectPath(const PickPlaceTask& plan, const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3d up = plan.lift_height * Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Isometry3d> poses{X_WC, Eigen::Translation3d(up) * X_WC};
  for (const PoseSample& c : plan.carry) poses.push_back(pose(c.p_WO, c.q_WO));
  poses.push_back(pose(plan.place_p_WC + up, plan.place_q_WO));
  poses.push_back(pose(plan.place_p_WC, plan.place_q_WO));
  return pathThrough(poses, plan.object_speed, plan.turn_speed);
}

template <int N>
void startTask(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in) {
  TaskState& task = data.task;
  const PickPlaceTask& plan = model.task;
  const Eigen::Isometry3d X_WC = pose(in.object.p_WC, in.object.q_WO);
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::update(robot, data.arms[i], in.arms[i].q, in.arms[i].qd);
    const Eigen::Isometry3d X_WG = X_WC * plan.X_CG[i];
    const Eigen::Isometry3d pre = X_WG * Eigen::Translation3d(-plan.approach_distance, 0.0, 0.0);
    task.X_WG_target[i] = X_WG;
    task.gripper_open[i] = robot.gripperDof() >= 0 ? in.arms[i].q[robot.gripperDof()] : 0.0;
    task.hand_paths[i] =
        pathThrough({model::graspPose(robot, data.arms[i]), pre, X_WG}, plan.hand_speed, plan.turn_speed);
  }
  enter(task, TaskPhase::kApproach, in.t);
  data.mode = Mode::kIndependent;
}

template <int N>
void independentArms(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                     ControlOutput<N>& out) {
  const PickPlaceTask& plan = model.task;
  TaskState& task = data.task;
  const double t = in.t - task.since;
  bool all_arrived = true, all_still = true;
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const model::RobotModel& robot = model.arms[i];
    model::RobotData& arm = data.arms[i];
    model::ArmShare& share = data.shares[i];
    const Eigen::Isometry3d X_WG = model::graspPose(robot, arm);
    const Eigen::Quaterniond q_WG(X_WG.linear());
    ArmVector& tau = out.torques[i];
    if (!model::armTerms(robot, arm, X_WG.translation(), share, data.bias_z)) {
      out.model_ok = false;
      tau.setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const DesiredState d = sample(task.hand_paths[i], t);
    const Vector6 twist = share.J_WC * arm.qd;
    const Vector6 e = poseError(d, X_WG.translation(), q_WG);
    Vector6 F_star;
    F_star.head<3>() = d.a + plan.hand_kv * (d.v - twist.head<3>()) + plan.hand_kp * e.head<3>();
    F_star.tail<3>() = d.alpha + plan.hand_kv * (d.w - twist.tail<3>()) + plan.hand_kp * e.tail<3>();
    tau.noalias() = share.J_WC.transpose() * share.LambdaInv.solve(F_star + share.bias);
    tau += arm.g;
    if (robot.armDof() > 6) {
      postureTorques(model.gains, robot, arm, share, share.LambdaInv, data.posture[i], data.posture_scratch,
                     data.posture_tau);
      tau += data.posture_tau;
    }
    out.grip[i] = data.grip[i] = phaseGrip(plan, task.phase, gripperForce(model, static_cast<int>(i)));
    if (robot.gripperDof() >= 0)
      for (int j = robot.armDof(); j < robot.dof(); ++j) tau[j] += out.grip[i];
    // Arrived: at the path's end, within the tolerances of its last pose.
    const DesiredState end = sample(task.hand_paths[i], pathEnd(task.hand_paths[i]));
    all_arrived = all_arrived && t >= pathEnd(task.hand_paths[i]) && arrived(poseError(end, X_WG.translation(), q_WG), plan);
    const double speed = robot.gripperDof() >= 0 ? std::abs(arm.qd[robot.gripperDof()]) : 0.0;
    all_still = all_still && speed < settleSpeed(model, static_cast<int>(i));
  }
  task.hands_arrived = all_arrived;
  task.grippers_still = all_still;
}

template <int N>
DesiredState taskDesired(const ControllerModel<N>& model, const ControllerData<N>& data, const Measurement<N>& in) {
  const TaskState& task = data.task;
  if (task.phase != TaskPhase::kPlace) return sample(task.object_path, in.t - task.since);
  // Down to place_clearance above the target in a minimum-jerk move, then the guarded descent: straight down
  // at place_speed (reached over 0.2 s at a constant acceleration), to place_depth below the target at most.
  const PickPlaceTask& plan = model.task;
  const double t = std::max(0.0, in.t - task.since);
  const double quick = std::max(0.0, task.descent_start.z() - (plan.place_p_WC.z() + plan.place_clearance));
  const double T = std::max(0.5, quick / plan.object_speed);
  double s, speed, accel;
  if (t < T) {
    const double u = t / T, u2 = u * u, u3 = u2 * u;
    s = quick * (10 * u3 - 15 * u3 * u + 6 * u3 * u2);
    speed = quick / T * (30 * u2 - 60 * u3 + 30 * u3 * u);
    accel = quick / (T * T) * (60 * u - 180 * u2 + 120 * u3);
  } else {
    const double ramp = 0.2, tg = t - T, v = plan.place_speed;
    s = quick + (tg < ramp ? 0.5 * v * tg * tg / ramp : v * (tg - 0.5 * ramp));
    speed = tg < ramp ? v * tg / ramp : v;
    accel = tg < ramp ? v / ramp : 0.0;
  }
  const double depth = task.descent_start.z() - (plan.place_p_WC.z() - plan.place_depth);
  if (s >= depth) {
    s = depth;
    speed = accel = 0.0;
  }
  DesiredState d = atRest(task.descent_start - s * Eigen::Vector3d::UnitZ(), task.descent_q);
  d.v.z() = -speed;
  d.a.z() = -accel;
  return d;
}

namespace {

// Load: the sensed load is steady when it moved less than this fraction of the weight over the window.
constexpr double kSteadyWindow = 0.05;  // s
constexpr double kSteadyFraction = 0.01;

// The arms' vertical load as their wrist sensors feel it (N, upward on the object), low-pass filtered at
// 20 ms; unchanged in a cycle that sensed nothing.
template <int N>
void senseLoad(const ControllerModel<N>& model, TaskState& task, const ControlOutput<N>& out) {
  if (!out.sensed) return;
  double load = 0.0;
  for (std::size_t i = 0; i < model.arms.size(); ++i) load += out.f_sensed[3 * i + 2];
  const double a = std::min(1.0, model.gains.period / 0.02);
  task.sensed_load += a * (load - task.sensed_load);
}

// Starts the cooperative phases: the object held where it rested before the grip pressed it onto its support
// (held where the grip left it, pressed in, the support would keep what the arms are to carry), the pose
// integral and twist filter fresh.
template <int N>
void beginCooperation(ControllerData<N>& data, const Measurement<N>& in) {
  data.mode = Mode::kCooperative;
  data.twist_filtered << in.object.v_WC, in.object.w_WO;
  data.last_t = in.t;
  data.cooperative_start = in.t;
  data.pose_integral.setZero();
  data.task.object_path = holdAt(data.task.rest_p_WC, data.task.rest_q_WO);
  data.task.start_height = in.object.p_WC.z();
  data.task.sensed_load = 0.0;
  data.task.load_mark = 0.0;
  data.task.mark_t = in.t;
  data.task.load_steady = false;
}

// Each hand held where it is (its grasp site's pose from the encoders of this cycle).
template <int N>
void holdHands(const ControllerModel<N>& model, ControllerData<N>& data) {
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const Eigen::Isometry3d X = model::graspPose(model.arms[i], data.arms[i]);
    data.task.hand_paths[i] = holdAt(X.translation(), Eigen::Quaterniond(X.linear()));
  }
}

// Back to the arms on their own, each hand held where it is.
template <int N>
void endCooperation(const ControllerModel<N>& model, ControllerData<N>& data) {
  data.mode = Mode::kIndependent;
  holdHands(model, data);
}

// The object's path from where it is to the pose above the place, through the carry poses.
template <int N>
TrajectoryConfig carryPath(const ControllerModel<N>& model, const Measurement<N>& in) {
  const PickPlaceTask& plan = model.task;
  std::vector<Eigen::Isometry3d> poses{pose(in.object.p_WC, in.object.q_WO)};
  for (const PoseSample& c : plan.carry) poses.push_back(pose(c.p_WO, c.q_WO));
  poses.push_back(pose(plan.place_p_WC + plan.lift_height * Eigen::Vector3d::UnitZ(), plan.place_q_WO));
  return pathThrough(poses, plan.object_speed, plan.turn_speed);
}

template <int N>
bool objectArrived(const ControllerModel<N>& model, const TaskState& task, const Measurement<N>& in) {
  const double end = pathEnd(task.object_path);
  if (in.t - task.since < end) return false;
  return arrived(poseError(sample(task.object_path, end), in.object.p_WC, in.object.q_WO), model.task, 3.0);
}

}  // namespace

namespace {

// Load: the arms' share ramped up; lifted off once they feel the object's weight, or all of it there is (the
// sensed load steady after the ramp: a heavier object than believed leaves the rest to the lift, a lighter
// one is all carried), or it rose off its support. Then the lift.
template <int N>
void advanceLoad(const ControllerModel<N>& model, TaskState& task, const Measurement<N>& in, double in_phase,
                 double weight) {
  const PickPlaceTask& plan = model.task;
  task.load_share = std::min(1.0, in_phase / plan.load_time);
  if (in.t - task.mark_t >= kSteadyWindow - 1e-9) {
    task.load_steady = std::abs(task.sensed_load - task.load_mark) < kSteadyFraction * weight;
    task.load_mark = task.sensed_load;
    task.mark_t = in.t;
  }
  const bool carried = task.sensed_load >= (1.0 - plan.place_load_fraction) * weight || task.load_steady ||
                       in.object.p_WC.z() - task.start_height >= plan.lift_off_height;
  if (!heldFor(task, task.load_share >= 1.0 && carried, plan.touch_cycles)) return;
  enter(task, TaskPhase::kLift, in.t);
  const Eigen::Isometry3d from = pose(task.object_path.center, task.object_path.orientation);
  task.object_path = pathThrough({from, Eigen::Translation3d(0, 0, plan.lift_height) * from}, plan.object_speed,
                                 plan.turn_speed);
}

// Unload: the share, the internal forces and the grip ramped down, and the pose integral with them (it holds
// what the model lacks of the object's weight, which goes to the support too); done when the arms feel almost
// none of the object. Then the release, every arm on its own again.
template <int N>
void advanceUnload(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                   double in_phase, double weight) {
  const PickPlaceTask& plan = model.task;
  TaskState& task = data.task;
  const double u = std::min(1.0, in_phase / plan.load_time);
  if (task.load_share > 0.0) data.pose_integral *= (1.0 - u) / task.load_share;
  task.load_share = task.force_scale = 1.0 - u;
  if (!heldFor(task, u >= 1.0 && task.sensed_load <= plan.place_load_fraction * weight, plan.touch_cycles)) return;
  enter(task, TaskPhase::kRelease, in.t);
  task.force_scale = 0.0;
  endCooperation(model, data);
}

// Release: done when every gripper is back to its opening at the start. Then each hand back along its
// approach axis.
template <int N>
void advanceRelease(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                    double in_phase) {
  const PickPlaceTask& plan = model.task;
  TaskState& task = data.task;
  bool open = in_phase >= plan.grasp_min_time;
  for (std::size_t i = 0; i < model.arms.size() && open; ++i) {
    const int g = model.arms[i].gripperDof();
    open = g < 0 || in.arms[i].q[g] <= task.gripper_open[i] + 0.002;
  }
  if (!open) return;
  enter(task, TaskPhase::kRetreat, in.t);
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    const Eigen::Isometry3d X = model::graspPose(model.arms[i], data.arms[i]);
    task.hand_paths[i] = pathThrough({X, X * Eigen::Translation3d(-plan.approach_distance, 0.0, 0.0)},
                                     plan.hand_speed, plan.turn_speed);
  }
}

}  // namespace

template <int N>
void advanceTask(const ControllerModel<N>& model, ControllerData<N>& data, const Measurement<N>& in,
                 ControlOutput<N>& out) {
  const PickPlaceTask& plan = model.task;
  TaskState& task = data.task;
  out.phase = task.phase;
  out.load_share = task.load_share;
  senseLoad(model, task, out);
  const double in_phase = in.t - task.since;
  const double weight = model.object.mass * model.g_W.norm();
  switch (task.phase) {
    case TaskPhase::kApproach:  // the grippers close with the hands held where they arrived
      if (task.hands_arrived) {
        enter(task, TaskPhase::kGrasp, in.t);
        holdHands(model, data);
        task.rest_p_WC = in.object.p_WC;
        task.rest_q_WO = in.object.q_WO;
      }
      break;
    case TaskPhase::kGrasp:  // the grippers have closed and stopped on the object (their encoders say)
      if (heldFor(task, in_phase >= plan.grasp_min_time && task.grippers_still, plan.settle_cycles)) {
        enter(task, TaskPhase::kLoad, in.t);
        beginCooperation(data, in);
        task.load_share = 0.0;
      }
      break;
    case TaskPhase::kLoad:
      advanceLoad(model, task, in, in_phase, weight);
      break;
    case TaskPhase::kLift:
      if (objectArrived(model, task, in)) {
        enter(task, TaskPhase::kCarry, in.t);
        task.object_path = carryPath(model, in);
      }
      break;
    case TaskPhase::kCarry:
      if (objectArrived(model, task, in)) {
        enter(task, TaskPhase::kPlace, in.t);
        const DesiredState end = sample(task.object_path, pathEnd(task.object_path));
        task.descent_start = end.p;
        task.descent_q = end.q_WO;
        task.reference_load = task.sensed_load;
      }
      break;
    case TaskPhase::kPlace: {  // touch-down: the sensed load fell by place_load_fraction of what the motion asks
      const double g = model.g_W.norm();
      const double expected = task.reference_load * (g + out.desired.a.z()) / g;
      if (heldFor(task, task.sensed_load <= (1.0 - plan.place_load_fraction) * expected, plan.touch_cycles)) {
        enter(task, TaskPhase::kUnload, in.t);
        task.object_path = holdAt(in.object.p_WC, in.object.q_WO);
      }
      break;
    }
    case TaskPhase::kUnload:
      advanceUnload(model, data, in, in_phase, weight);
      break;
    case TaskPhase::kRelease:
      advanceRelease(model, data, in, in_phase);
      break;
    case TaskPhase::kRetreat:
      if (task.hands_arrived) enter(task, TaskPhase::kDone, in.t);
      break;
    case TaskPhase::kDone:
      break;
  }
}

#define COOPMANIP_TASK_STAGES(N)                                                                                 \
  template void startTask<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&);              \
  template void independentArms<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&,         \
                                   ControlOutput<N>&);                                                           \
  template DesiredState taskDesired<N>(const ControllerModel<N>&, const ControllerData<N>&, const Measurement<N>&); \
  template void advanceTask<N>(const ControllerModel<N>&, ControllerData<N>&, const Measurement<N>&,             \
                               ControlOutput<N>&);
COOPMANIP_TASK_STAGES(2)
COOPMANIP_TASK_STAGES(kAnyArms)
#undef COOPMANIP_TASK_STAGES

}  // namespace coopmanip::control
