#include "coopmanip/sim/feasibility.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "coopmanip/control/internal_forces.hpp"
#include "coopmanip/model/inverse_kinematics.hpp"
#include "coopmanip/sim/pose_collisions.hpp"

namespace coopmanip::sim {

namespace {

using model::ArmVector;

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string at(double t) { return " at t = " + fixed(t, 2) + " s"; }

bool isHinge(const model::RobotModel& robot, int j) {
  return robot.mj()->jnt_type[robot.mj()->dof_jntid[j]] == mjJNT_HINGE;
}

// The pose of the object's COM frame (the one the trajectory moves) at a desired state.
Eigen::Isometry3d comPose(const control::DesiredState& d) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = d.q_WO.normalized().toRotationMatrix();
  X.translation() = d.p;
  return X;
}

// Every arm's joints along the path, with what the continued inverse kinematics saw on the way.
struct Track {
  std::vector<std::vector<ArmVector>> q;           // [arm][sample]
  std::vector<std::vector<Eigen::Vector3d>> p_WG;  // grasp points
  std::vector<std::vector<Eigen::Vector3d>> z_WG;  // grasp z axes
};

// The grasp frames in the COM frame: the given ones, else where the grasp sites are at the initial pose.
std::vector<Eigen::Isometry3d> graspFrames(const LoopModel& model, const std::vector<std::optional<Eigen::Isometry3d>>& X_CG,
                                           WorldData& world) {
  reset(model.world, world);
  model::ObjectState object;
  objectState(model.world, world, object);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = object.q_WO.normalized().toRotationMatrix();
  X_WC.translation() = object.p_WC;
  std::vector<Eigen::Isometry3d> frames;
  for (std::size_t i = 0; i < model.world.arms.size(); ++i) {
    if (i < X_CG.size() && X_CG[i]) {
      frames.push_back(*X_CG[i]);
      continue;
    }
    const model::RobotModel& robot = model.controller.arms[i];
    model::RobotData data(robot);
    model::update(robot, data, model.world.arms[i].q0, ArmVector::Zero(robot.dof()));
    frames.push_back(X_WC.inverse() * model::graspPose(robot, data));
  }
  return frames;
}

// Whether what an arm has done so far fails the kinematic limits judgeArm applies (all but the torques).
bool failsKinematically(const ArmFeasibility& f, const FeasibilityOptions& options) {
  return f.reach_error > options.reach_position || f.reach_angle > options.reach_angle ||
         (f.margin_joint >= 0 && f.margin < options.limit_margin) || f.manipulability < options.manipulability_min ||
         f.jump > options.jump;
}

}  // namespace

std::vector<control::DesiredState> samplePath(const control::TrajectoryConfig& trajectory,
                                              const FeasibilityOptions& options) {
  const long K = std::lround(options.duration * options.rate) + 1;
  std::vector<control::DesiredState> path;
  for (long k = 0; k < K; ++k) path.push_back(control::sample(trajectory, static_cast<double>(k) / options.rate));
  return path;
}

ArmFeasibility followGrasp(const model::RobotModel& robot, const ArmVector& q0, const Eigen::Isometry3d& X_CG,
                           const std::vector<control::DesiredState>& path, const FeasibilityOptions& options,
                           std::vector<ArmVector>* q_path, std::vector<Eigen::Isometry3d>* X_WG_path) {
  ArmFeasibility f;
  model::RobotData data(robot);
  const ArmVector& posture = q0;
  ArmVector q = posture;
  model::IkOptions ik;
  ik.limit_margin = 0.0;  // the path may use a joint's whole range; the margin is reported, not imposed
  ik.settle_posture = false;
  const double h = 1.0 / options.rate;
  model::IkSolution s;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const double t = static_cast<double>(k) * h;
    // Where the object rests (a pick and place's approach, grasp and load; a hold) the last sample's solution
    // stands: solving it again would only repeat it.
    const bool at_rest = k > 0 && path[k].p == path[k - 1].p && path[k].q_WO.coeffs() == path[k - 1].q_WO.coeffs() &&
                         s.position_error < ik.position_tolerance && s.angle_error < ik.angle_tolerance;
    ik.max_iterations = k == 0 ? 300 : 25;  // from the last sample: a few iterations, unless out of reach
    if (!at_rest) s = model::solveIk(robot, data, comPose(path[k]) * X_CG, q, posture, ik);
    double step = 0.0;
    for (int j = 0; j < robot.armDof(); ++j) {
      if (!std::isfinite(robot.lowerLimits()[j]) && isHinge(robot, j))  // a free hinge's angle runs on, unwrapped
        s.q[j] = q[j] + std::remainder(s.q[j] - q[j], 2 * std::numbers::pi);
      step = std::max(step, std::abs(s.q[j] - q[j]));
    }
    if (k > 0 && step > f.jump) f.jump = step, f.jump_t = t;
    q = s.q;
    if (s.position_error + 0.1 * s.angle_error > f.reach_error + 0.1 * f.reach_angle)
      f.reach_error = s.position_error, f.reach_angle = s.angle_error, f.reach_t = t;
    if (s.limit_margin < f.margin) f.margin = s.limit_margin, f.margin_t = t, f.margin_joint = s.limit_joint;
    if (s.manipulability < f.manipulability) f.manipulability = s.manipulability, f.manipulability_t = t;
    if (q_path) q_path->push_back(q);
    if (X_WG_path) X_WG_path->push_back(model::graspPose(robot, data));
    if (options.stop_at_failure && failsKinematically(f, options)) break;
  }
  return f;
}

namespace {

void followArm(const LoopModel& model, int i, const Eigen::Isometry3d& X_CG, const std::vector<control::DesiredState>& path,
               const FeasibilityOptions& options, Track& track, ArmFeasibility& f) {
  std::vector<Eigen::Isometry3d> X_WG;
  f = followGrasp(model.controller.arms[i], model.world.arms[i].q0, X_CG, path, options, &track.q[i], &X_WG);
  for (const Eigen::Isometry3d& X : X_WG) {
    track.p_WG[i].push_back(X.translation());
    track.z_WG[i].push_back(X.linear().col(2));
  }
}

// The internal forces the controller would ask at each sample: the setpoint's, or with `internal_forces:
// optimal` what the optimiser chooses for this sample's wrench and closing axes, as the controller does every
// cycle (warm-started from the sample before).
class InternalForcePlan {
 public:
  InternalForcePlan(const LoopModel& model, const control::Setpoint<kN>& setpoint, int members)
      : model_(model),
        optimal_(model.controller.gains.internal_forces == control::InternalForceMode::kOptimal),
        members_(members),
        tensions_(control::memberTensions(setpoint, members)),
        moments_(setpoint.internal_moments) {
    for (std::size_t i = 0; i < model.controller.arms.size(); ++i)
      contacts_[i] = control::graspContact(model.controller.arms[i]);
  }

  /// Chooses them for the grasps G carrying F (at the COM, world), the arms posed in `arms`.
  void choose(const grasp::GraspMatrix<kN>& G, const model::Vector6& F, const std::vector<model::RobotData>& arms,
              grasp::GraspTypes<kN>::Stacked& f, grasp::GraspTypes<kN>::Stacked& m) {
    if (!optimal_) return;
    for (std::size_t i = 0; i < arms.size(); ++i) {
      const model::RobotModel& robot = model_.controller.arms[i];
      closing_W_[i] = model::linkPose(robot, arms[i], robot.endEffectorBody()).linear() * contacts_[i].n_E;
    }
    control::internalForceProblem(G, F, contacts_.data(), closing_W_.data(), problem_, f, m);
    control::solveInternalForces(model_.controller.gains.optimiser, problem_, solution_);
    tensions_ = solution_.y.head(members_);
    moments_ = solution_.y.segment(members_, G.internalMomentCount());
  }

  const grasp::GraspTypes<kN>::Tensions& tensions() const { return tensions_; }
  const grasp::GraspTypes<kN>::InternalMoments& moments() const { return moments_; }

 private:
  const LoopModel& model_;
  bool optimal_;
  int members_;
  grasp::GraspTypes<kN>::Tensions tensions_;
  grasp::GraspTypes<kN>::InternalMoments moments_;
  std::array<control::GraspContact, grasp::kMaxGrasps> contacts_{};
  std::array<Eigen::Vector3d, grasp::kMaxGrasps> closing_W_{};
  control::InternalForceProblem problem_;
  control::InternalForceSolution solution_;
};

// Each arm's joint rates and accelerations at sample k: central differences of the samples (none at the ends).
void jointRates(const std::vector<ArmVector>& q, std::size_t k, double h, ArmVector& qd, ArmVector& qdd) {
  const std::size_t K = q.size(), a = k == 0 ? 0 : k - 1, b = std::min(k + 1, K - 1);
  if (b == a)
    qd.setZero(q[k].size());  // a path of one sample: at rest
  else
    qd = (q[b] - q[a]) / (static_cast<double>(b - a) * h);
  if (b - a == 2)
    qdd = (q[b] - 2.0 * q[k] + q[a]) / (h * h);
  else
    qdd.setZero(q[k].size());
}

// The torques each arm needs at every sample: its own dynamics along the path and its share of the object's
// wrench through the grasp matrix, with the internal forces the controller would ask.
void predictTorques(const LoopModel& model, const control::Setpoint<kN>& setpoint,
                    const std::vector<control::DesiredState>& path, const FeasibilityOptions& options,
                    const Track& track, std::vector<ArmFeasibility>& arms) {
  const int n = static_cast<int>(arms.size());
  const double h = 1.0 / options.rate;
  const model::ObjectInertia& object = model.controller.object;
  grasp::GraspMatrix<kN> G(control::initialLayout(model.controller));
  grasp::GraspTypes<kN>::Points p(3, n), z(3, n);
  grasp::GraspTypes<kN>::Stacked f(3 * n), m(3 * n);
  InternalForcePlan internal(model, setpoint, G.memberCount());
  std::vector<model::RobotData> data;
  for (int i = 0; i < n; ++i) data.emplace_back(model.controller.arms[i]);
  std::vector<ArmVector> qd(n), qdd(n);
  model::ArmJacobian J;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const control::DesiredState& d = path[k];
    for (int i = 0; i < n; ++i) {
      p.col(i) = track.p_WG[i][k], z.col(i) = track.z_WG[i][k];
      jointRates(track.q[i], k, h, qd[i], qdd[i]);
      model::update(model.controller.arms[i], data[i], track.q[i][k], qd[i]);
    }
    const Eigen::Matrix3d R = d.q_WO.normalized().toRotationMatrix();
    const Eigen::Matrix3d I_W = R * object.I_C * R.transpose();
    model::Vector6 F;  // what the arms apply to the object at its COM, world
    F << object.mass * (d.a - model.controller.g_W), I_W * d.alpha + d.w.cross(I_W * d.w);
    try {
      G.update(p, d.p, z);
      internal.choose(G, F, data, f, m);
      G.solve(F, internal.tensions(), internal.moments(), f, m);
    } catch (const grasp::GraspError&) {
      continue;  // a degenerate layout: the reach and the collisions tell why
    }
    for (int i = 0; i < n; ++i) {
      const model::RobotModel& robot = model.controller.arms[i];
      ArmVector tau(robot.dof());
      model::multiplyMass(robot, data[i], qdd[i], tau);
      tau += data[i].h;
      model::jacobian(robot, data[i], robot.endEffectorBody(), p.col(i), J);
      model::Vector6 w;
      w << f.segment<3>(3 * i), m.segment<3>(3 * i);
      tau.noalias() += J.transpose() * w;
      for (int j = 0; j < robot.armDof(); ++j) {
        const double limit = std::min(robot.torqueLimits()[j], model.controller.gains.torque_limit);
        const double ratio = std::abs(tau[j]) / limit;
        if (ratio > arms[i].torque_ratio)
          arms[i].torque_ratio = ratio, arms[i].torque_joint = j, arms[i].torque = tau[j],
          arms[i].torque_limit = limit, arms[i].torque_t = static_cast<double>(k) * h;
      }
    }
  }
}

void findCollisions(const LoopModel& model, const std::vector<control::DesiredState>& path,
                    const FeasibilityOptions& options, const Track& track, WorldData& world, FeasibilityReport& report) {
  // The world as graspFrames reset it (a reset clears megabytes): each sample sets every arm's and the
  // object's positions, all the collision stages read.
  mjData* d = world.mj.get();
  std::vector<bool> reported(model.world.arms.size(), false);
  for (std::size_t k = 0; k < path.size(); k += static_cast<std::size_t>(std::max(options.collision_every, 1))) {
    for (std::size_t i = 0; i < model.world.arms.size(); ++i)
      for (std::size_t j = 0; j < model.world.arms[i].qpos.size(); ++j) d->qpos[model.world.arms[i].qpos[j]] = track.q[i][k][j];
    double* object = d->qpos + model.world.object_qpos;
    for (int a = 0; a < 3; ++a) object[a] = path[k].p[a];
    const Eigen::Quaterniond q = path[k].q_WO.normalized();
    object[3] = q.w(), object[4] = q.x(), object[5] = q.y(), object[6] = q.z();
    for (const PoseCollision& c : poseCollisions(model.world, world)) {
      if (reported[c.arm]) continue;
      reported[c.arm] = true;
      const std::string name = control::armName(model.controller, c.arm);
      const std::string other = c.support          ? "the support " + c.other_geom
                                : c.other_arm < 0  ? "the object"
                                : c.other_arm == c.arm ? "itself"
                                                   : control::armName(model.controller, c.other_arm);
      report.failures.push_back({c.arm, static_cast<double>(k) / options.rate,
                                 name + ": collides with " + other + " (" + c.geom + " touches " + c.other_geom + " by " +
                                     fixed(1e3 * c.depth, 1) + " mm)" + at(static_cast<double>(k) / options.rate)});
    }
  }
}

}  // namespace

void judgeArm(const model::RobotModel& robot, const std::string& name, int i, const ArmFeasibility& f,
              const FeasibilityOptions& options, std::vector<FeasibilityFailure>& out) {
  const double deg = 180.0 / std::numbers::pi;
  if (f.reach_error > options.reach_position)
    out.push_back({i, f.reach_t, name + ": out of reach by " + fixed(1e3 * f.reach_error, 0) + " mm" + at(f.reach_t)});
  else if (f.reach_angle > options.reach_angle)
    out.push_back({i, f.reach_t, name + ": out of reach by " + fixed(f.reach_angle * deg, 1) + " deg" + at(f.reach_t)});
  if (f.margin_joint >= 0 && f.margin < options.limit_margin) {
    const int j = f.margin_joint;
    const std::string value = isHinge(robot, j) ? fixed(f.margin * deg, 1) + " deg" : fixed(1e3 * f.margin, 1) + " mm";
    out.push_back({i, f.margin_t, name + " joint " + std::to_string(j + 1) + " (" + robot.jointName(j) + "): " + value +
                                      " from its limit" + at(f.margin_t)});
  }
  if (f.manipulability < options.manipulability_min)
    out.push_back({i, f.manipulability_t, name + ": near a singularity (manipulability " + fixed(f.manipulability, 4) +
                                              ")" + at(f.manipulability_t)});
  if (f.jump > options.jump)
    out.push_back({i, f.jump_t, name + ": its joints jump " + fixed(f.jump * deg, 0) + " deg between two samples" +
                                    at(f.jump_t) + " (a change of arm configuration)"});
  if (f.torque_ratio > 1.0) {
    const int j = f.torque_joint;
    out.push_back({i, f.torque_t, name + " joint " + std::to_string(j + 1) + ": " + fixed(std::abs(f.torque), 1) +
                                      (isHinge(robot, j) ? " N m" : " N") + " predicted" + at(f.torque_t) + ", limit " +
                                      fixed(f.torque_limit, 1)});
  }
}

FeasibilityReport checkFeasibility(const LoopModel& model, const control::Setpoint<kN>& setpoint,
                                   const std::vector<std::optional<Eigen::Isometry3d>>& X_CG,
                                   const FeasibilityOptions& options) {
  const int n = static_cast<int>(model.world.arms.size());
  const std::vector<control::DesiredState> path = samplePath(setpoint.trajectory, options);
  const long K = static_cast<long>(path.size());
  WorldData world(model.world);  // one: a world's data is megabytes to clear
  const std::vector<Eigen::Isometry3d> frames = graspFrames(model, X_CG, world);
  FeasibilityReport report;
  report.samples = static_cast<int>(K);
  report.arms.resize(n);
  Track track;
  track.q.resize(n), track.p_WG.resize(n), track.z_WG.resize(n);
  for (int i = 0; i < n; ++i) followArm(model, i, frames[i], path, options, track, report.arms[i]);
  predictTorques(model, setpoint, path, options, track, report.arms);
  for (int i = 0; i < n; ++i)
    judgeArm(model.controller.arms[i], control::armName(model.controller, i), i, report.arms[i], options,
             report.failures);
  findCollisions(model, path, options, track, world, report);
  std::stable_sort(report.failures.begin(), report.failures.end(),
                   [](const FeasibilityFailure& a, const FeasibilityFailure& b) { return a.t < b.t; });
  return report;
}

}  // namespace coopmanip::sim
