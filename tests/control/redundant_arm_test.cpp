// Redundant arms (three Pandas, 7 joints each): the posture task in each arm's null space against the dense
// twin, the wrench it puts on the object (none), and its target's size checked.

#include <gtest/gtest.h>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"
#include "support/naive_controller.hpp"
#include "support/cell_yaml.hpp"

namespace {

using namespace coopmanip;

struct PandaCell {
  explicit PandaCell(const std::vector<std::string>& overrides = {})
      : scenario(io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"), overrides)),
        model(scenario.loop),
        data(model) {
    data.setpoint = scenario.setpoint;
    sim::reset(model, data);
  }
  void runUntil(double t) {
    while (data.world.mj->time < t - 1e-9) sim::cycle(model, data);
  }
  control::Measurement<sim::kN> measure() const {
    control::Measurement<sim::kN> in;
    for (std::size_t i = 0; i < model.world.arms.size(); ++i)
      sim::armState(model.world, data.world, static_cast<int>(i), in.arms[i]);
    sim::objectState(model.world, data.world, in.object);
    in.t = data.world.mj->time;
    return in;
  }
  io::Scenario scenario;
  sim::LoopModel model;
  sim::LoopData data;
};

TEST(RedundantArms, TorquesMatchTheDenseTwinWhileCarrying) {
  PandaCell cell;
  for (double t : {0.6, 1.7, 3.2}) {
    cell.runUntil(t);
    ASSERT_EQ(cell.data.controller.mode, control::Mode::kCooperative);
    const control::Measurement<sim::kN> in = cell.measure();
    control::ControlOutput<sim::kN> out;
    control::step(cell.model.controller, cell.data.controller, in, cell.data.setpoint, out);
    const std::vector<double> mismatch =
        test::twinMismatch(cell.model.controller, cell.data.controller, in, cell.data.setpoint, out);
    ASSERT_EQ(mismatch.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_LT(mismatch[i], 1e-8) << "arm " << i + 1 << " at t = " << t;
  }
}

// Away from its target (and inside a limit's zone) the posture task pushes hard, yet the grasp does not feel
// it: J A^-1 Gamma_posture, the grasp's acceleration from it, and so the wrench Lambda J A^-1 Gamma, vanish.
TEST(RedundantArms, PostureTorquesPutNoWrenchOnTheObject) {
  PandaCell cell;
  cell.runUntil(0.5);
  control::Measurement<sim::kN> in = cell.measure();
  const model::RobotModel& robot = cell.model.controller.arms[0];
  model::RobotData arm(robot);
  model::update(robot, arm, in.arms[0].q, in.arms[0].qd);
  model::ArmShare share;
  model::jacobian(robot, arm, robot.endEffectorBody(), in.object.p_WC, share.J_WC);
  model::solveFactorRows(robot, arm, share.J_WC, share.JLinvT);
  // The test's own J A^-1 (both substitutions), independent of the L^-T form the controller uses.
  model::ArmJacobian JAinv;
  model::solveMassRows(robot, arm, share.J_WC, JAinv);
  const model::Cholesky6 LambdaInv(model::Matrix6(JAinv * share.J_WC.transpose()));
  model::ArmVector target = in.arms[0].q.head(7);
  target[0] += 0.3;
  target[3] -= 0.2;
  control::ControllerGains gains;
  gains.limit_zone = 0.8;  // several joints inside the zone: the limit push is on too
  model::ArmVector scratch, tau;
  control::postureTorques(gains, robot, arm, share, LambdaInv, target, scratch, tau);
  ASSERT_GT(tau.norm(), 1.0) << "the posture task pushes";
  EXPECT_EQ(tau[7], 0.0);
  EXPECT_EQ(tau[8], 0.0);
  const model::Vector6 wrench = LambdaInv.solve(model::Vector6(JAinv * tau));
  EXPECT_LT(wrench.norm(), 1e-9 * tau.norm()) << wrench.transpose();
}

TEST(RedundantArms, APostureOfTheWrongLengthIsRefused) {
  io::Scenario scenario = io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"), {});
  sim::LoopModel model(scenario.loop);
  model.controller.postures[1] = model::ArmVector::Zero(6);
  try {
    control::ControllerData<sim::kN> data(model.controller);
    FAIL() << "a 6-joint posture for a 7-joint arm was taken";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("right: a posture of 6 joint positions for 7 arm joints"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
