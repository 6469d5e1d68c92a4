// The simulated world: the composed cell's arms, grasp kinds, the sign and size of the measured grasp
// wrenches, the weld's relative pose, and MuJoCo's silent reset surfacing as a warning.

#include "coopmanip/sim/world.hpp"

#include "coopmanip/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "coopmanip/control/internal_forces.hpp"
#include "io/scenario.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

sim::WorldConfig referenceWorld(sim::GraspType grasp) {
  sim::WorldConfig c = test::referenceScenario().loop.world;
  c.grasp = grasp;
  return c;
}

bool holdStill(const sim::WorldModel& world, sim::WorldData& data, double gripper_force, int steps);

TEST(World, ArmsAreMountedWithTheirNamesPrefixed) {
  const sim::WorldConfig config = referenceWorld(sim::GraspType::kFriction);
  EXPECT_NE(config.scene_xml.find("name=\"robot1_end_effector\""), std::string::npos);
  EXPECT_NE(config.scene_xml.find("name=\"robot2_gripper\""), std::string::npos);
  EXPECT_EQ(config.scene_xml.find("name=\"end_effector\""), std::string::npos);
  const sim::WorldModel world(config);
  ASSERT_EQ(world.arms.size(), 2u);
  for (const sim::ArmIndex& arm : world.arms) {
    EXPECT_EQ(arm.qpos.size(), 7u);
    EXPECT_EQ(arm.gripper, 6);
    EXPECT_EQ(arm.pad_geoms.size(), 8u);  // four spheres on the palm, four on the finger
  }
  EXPECT_EQ(mj_name2id(world.mj.get(), mjOBJ_BODY, "robot2"), world.arms[1].mount_body);
  EXPECT_NEAR(world.mj->body_pos[3 * world.arms[1].mount_body + 1], 0.6, 1e-15);
  // The mounts' poses, the controller's calibration, are where the placed world has them.
  sim::WorldData data(world);
  sim::reset(world, data);
  for (const sim::ArmIndex& arm : world.arms) {
    const Eigen::Map<const Eigen::Vector3d> p(data.mj->xpos + 3 * arm.mount_body);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(data.mj->xmat + 9 * arm.mount_body);
    EXPECT_TRUE(arm.base_W.translation().isApprox(p, 1e-15)) << arm.prefix;
    EXPECT_TRUE(arm.base_W.linear().isApprox(Eigen::Matrix3d(R), 1e-12)) << arm.prefix;
  }
  EXPECT_NEAR(world.arms[1].base_W.translation().y(), 0.6, 1e-15);
}

// MuJoCo 2.2.2 sizes a world's constraint rows and stack for njmax-square dense work unless told: 249 MB of
// stack for eight Pandas, cleared by every mj_makeData. The composed world is sized for its cell, with room to
// spare over what the largest shipped cell uses through its grasp's start (where the grips chatter).
TEST(World, TheWorldsArenaIsSizedForItsCellWithRoomToSpare) {
  const io::Scenario scenario = io::loadScenario(test::sourcePath("scenarios/eight_panda_table.yaml"), {});
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  for (int k = 0; k < 1500; ++k) ASSERT_EQ(sim::cycle(model, data), nullptr) << "t = " << data.sample.t;
  const mjModel* m = model.world.mj.get();
  const mjData* d = data.world.mj.get();
  std::printf("eight Pandas: %d of %d rows, %.2f of %.1f MB of stack\n", d->maxuse_efc, m->njmax,
              d->maxuse_stack * 8e-6, m->nstack * 8e-6);
  EXPECT_LE(3 * d->maxuse_efc, m->njmax) << "rows";
  EXPECT_LE(4L * d->maxuse_stack, static_cast<long>(m->nstack)) << "mjtNums of stack";
  EXPECT_LE(m->nstack * sizeof(mjtNum), 8u << 20) << "bytes of stack";
}

TEST(World, BadCellsAreClearErrors) {
  const auto errorOf = [](const sim::WorldConfig& c) {
    try {
      sim::WorldModel world(c);
    } catch (const sim::SimError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  sim::WorldConfig c = referenceWorld(sim::GraspType::kFriction);
  c.arms[1].names.grasp_site = "palm";
  EXPECT_NE(errorOf(c).find("arm 'robot2': its model"), std::string::npos) << errorOf(c);
  EXPECT_NE(errorOf(c).find("has no site named 'palm'"), std::string::npos) << errorOf(c);
  c = referenceWorld(sim::GraspType::kFriction);
  c.arms[0].names.gripper_joint = "fingers";
  EXPECT_NE(errorOf(c).find("has no joint named 'fingers'"), std::string::npos) << errorOf(c);
  c = referenceWorld(sim::GraspType::kFriction);
  c.arms[0].q0.resize(6);
  EXPECT_NE(errorOf(c).find("arm 'robot1': 6 initial joint positions for its 7 joints"), std::string::npos)
      << errorOf(c);
  c = referenceWorld(sim::GraspType::kFriction);
  c.arms[1].name = "robot7";
  EXPECT_NE(errorOf(c).find("'robot7'"), std::string::npos) << errorOf(c);
}

TEST(World, TheWeldPoseIsFixedOnceWhenTheModelIsBuilt) {
  // Many runs share one const model: resetting one must not write into it.
  const sim::WorldModel world(referenceWorld(sim::GraspType::kWeld));
  const std::vector<mjtNum> eq(world.mj->eq_data, world.mj->eq_data + mjNEQDATA * world.mj->neq);
  sim::WorldData a(world), b(world);
  sim::reset(world, a);
  holdStill(world, a, 0.0, 50);
  sim::reset(world, b);
  EXPECT_EQ(std::vector<mjtNum>(world.mj->eq_data, world.mj->eq_data + mjNEQDATA * world.mj->neq), eq);
  // The weld holds the object where the initial placement put it, in the end effector's frame.
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector3d p_EO;
    Eigen::Quaterniond q_EO;
    sim::weldPose(world, i, p_EO, q_EO);
    const int e = world.arms[i].ee_body, o = world.object_body;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WE(b.mj->xmat + 9 * e);
    const Eigen::Vector3d p_WE(b.mj->xpos + 3 * e), p_WO(b.mj->xpos + 3 * o);
    EXPECT_TRUE((R_WE * p_EO + p_WE).isApprox(p_WO, 1e-12));
  }
}

// Holds both arms still with their gravity torques (from a MuJoCo-independent source: the controller's arm
// models) and joint damping, plus `gripper_force` on the grippers, for `steps` sim steps. False if MuJoCo
// warned.
// The two PUMAs' own models (MuJoCo-independent: the controller's), made once, holding their arms still.
struct StillHold {
  std::vector<model::RobotModel> arms;
  std::vector<model::RobotData> arm_data;
  explicit StillHold(const sim::WorldModel& world) {
    for (int i = 0; i < 2; ++i)
      arms.emplace_back(test::sourcePath("models/puma560_gripper.xml"), world.arms[i].base_W,
                        Eigen::Vector3d(0, 0, -9.8));
    for (int i = 0; i < 2; ++i) arm_data.emplace_back(arms[i]);
  }
  bool hold(const sim::WorldModel& world, sim::WorldData& data, double gripper_force, int steps) {
    for (int k = 0; k < steps; ++k) {
      for (int i = 0; i < 2; ++i) {
        control::ArmState s;
        sim::armState(world, data, i, s);
        model::update(arms[i], arm_data[i], s.q, s.qd);
        model::ArmVector tau;
        model::multiplyMass(arms[i], arm_data[i], s.qd, tau);
        tau = arm_data[i].g - 20.0 * tau;
        tau[arms[i].gripperDof()] += gripper_force;
        sim::setTorques(world, data, i, tau);
      }
      if (!sim::step(world, data).empty()) return false;
    }
    return true;
  }
};

bool holdStill(const sim::WorldModel& world, sim::WorldData& data, double gripper_force, int steps) {
  return StillHold(world).hold(world, data, gripper_force, steps);
}

TEST(World, HeldStillTheGripsCarryTheWeightAndSqueezeVertically) {
  // Held still and squeezed with the gripper force: after settling the grasps carry the weight, nothing else.
  const sim::WorldModel world(referenceWorld(sim::GraspType::kFriction));
  sim::WorldData data(world);
  sim::reset(world, data);
  ASSERT_TRUE(holdStill(world, data, 15.0, 300));
  std::vector<sim::GraspWrench> w(2);
  sim::graspWrenches(world, data, w);
  const double m = world.mj->body_mass[world.object_body];
  const Eigen::Vector3d total = w[0].f_W + w[1].f_W;
  EXPECT_NEAR(total.z(), m * 9.8, 0.05 * m * 9.8) << "the grasps push the object up with its weight";
  EXPECT_LT(total.head<2>().norm(), 0.2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(w[i].contacts, 3) << "a face contact on each pad";
    EXPECT_GT(w[i].f_W.z(), 0.0);
    EXPECT_LT(w[i].friction_use, 0.5);
  }
}

// The stick at its borderline: a torque on the box raised slowly until a sticking grasp lets go; the grasp
// wrench it let go at is where the controller's own pad model (control::neededGrip, at the margin 1) says the
// grip no longer suffices. Held just inside that torque, nothing lets go; just outside, a grasp does.
struct StickRamp {
  double release_torque = -1.0;  // N m about world x: the first release (-1: none)
  double needed_over_grip = 0.0;  // the pad model's needed grip over the grip, for that grasp, the step before
  long releases = 0;
};

StickRamp rampTorque(double from, double to, double per_step, int hold_steps) {
  sim::WorldModel world(referenceWorld(sim::GraspType::kFriction));
  StillHold still(world);
  std::vector<model::RobotModel>& arms = still.arms;
  std::vector<model::RobotData>& arm_data = still.arm_data;
  for (int i = 0; i < 2; ++i) world.arms[i].pad_half_side = control::graspContact(arms[i]).half_side;
  sim::WorldData data(world);
  sim::reset(world, data);
  EXPECT_TRUE(still.hold(world, data, 15.0, 300));
  const long settled = data.stick_releases;  // the grasps settling in before the torque
  control::InternalForceSettings at_the_limit;
  at_the_limit.friction = world.mj->geom_friction[3 * world.arms[0].pad_geoms[0]];
  at_the_limit.margin = 1.0;
  at_the_limit.grip_min = 0.0;
  StickRamp r;
  std::vector<sim::GraspWrench> w(2);
  std::array<double, 2> needed{};
  const int steps = static_cast<int>((to - from) / per_step) + hold_steps;
  for (int k = 0; k < steps; ++k) {
    const double torque = std::min(to, from + per_step * k);
    data.mj->xfrc_applied[6 * world.object_body + 3] = torque;
    const long before = data.stick_releases;
    if (!still.hold(world, data, 15.0, 1)) break;
    if (data.stick_releases > before && r.release_torque < 0.0) {
      r.release_torque = torque;
      for (int i = 0; i < 2; ++i)
        if (!data.sticking[i]) r.needed_over_grip = needed[i] / 15.0;
    }
    sim::graspWrenches(world, data, w);
    for (int i = 0; i < 2; ++i) {
      const control::GraspContact c = control::graspContact(arms[i]);
      const Eigen::Vector3d n_W =
          model::linkPose(arms[i], arm_data[i], arms[i].endEffectorBody()).linear() * c.n_E;
      model::Vector6 wrench;
      wrench << w[i].f_W, w[i].m_W;
      needed[i] = control::neededGrip(at_the_limit, c, n_W, wrench);
    }

  }
  r.releases = data.stick_releases - settled;
  return r;
}

TEST(World, TheStickLetsGoWhereThePadModelSaysTheGripNoLongerHolds) {
  const StickRamp ramp = rampTorque(0.0, 8.0, 0.0005, 0);
  ASSERT_GT(ramp.release_torque, 0.0) << "no release up to 8 N m";
  std::printf("released at %.3f N m, the pad model's needed grip %.3f of the grip\n", ramp.release_torque,
              ramp.needed_over_grip);
  EXPECT_NEAR(ramp.needed_over_grip, 1.0, 0.1);
  const StickRamp inside = rampTorque(0.0, 0.95 * ramp.release_torque, 0.0005, 1000);
  EXPECT_EQ(inside.releases, 0) << "held at 95 % of the release torque";
  const StickRamp outside = rampTorque(0.0, 1.05 * ramp.release_torque, 0.0005, 1000);
  EXPECT_GT(outside.releases, 0) << "held at 105 %";
}

// The grasps' sums are of the state now: computed once after a step, whoever asks first, and again after
// the next step or a reset.
TEST(World, TheGraspSumsAreOfTheStepJustTaken) {
  const sim::WorldModel world(referenceWorld(sim::GraspType::kFriction));
  sim::WorldData data(world);
  sim::reset(world, data);
  ASSERT_TRUE(holdStill(world, data, 15.0, 200));
  const sim::GraspSums& first = sim::graspSums(world, data);
  const Eigen::Vector3d f0 = first.contacts[0].f_W;
  EXPECT_EQ(data.sums_of, data.steps);
  EXPECT_EQ(&sim::graspSums(world, data), &first) << "asked twice, computed once";
  std::vector<sim::GraspWrench> w(2);
  sim::graspWrenches(world, data, w);
  EXPECT_EQ(w[0].p_WG, first.p_WG[0]);
  ASSERT_TRUE(holdStill(world, data, 30.0, 5));  // a harder squeeze: other contact forces
  EXPECT_EQ(data.sums_of, data.steps) << "the stick asked for them after each step";
  EXPECT_NE(sim::graspSums(world, data).contacts[0].f_W, f0);
  const long before = data.steps;
  sim::reset(world, data);
  EXPECT_GT(data.steps, before) << "a reset makes them stale too";
  EXPECT_NE(data.sums_of, data.steps);
  EXPECT_EQ(sim::graspSums(world, data).contacts[0].contacts, 0) << "placed anew, the pads are apart";

  // Without a stick nothing asks during the step: the sums wait for the first reader.
  const sim::WorldModel welded(referenceWorld(sim::GraspType::kWeld));
  sim::WorldData w_data(welded);
  sim::reset(welded, w_data);
  ASSERT_TRUE(holdStill(welded, w_data, 15.0, 20));
  EXPECT_NE(w_data.sums_of, w_data.steps);
  const double m = welded.mj->body_mass[welded.object_body];
  EXPECT_NEAR(sim::graspSums(welded, w_data).welds[0].all[2] + sim::graspSums(welded, w_data).welds[1].all[2],
              m * 9.8, 0.05 * m * 9.8)
      << "the welds carry the weight";
  EXPECT_EQ(w_data.sums_of, w_data.steps);
}

TEST(World, AGraspSticksWhereItGripsInItsRunsOwnCopyOfTheModel) {
  const sim::WorldModel world(referenceWorld(sim::GraspType::kFriction));
  const std::vector<mjtNum> eq(world.mj->eq_data, world.mj->eq_data + mjNEQDATA * world.mj->neq);
  sim::WorldData a(world), b(world);
  ASSERT_TRUE(a.stick_model);
  sim::reset(world, a);
  sim::reset(world, b);
  ASSERT_TRUE(holdStill(world, a, 15.0, 300));
  for (int i = 0; i < 2; ++i) {
    const int weld = world.arms[i].weld;
    EXPECT_TRUE(a.sticking[i]) << "squeezed and still, grasp " << i << " sticks";
    EXPECT_EQ(a.stick_model->eq_active[weld], 1);
    EXPECT_EQ(world.mj->eq_active[weld], 0) << "the shared model is not written";
    EXPECT_FALSE(b.sticking[i]);
    EXPECT_EQ(b.stick_model->eq_active[weld], 0) << "nor is another run's copy";
  }
  EXPECT_EQ(std::vector<mjtNum>(world.mj->eq_data, world.mj->eq_data + mjNEQDATA * world.mj->neq), eq);
  EXPECT_GE(a.stick_engagements, 2);
  EXPECT_EQ(a.stick_releases, 0);
  // What the grasps apply counts the sticks: together they still carry the weight, nothing else.
  std::vector<sim::GraspWrench> w(2);
  sim::graspWrenches(world, a, w);
  const double m = world.mj->body_mass[world.object_body];
  const Eigen::Vector3d total = w[0].f_W + w[1].f_W;
  EXPECT_NEAR(total.z(), m * 9.8, 0.02 * m * 9.8);
  EXPECT_LT(total.head<2>().norm(), 0.05);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(w[i].sticking);
    EXPECT_LT(w[i].friction_use, 0.5);
  }
  // A reset lets go.
  sim::reset(world, a);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(a.sticking[i]);
    EXPECT_EQ(a.stick_model->eq_active[world.arms[i].weld], 0);
  }
  // Switched off, or for the weld grasp, there is no copy.
  sim::WorldConfig soft = referenceWorld(sim::GraspType::kFriction);
  soft.stick.enabled = false;
  EXPECT_FALSE(sim::WorldData(sim::WorldModel(soft)).stick_model);
  const sim::WorldModel welded(referenceWorld(sim::GraspType::kWeld));
  EXPECT_FALSE(sim::WorldData(welded).stick_model);
}

TEST(World, WeldGraspKeepsThePlacedPoseAndMeasuresTheConstraintWrench) {
  const sim::WorldModel world(referenceWorld(sim::GraspType::kWeld));
  sim::WorldData data(world);
  sim::reset(world, data);
  const mjData* d = data.mj.get();
  for (const sim::ArmIndex& arm : world.arms) {
    EXPECT_EQ(world.mj->eq_active[arm.weld], 1);
    for (int g : arm.pad_geoms) EXPECT_EQ(world.mj->geom_contype[g], 0);
  }
  // The welds hold the object where the scene put it: no constraint violation at the start.
  for (int r = 0; r < d->nefc; ++r)
    if (d->efc_type[r] == mjCNSTR_EQUALITY) {
      EXPECT_LT(std::abs(d->efc_pos[r]), 1e-9);
    }
  // Arms held by gravity torques, no squeeze: the welds carry the weight.
  ASSERT_TRUE(holdStill(world, data, 0.0, 200));
  std::vector<sim::GraspWrench> w(2);
  sim::graspWrenches(world, data, w);
  const double m = world.mj->body_mass[world.object_body];
  EXPECT_NEAR((w[0].f_W + w[1].f_W).z(), m * 9.8, 0.05 * m * 9.8);
  EXPECT_EQ(w[0].contacts, 0);
}

TEST(World, OverridesReachTheModel) {
  sim::WorldConfig c = referenceWorld(sim::GraspType::kFriction);
  c.friction = 0.8;
  c.object_mass = 1.0;
  c.timestep = 0.0005;
  const sim::WorldModel world(c);
  EXPECT_DOUBLE_EQ(world.mj->opt.timestep, 0.0005);
  EXPECT_DOUBLE_EQ(world.mj->body_mass[world.object_body], 1.0);
  EXPECT_NEAR(world.mj->body_inertia[3 * world.object_body], 0.0024, 1e-12);  // scaled with the mass
  EXPECT_DOUBLE_EQ(world.mj->geom_friction[3 * world.arms[0].pad_geoms[0]], 0.8);
}

// Model errors change the simulated world only; the controller keeps the scenario's object mass.
TEST(World, ModelErrorsReachTheSimulationNotTheController) {
  const io::Scenario plain = test::referenceScenario();
  const io::Scenario wrong = test::referenceScenario(
      {"errors.object_mass=1.3", "errors.object_com=[0, 0.02, 0]", "errors.friction=0.6",
       "errors.arm_mass=[0.85, 1]", "errors.joint_friction=1"});
  const sim::LoopModel a(plain.loop), b(wrong.loop);
  const mjModel* ma = a.world.mj.get();
  const mjModel* mb = b.world.mj.get();
  const int o = a.world.object_body;
  EXPECT_NEAR(mb->body_mass[o], 1.3 * ma->body_mass[o], 1e-12);
  EXPECT_NEAR(mb->body_inertia[3 * o + 2], 1.3 * ma->body_inertia[3 * o + 2], 1e-12);
  EXPECT_NEAR(mb->body_ipos[3 * o + 1] - ma->body_ipos[3 * o + 1], 0.02, 1e-12);
  const int pad = a.world.arms[0].pad_geoms[0];
  EXPECT_NEAR(mb->geom_friction[3 * pad], 0.6 * ma->geom_friction[3 * pad], 1e-12);
  const int ee1 = a.world.arms[0].ee_body, ee2 = a.world.arms[1].ee_body;
  EXPECT_NEAR(mb->body_mass[ee1], 0.85 * ma->body_mass[ee1], 1e-12) << "robot1's links";
  EXPECT_DOUBLE_EQ(mb->body_mass[ee2], ma->body_mass[ee2]) << "robot2's links";
  const sim::ArmIndex& arm = b.world.arms[0];
  for (std::size_t j = 0; j < arm.dof.size(); ++j)
    EXPECT_DOUBLE_EQ(mb->dof_frictionloss[arm.dof[j]] - ma->dof_frictionloss[arm.dof[j]],
                     static_cast<int>(j) == arm.gripper ? 0.0 : 1.0)
        << "joint " << j + 1 << " (the gripper keeps its own)";
  EXPECT_DOUBLE_EQ(b.controller.object.mass, a.controller.object.mass) << "the controller believes the scenario";
  EXPECT_DOUBLE_EQ(b.controller.gains.optimiser.friction, 0.5);
}

// The push acts on the object in its window and not outside it.
TEST(World, ThePushActsOnTheObjectInItsWindow) {
  const io::Scenario scenario = test::referenceScenario(
      {"disturbance.push.force=[0, 5, 0]", "disturbance.push.at=0.01", "disturbance.push.duration=0.005"});
  const sim::WorldModel world(scenario.loop.world);
  sim::WorldData data(world);
  sim::reset(world, data);
  for (int k = 0; k < 20; ++k) {
    const double t = data.mj->time;
    sim::step(world, data);
    const double fy = data.mj->xfrc_applied[6 * world.object_body + 1];
    const bool on = t >= 0.01 - 1e-9 && t < 0.015 - 1e-9;
    EXPECT_DOUBLE_EQ(fy, on ? 5.0 : 0.0) << "at t = " << t;
  }
}

TEST(World, ABadNumberSurfacesAsAWarningInsteadOfASilentReset) {
  const sim::WorldModel world(referenceWorld(sim::GraspType::kFriction));
  sim::WorldData data(world);
  sim::reset(world, data);
  EXPECT_TRUE(sim::step(world, data).empty());
  model::ArmVector tau = model::ArmVector::Zero(7);
  tau[1] = std::numeric_limits<double>::quiet_NaN();
  sim::setTorques(world, data, 0, tau);
  const std::string_view warning = sim::step(world, data);
  EXPECT_NE(warning.find("bad number"), std::string_view::npos) << warning;
  // MuJoCo reset the state: everything is finite again.
  control::ArmState s;
  sim::armState(world, data, 0, s);
  EXPECT_TRUE(Eigen::VectorXd(s.q).allFinite());
}

}  // namespace
