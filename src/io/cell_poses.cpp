#include "io/cell_poses.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "coopmanip/sim/feasibility.hpp"
#include "coopmanip/sim/pose_collisions.hpp"
#include "io/cell_scene.hpp"
#include "io/feasibility_report.hpp"
#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kSeeds = 32;

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string point(const Eigen::Vector3d& p) {
  return "(" + fixed(p.x(), 3) + ", " + fixed(p.y(), 3) + ", " + fixed(p.z(), 3) + ")";
}

int declarationLine(const Scenario& s, const std::string& arm) {
  for (const GraspDeclaration& d : s.grasps)
    if (d.arm == arm) return d.line;
  return 0;
}

bool isHinge(const model::RobotModel& robot, int j) {
  return robot.mj()->jnt_type[robot.mj()->dof_jntid[j]] == mjJNT_HINGE;
}

// The arm's mount pose in the world.
Eigen::Isometry3d basePose(const sim::CellArm& arm) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = arm.q_WB.normalized().toRotationMatrix();
  X_WB.translation() = arm.p_WB;
  return X_WB;
}

// A joint value as a scenario writes it: deg for a hinge, m for a slide.
double asWritten(const model::RobotModel& robot, int j, double q) { return isHinge(robot, j) ? q / kDeg : q; }

// Puts first the best-ranked candidate from which the arm can keep its grasp along the whole trajectory
// (reach, joint margins, manipulability, no jump: sim::followGrasp); the others keep their rank order. The
// candidates are followed in rank order until one can: mostly the first.
void preferOneThatFollowsThePath(const Scenario& s, const model::RobotModel& robot, const sim::ObjectGrasp& grasp,
                                 SolvedPose& solved) {
  // The choice follows the path as far as it does something new (as the check does), for its first 15 s at
  // most: loading is then bounded whatever the path's length (each of up to 32 candidates of up to eight arms
  // followed at 100 Hz), and every shipped task is whole within it (the longest: 12 s). The feasibility check
  // follows the rest.
  constexpr double kChoiceSpan = 15.0;
  sim::FeasibilityOptions options;
  options.duration = std::min(checkedSpan(s.setpoint.trajectory, s.duration), kChoiceSpan);
  options.stop_at_failure = true;  // only whether it follows
  const std::vector<control::DesiredState> path = sim::samplePath(s.setpoint.trajectory, options);
  const Eigen::Isometry3d X_CG = Eigen::Translation3d(-sim::objectMassProperties(s.cell.object).com) * grasp.X_OG;
  solved.follows_path.assign(solved.candidates.size(), -1);
  for (std::size_t k = 0; k < solved.candidates.size(); ++k) {
    std::vector<sim::FeasibilityFailure> found;
    sim::judgeArm(robot, grasp.arm, solved.arm, sim::followGrasp(robot, solved.candidates[k].q, X_CG, path, options),
                  options, found);
    solved.follows_path[k] = found.empty() ? 1 : 0;
    if (!found.empty()) continue;
    std::rotate(solved.candidates.begin(), solved.candidates.begin() + static_cast<long>(k),
                solved.candidates.begin() + static_cast<long>(k) + 1);
    std::rotate(solved.follows_path.begin(), solved.follows_path.begin() + static_cast<long>(k),
                solved.follows_path.begin() + static_cast<long>(k) + 1);
    return;
  }
}

// A friction grasp closes its pads on the object from where they start: a solved arm whose hand already
// reaches into the object has its gripper closed too far for it (or its grasp frame too deep inside).
void checkGripperOpenings(const Scenario& s, const sim::WorldModel& world, const sim::WorldData& data) {
  if (s.loop.world.grasp != sim::GraspType::kFriction) return;
  const std::vector<double> overlap = sim::handOverlaps(world, data);
  for (const SolvedPose& p : s.solved)
    if (overlap[p.arm] > 3e-3) {
      const std::string& name = s.cell.arms[p.arm].name;
      throw InputError(s.source, declarationLine(s, name), "arms." + name + ".initial_gripper",
                       "at its grasp '" + name + "''s hand is " + fixed(1e3 * overlap[p.arm], 1) +
                           " mm inside the object: open the gripper enough for the object (or move the grasp)");
    }
}

// A pick and place starts each arm at its pre-grasp, approach_distance back along the grasp's approach axis:
// every candidate moved there by inverse kinematics from itself (the approach is then a short move in joint
// space); one that cannot get there is dropped.
void startAtPreGrasp(const Scenario& s, const model::RobotModel& robot, model::RobotData& data,
                     const Eigen::Isometry3d& X_WG, const model::ArmVector& posture, SolvedPose& solved) {
  const Eigen::Isometry3d pre = X_WG * Eigen::Translation3d(-s.loop.task.approach_distance, 0.0, 0.0);
  SolvedPose moved = solved;
  moved.candidates.clear();
  moved.follows_path.clear();
  model::IkSolution closest;
  closest.position_error = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < solved.candidates.size(); ++k) {
    model::IkSolution q = model::solveIk(robot, data, pre, solved.candidates[k].q, posture);
    if (q.converged) {
      moved.candidates.push_back(q);
      moved.follows_path.push_back(solved.follows_path[k]);
    } else if (q.position_error < closest.position_error) {
      closest = q;
    }
  }
  const std::string& name = s.cell.arms[solved.arm].name;
  if (moved.candidates.empty())
    throw InputError(s.source, 0, "task.approach_distance",
                     "'" + name + "' cannot reach its pre-grasp at " + point(pre.translation()) +
                         " m (world): out of reach by " + fixed(1e3 * closest.position_error, 1) +
                         " mm; expected a shorter approach");
  solved = std::move(moved);
}

}  // namespace

void checkPlaceReach(const Scenario& s) {
  const control::PickPlaceTask& task = s.loop.task;
  if (task.type != control::TaskType::kPickAndPlace) return;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = task.place_q_WO.toRotationMatrix();
  X_WC.translation() = task.place_p_WC;
  for (std::size_t i = 0; i < s.cell.arms.size(); ++i) {
    const sim::CellArm& arm = s.cell.arms[i];
    const model::RobotModel robot(arm.model_file, basePose(arm), Eigen::Vector3d(0, 0, -9.8), arm.names);
    model::RobotData data(robot);
    const Eigen::Isometry3d target = X_WC * task.X_CG[i];
    std::vector<model::ArmVector> seeds{arm.q0};
    for (model::ArmVector& q : model::ikSeeds(robot, kSeeds, {}, s.arm_settings[i].initial_gripper)) seeds.push_back(q);
    model::IkSolution best;
    best.position_error = std::numeric_limits<double>::infinity();
    for (const model::ArmVector& seed : seeds) {
      model::IkSolution q = model::solveIk(robot, data, target, seed, {});
      if (q.converged) {
        best = q;
        break;
      }
      if (q.position_error < best.position_error) best = q;
    }
    if (!best.converged)
      throw InputError(s.source, 0, "task.place.position",
                       "'" + arm.name + "' cannot reach its grasp at the place " + point(target.translation()) +
                           " m (world): out of reach by " + fixed(1e3 * best.position_error, 1) + " mm and " +
                           fixed(best.angle_error / kDeg, 1) + " deg (the best of " + std::to_string(seeds.size()) +
                           " seeds)");
  }
}

void declareGrasps(Scenario& s) {
  sim::CellObject& object = s.cell.object;
  object.grasps.clear();
  for (const GraspDeclaration& d : s.grasps) {
    sim::ObjectGrasp g{d.arm, d.face ? sim::faceGraspFrame(object, *d.face, d.offset) : d.X_OG};
    if (!sim::onOrInside(object, g.X_OG.translation()))
      throw InputError(s.source, d.line, "object.grasps." + d.arm,
                       "the grasp point " + point(g.X_OG.translation()) +
                           " m (object axes) is off the object: expected a point on or inside it");
    object.grasps.push_back(g);
  }
}

void solveArmPose(Scenario& s, int i) {
  sim::CellArm& arm = s.cell.arms[i];
  const ArmSettings& x = s.arm_settings[i];
  const std::string field = "object.grasps." + arm.name;
  const sim::ObjectGrasp* grasp = sim::graspOf(s.cell.object, arm.name);
  const model::RobotModel robot(arm.model_file, basePose(arm), Eigen::Vector3d(0, 0, -9.8), arm.names);
  model::RobotData data(robot);
  const Eigen::Isometry3d target = sim::objectPose(s.cell.object) * grasp->X_OG;
  model::ArmVector posture;
  if (x.posture_deg.size() == robot.armDof()) {
    posture.resize(robot.armDof());
    for (int j = 0; j < robot.armDof(); ++j) posture[j] = isHinge(robot, j) ? x.posture_deg[j] * kDeg : x.posture_deg[j];
  }
  std::vector<model::IkSolution> solutions;
  const std::vector<model::ArmVector> seeds = model::ikSeeds(robot, kSeeds, posture, x.initial_gripper);
  for (const model::ArmVector& seed : seeds) solutions.push_back(model::solveIk(robot, data, target, seed, posture));
  solutions = model::rankSolutions(std::move(solutions), seeds.front());  // ties: nearer the posture
  const model::IkSolution& best = solutions.front();
  if (!best.converged)
    throw InputError(s.source, declarationLine(s, arm.name), field,
                     "'" + arm.name + "' cannot reach its grasp frame at " + point(target.translation()) +
                         " m (world): out of reach by " + fixed(1e3 * best.position_error, 1) + " mm and " +
                         fixed(best.angle_error / kDeg, 1) + " deg (the best of " + std::to_string(kSeeds) +
                         " seeds)");
  SolvedPose solved;
  solved.arm = i;
  solved.seeds = kSeeds;
  for (const model::IkSolution& c : solutions)
    if (c.converged) solved.candidates.push_back(c);
  preferOneThatFollowsThePath(s, robot, *grasp, solved);
  if (s.loop.task.type == control::TaskType::kPickAndPlace) startAtPreGrasp(s, robot, data, target, posture, solved);
  arm.q0 = solved.solution().q;
  s.solved.push_back(std::move(solved));
}

void resolveCollisions(Scenario& s, const SceneOptions& options) {
  if (s.solved.empty()) return;
  SceneOptions check = options;
  check.grasp = sim::GraspType::kFriction;  // every collision on (the weld grasp turns the pads' off)
  check.welds.clear();
  for (int round = 0;; ++round) {
    sim::WorldConfig config;
    config.scene_xml = composeScene(s.cell, s.name, check);
    config.scene_name = s.name + ".xml";
    config.arms = s.cell.arms;
    const sim::WorldModel world(config);
    sim::WorldData data(world);
    sim::reset(world, data);
    const std::vector<sim::PoseCollision> hits = sim::poseCollisions(world, data);
    SolvedPose* moved = nullptr;
    const sim::PoseCollision* blocking = nullptr;
    for (const sim::PoseCollision& hit : hits) {
      for (int a : {hit.arm, hit.other_arm})
        for (SolvedPose& p : s.solved)
          if (p.arm == a && !moved) {
            moved = &p;
            blocking = &hit;
          }
    }
    if (!moved) return checkGripperOpenings(s, world, data);  // free, or only between arms whose angles were given
    const std::string& name = s.cell.arms[moved->arm].name;
    if (moved->chosen + 1 >= static_cast<int>(moved->candidates.size()))
      throw InputError(s.source, declarationLine(s, name), "object.grasps." + name,
                       "every pose that reaches the grasp collides: " + blocking->geom + " touches " +
                           blocking->other_geom + " by " + fixed(1e3 * blocking->depth, 1) + " mm (" +
                           std::to_string(moved->candidates.size()) + " solutions tried)");
    ++moved->chosen;
    s.cell.arms[moved->arm].q0 = moved->solution().q;
  }
}

std::string solvedPosesYaml(const Scenario& s) {
  std::ostringstream out;
  out << "# Initial poses solved onto the grasps of object.grasps (coopmanip scene --ik): paste each arm's\n"
      << "# initial_q_deg into its entry of the arms list.\n"
      << "arms:\n";
  for (const SolvedPose& p : s.solved) {
    const sim::CellArm& arm = s.cell.arms[p.arm];
    const model::RobotModel robot(arm.model_file, Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, -9.8),
                                  arm.names);
    const model::IkSolution& q = p.solution();
    out << "  - name: " << arm.name << "\n    initial_q_deg: [";
    for (int j = 0; j < robot.armDof(); ++j) out << (j ? ", " : "") << fixed(asWritten(robot, j, q.q[j]), 3);
    out << "]\n    # residual " << fixed(1e3 * q.position_error, 3) << " mm, " << fixed(q.angle_error / kDeg, 3)
        << " deg; joint-limit margin ";
    if (q.limit_joint >= 0)
      out << fixed(asWritten(robot, q.limit_joint, q.limit_margin), 1) << (isHinge(robot, q.limit_joint) ? " deg" : " m")
          << " (joint " << q.limit_joint + 1 << ", " << robot.jointName(q.limit_joint) << ")";
    else
      out << "none (no joint has a range)";
    out << "; manipulability " << fixed(q.manipulability, 3) << "; solution " << p.chosen + 1 << " of "
        << p.candidates.size() << " from " << p.seeds << " seeds"
        << (p.follows_path[p.chosen] == 0 ? "; it cannot follow the whole trajectory (coopmanip check says where)" : "")
        << "\n";
  }
  return out.str();
}

}  // namespace coopmanip::io
