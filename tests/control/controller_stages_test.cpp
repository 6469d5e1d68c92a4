// The controller's cycle stage by stage on the gantry cell: each stage alone does what its formula says,
// and the stages in order are control::step.

#include "coopmanip/control/controller_stages.hpp"

#include <gtest/gtest.h>

#include "coopmanip/grasp/grasp_error.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "support/gantry_cell.hpp"

namespace {

using namespace coopmanip;
using Vector6 = model::Vector6;

// The gantry cell of three arms run into its cooperative phase, and the measurement of its next cycle.
struct Cell {
  explicit Cell(const std::function<void(sim::LoopConfig&)>& change = {})
      : config(configured(change)), model(config), data(model) {
    data.setpoint.internal_tensions.setConstant(1, -10.0);
    data.setpoint.internal_moments.setZero(grasp::internalMomentCount(3));
    sim::reset(model, data);
    while (data.controller.mode != control::Mode::kCooperative || data.world.mj->time < 0.2) sim::cycle(model, data);
    sim::sense(model, data);
  }
  static sim::LoopConfig configured(const std::function<void(sim::LoopConfig&)>& change) {
    sim::LoopConfig c = test::gantryCell(3);
    if (change) change(c);
    return c;
  }
  const control::ControllerModel<sim::kN>& controller() const { return model.controller; }
  control::ControllerData<sim::kN>& state() { return data.controller; }
  const control::Measurement<sim::kN>& in() const { return data.measurement; }
  int arms() const { return static_cast<int>(model.controller.arms.size()); }

  sim::LoopConfig config;
  sim::LoopModel model;
  sim::LoopData data;
  control::ControlOutput<sim::kN> out;
};

TEST(ControllerStages, GraspFramesAreTheArmModelsGraspPoses) {
  Cell c;
  c.out.p_WG.resize(3, c.arms());
  c.out.z_WG.resize(3, c.arms());
  control::graspFrames(c.controller(), c.state(), c.in(), c.out);
  for (int i = 0; i < c.arms(); ++i) {
    const Eigen::Isometry3d X = model::graspPose(c.controller().arms[i], c.state().arms[i]);
    EXPECT_EQ(c.out.p_WG.col(i), X.translation()) << i;
    EXPECT_EQ(c.out.z_WG.col(i), X.linear().col(2)) << i;
    EXPECT_NEAR(c.state().closing_W[i].norm(), 1.0, 1e-12) << i;
    // The grasps sit on the disc's rim, 0.15 m from its axis.
    EXPECT_NEAR((c.out.p_WG.col(i) - c.in().object.p_WC).head<2>().norm(), 0.15, 2e-3) << i;
  }
}

TEST(ControllerStages, EachArmsTermsGiveTheExplicitModelsShare) {
  Cell c;
  c.out.p_WG.resize(3, c.arms());
  c.out.z_WG.resize(3, c.arms());
  control::graspFrames(c.controller(), c.state(), c.in(), c.out);
  ASSERT_TRUE(control::armTerms(c.controller(), c.state(), c.in().object.p_WC));
  const Vector6 F_star = (Vector6() << 0.3, -0.2, 0.5, 0.1, 0.2, -0.4).finished();
  const model::OperationalModel object = model::objectModel(c.controller().object, c.in().object, c.controller().g_W);
  const Vector6 F_object = control::objectForce(c.state(), object, F_star, c.arms(), c.out);
  EXPECT_LT((F_object - (object.Lambda * F_star + object.mu + object.p)).norm(), 1e-12);
  Vector6 sum = F_object;
  for (int i = 0; i < c.arms(); ++i) {
    model::ArmShare share;
    ASSERT_TRUE(model::armShare(c.controller().arms[i], c.state().arms[i], c.in().object.p_WC, share));
    // F_i = Lambda_i F* + mu_i, with Lambda_i formed and inverted the long way.
    const Vector6 expected = share.model.Lambda * F_star + share.model.mu;
    EXPECT_LT((c.state().F_arm[i] - expected).norm(), 1e-9 * (1.0 + expected.norm())) << i;
    sum += c.state().F_arm[i];
  }
  EXPECT_LT((c.out.F_plus - sum).norm(), 1e-12);
}

TEST(ControllerStages, TheCommandedAccelerationIsThePoseLoopsPD) {
  Cell c;
  control::ControllerData<sim::kN>& d = c.state();
  // 1 cm behind in x, accelerating up.
  control::DesiredState desired =
      control::atRest(c.in().object.p_WC + Eigen::Vector3d(0.01, 0.0, 0.0), c.in().object.q_WO);
  desired.a = Eigen::Vector3d(0.0, 0.0, 0.2);
  d.twist_filtered.setZero();
  d.last_t = c.in().t - 0.001;
  control::Measurement<sim::kN> still = c.in();
  still.object.v_WC.setZero();
  still.object.w_WO.setZero();
  control::CycleTime time;
  const Vector6 F_star = control::commandedAcceleration(c.controller(), d, still, true, desired, time);
  const double kp = c.controller().gains.kp;
  EXPECT_NEAR(time.dt, 0.001, 1e-12);
  EXPECT_NEAR(F_star[0], kp * 0.01, 1e-12);
  EXPECT_NEAR(F_star[2], 0.2, 1e-12);
  EXPECT_NEAR(F_star.tail<3>().norm(), 0.0, 1e-9);
  EXPECT_EQ(d.last_t, still.t);

  // A gap of five periods (a stalled link) integrates as one.
  d.last_t = still.t - 0.005;
  control::commandedAcceleration(c.controller(), d, still, true, desired, time);
  EXPECT_NEAR(time.dt, 0.005, 1e-12);
  EXPECT_EQ(time.dt_integrate, c.controller().gains.period);
}

TEST(ControllerStages, FixedInternalForcesAreTheSetpointsAndTheGraspWrenchesMakeThem) {
  Cell c;
  control::ControllerData<sim::kN>& d = c.state();
  c.out.p_WG.resize(3, c.arms());
  c.out.z_WG.resize(3, c.arms());
  control::graspFrames(c.controller(), d, c.in(), c.out);
  d.grasp.update(c.out.p_WG, c.in().object.p_WC, c.out.z_WG);
  const Vector6 F_object = (Vector6() << 0.0, 0.0, 4.9, 0.0, 0.0, 0.0).finished();
  control::chooseInternalForces(c.controller(), d, c.data.setpoint, F_object, c.out);
  ASSERT_EQ(c.out.tensions.size(), 3);
  EXPECT_EQ(c.out.tensions, decltype(c.out.tensions)::Constant(3, -10.0)) << "one value for every member";
  EXPECT_EQ(c.out.grip[0], c.controller().gains.gripper_force);
  control::commandGraspWrenches(c.controller(), d, F_object, 0.001, c.out);
  // The wrenches sum to F_object and squeeze with the tensions asked.
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero(), m_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < c.arms(); ++i) {
    const Eigen::Vector3d f = c.out.f_cmd.segment<3>(3 * i);
    f_sum += f;
    m_sum += c.out.m_cmd.segment<3>(3 * i) + (c.out.p_WG.col(i) - c.in().object.p_WC).cross(f);
  }
  EXPECT_LT((f_sum - F_object.head<3>()).norm(), 1e-9);
  EXPECT_LT(m_sum.norm(), 1e-9);
  EXPECT_LT((d.grasp.tensions(c.out.f_cmd) - c.out.tensions).norm(), 1e-9);

  control::Setpoint<sim::kN> wrong = c.data.setpoint;
  wrong.internal_tensions.setConstant(2, -10.0);  // neither one value nor one per member
  EXPECT_THROW(control::chooseInternalForces(c.controller(), d, wrong, F_object, c.out), grasp::GraspError);
}

TEST(ControllerStages, AGripFallsNoFasterThanItsReleaseRate) {
  Cell c([](sim::LoopConfig& config) { config.gains.internal_forces = control::InternalForceMode::kOptimal; });
  control::ControllerData<sim::kN>& d = c.state();
  c.out.p_WG.resize(3, c.arms());
  c.out.z_WG.resize(3, c.arms());
  control::graspFrames(c.controller(), d, c.in(), c.out);
  d.grasp.update(c.out.p_WG, c.in().object.p_WC, c.out.z_WG);
  c.out.tensions.setConstant(3, -10.0);
  c.out.moments.setZero(grasp::internalMomentCount(3));
  for (int i = 0; i < c.arms(); ++i) {
    d.grip[i] = 30.0;   // last cycle's
    c.out.grip[i] = 10.0;  // this cycle's choice
  }
  c.out.grip[2] = 40.0;
  control::commandGraspWrenches(c.controller(), d, Vector6::Zero(), 0.001, c.out);
  const double fall = c.controller().gains.grip_release_rate * 0.001;
  EXPECT_DOUBLE_EQ(c.out.grip[0], 30.0 - fall);
  EXPECT_DOUBLE_EQ(c.out.grip[1], 30.0 - fall);
  EXPECT_DOUBLE_EQ(c.out.grip[2], 40.0) << "a grip rises at once";
}

TEST(ControllerStages, StabilisingSwitchesOnceTheArmsHaveBeenStillLongEnough) {
  sim::LoopModel model(test::gantryCell(3));
  sim::LoopData data(model);
  sim::reset(model, data);
  sim::sense(model, data);
  control::ControllerData<sim::kN> d(model.controller);
  control::ControlOutput<sim::kN> out;
  control::Measurement<sim::kN> in = data.measurement;
  for (int i = 0; i < 3; ++i) in.arms[i].qd.setZero();
  out.p_WG.resize(3, 3);
  out.z_WG.resize(3, 3);
  const model::OperationalModel object = model::objectModel(model.controller.object, in.object, model.controller.g_W);
  const int cycles = model.controller.gains.stabilise_cycles;
  for (int k = 0; k <= cycles; ++k) {
    ASSERT_EQ(d.mode, control::Mode::kStabilising) << k;
    control::graspFrames(model.controller, d, in, out);
    control::stabilise(model.controller, d, in, object, data.setpoint, out);
  }
  EXPECT_EQ(d.mode, control::Mode::kCooperative);

  // An arm without a gripper settles by its hand: a gantry hand moving at 0.2 m/s (above stabilise.speed)
  // keeps the cell stabilising; its own settle speed above that lets it count as still.
  control::ControllerData<sim::kN> moving(model.controller);
  control::Measurement<sim::kN> sliding = in;
  sliding.arms[1].qd[0] = 0.2;  // the first slide
  for (int k = 0; k <= 2 * cycles; ++k) {
    control::graspFrames(model.controller, moving, sliding, out);
    control::stabilise(model.controller, moving, sliding, object, data.setpoint, out);
  }
  EXPECT_EQ(moving.mode, control::Mode::kStabilising);
  sim::LoopConfig lenient_cell = test::gantryCell(3);
  for (sim::CellArm& arm : lenient_cell.world.arms) arm.settle_speed = 0.3;
  const sim::LoopModel lenient_model(lenient_cell);
  const control::ControllerModel<sim::kN>& lenient = lenient_model.controller;
  control::ControllerData<sim::kN> relaxed(lenient);
  for (int k = 0; k <= cycles; ++k) {
    control::graspFrames(lenient, relaxed, sliding, out);
    control::stabilise(lenient, relaxed, sliding, object, data.setpoint, out);
  }
  EXPECT_EQ(relaxed.mode, control::Mode::kCooperative);

  // Each arm holds a third of the object's weight at rest: J^T (p_L / 3) + g.
  model::ArmJacobian J;
  model::jacobian(model.controller.arms[0], d.arms[0], model.controller.arms[0].endEffectorBody(),
                  in.object.p_WC, J);
  const model::ArmVector expected = J.transpose() * (object.p / 3.0) + d.arms[0].g;
  EXPECT_LT((out.torques[0] - expected).norm(), 1e-9);
}

// The stages in the order step runs them are step: the same torques to the last bit.
TEST(ControllerStages, InOrderTheyAreTheControlStep) {
  Cell c, twin;  // runs are deterministic: the same state
  control::ControllerData<sim::kN>& by_stage = c.state();
  control::ControlOutput<sim::kN> out_step;
  control::step(twin.controller(), twin.state(), twin.in(), twin.data.setpoint, out_step);

  control::ControlOutput<sim::kN>& out = c.out;
  for (int i = 0; i < c.arms(); ++i) out.disturbance[i].setZero(c.controller().arms[i].dof());
  out.p_WG.resize(3, c.arms());
  out.z_WG.resize(3, c.arms());
  control::graspFrames(c.controller(), by_stage, c.in(), out);
  const model::OperationalModel object = model::objectModel(c.controller().object, c.in().object, c.controller().g_W);
  out.desired = control::sample(c.data.setpoint.trajectory, c.in().t - by_stage.cooperative_start);
  out.desired = by_stage.blend.apply(out.desired, c.in().t);
  ASSERT_TRUE(control::armTerms(c.controller(), by_stage, c.in().object.p_WC));
  control::CycleTime time;
  const Vector6 F_star = control::commandedAcceleration(c.controller(), by_stage, c.in(), true, out.desired, time);
  const Vector6 F_object = control::objectForce(by_stage, object, F_star, c.arms(), out);
  by_stage.grasp.update(out.p_WG, c.in().object.p_WC, out.z_WG);
  control::chooseInternalForces(c.controller(), by_stage, c.data.setpoint, F_object, out);
  control::senseGrasps(c.controller(), by_stage, c.in(), true, F_star, time.dt, out);
  control::commandGraspWrenches(c.controller(), by_stage, F_object, time.dt_integrate, out);
  control::assembleTorques(c.controller(), by_stage, c.in().object.p_WC, out);
  for (int i = 0; i < c.arms(); ++i) EXPECT_EQ(out.torques[i], out_step.torques[i]) << i;
  EXPECT_EQ(out.F_plus, out_step.F_plus);
}

}  // namespace
