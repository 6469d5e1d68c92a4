// The augmented object model against the dynamics it predicts: in the weld grasp (a rigid object-plus-arms
// system), a known F_plus sent through G^-1 and the arms' Jacobians must give the object the acceleration
// Lambda_plus^-1 (F_plus - mu_plus - p_plus), at rest and while moving.

#include "coopmanip/model/augmented_object.hpp"

#include <gtest/gtest.h>

#include <random>

#include "coopmanip/sim/closed_loop.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

TEST(AugmentedObject, ObjectAloneIsItsSpatialInertia) {
  model::ObjectInertia object;
  object.mass = 0.7;
  object.I_C = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();
  model::ObjectState state;
  state.q_WO = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  state.w_WO = Eigen::Vector3d(0.3, -1.0, 2.0);
  const model::OperationalModel L = model::objectModel(object, state, Eigen::Vector3d(0, 0, -9.8));
  const Eigen::Matrix3d R = state.q_WO.toRotationMatrix();
  const Eigen::Matrix3d I_W = R * object.I_C * R.transpose();
  const Eigen::Matrix3d top_left = L.Lambda.topLeftCorner(3, 3),
                        bottom_right = L.Lambda.bottomRightCorner(3, 3),
                        top_right = L.Lambda.topRightCorner(3, 3);
  EXPECT_TRUE(top_left.isApprox(0.7 * Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(bottom_right.isApprox(I_W));
  EXPECT_TRUE(top_right.isZero());
  EXPECT_TRUE(L.mu.tail<3>().isApprox(state.w_WO.cross(I_W * state.w_WO)));
  EXPECT_TRUE(L.mu.head<3>().isZero());
  EXPECT_NEAR(L.p[2], 0.7 * 9.8, 1e-12);  // holding it up takes +m g
}

// Applies F_plus for one sim step and returns the object's acceleration [a; alpha] (world) that MuJoCo
// computed.
model::Vector6 applyAndMeasure(const sim::LoopModel& m, sim::LoopData& d, const model::Vector6& a_wanted,
                               model::Vector6& a_predicted) {
  const auto& C = m.controller;
  auto& cd = d.controller;
  control::Measurement<sim::kN> in;
  for (int i = 0; i < 2; ++i) sim::armState(m.world, d.world, i, in.arms[i]);
  sim::objectState(m.world, d.world, in.object);
  model::OperationalModel plus = model::objectModel(C.object, in.object, C.g_W);
  grasp::GraspTypes<sim::kN>::Points p_WG(3, 2), z_WG(3, 2);
  for (int i = 0; i < 2; ++i) {
    model::update(C.arms[i], cd.arms[i], in.arms[i].q, in.arms[i].qd);
    EXPECT_TRUE(model::armShare(C.arms[i], cd.arms[i], in.object.p_WC, cd.shares[i]));
    model::accumulate(plus, cd.shares[i].model);
    const Eigen::Isometry3d X_WG = model::graspPose(C.arms[i], cd.arms[i]);
    p_WG.col(i) = X_WG.translation();
    z_WG.col(i) = X_WG.linear().col(2);
  }
  // The theory's full form: F_plus = Lambda_plus a + mu_plus + p_plus, all of it through G^-1, Gamma = J^T F.
  const model::Vector6 F_plus = plus.Lambda * a_wanted + plus.mu + plus.p;
  a_predicted = plus.Lambda.ldlt().solve(F_plus - plus.mu - plus.p);
  cd.grasp.update(p_WG, in.object.p_WC, z_WG);
  grasp::GraspTypes<sim::kN>::Stacked f, mm;
  cd.grasp.solve(F_plus, grasp::GraspTypes<sim::kN>::Tensions::Zero(1),
                 grasp::GraspTypes<sim::kN>::InternalMoments::Zero(5), f, mm);
  for (int i = 0; i < 2; ++i) {
    model::ArmJacobian J;
    model::jacobian(C.arms[i], cd.arms[i], C.arms[i].endEffectorBody(), p_WG.col(i), J);
    model::Vector6 F_i;
    F_i << f.segment<3>(3 * i), mm.segment<3>(3 * i);
    sim::setTorques(m.world, d.world, i, model::ArmVector(J.transpose() * F_i));
  }
  EXPECT_TRUE(sim::step(m.world, d.world).empty());
  const mjData* D = d.world.mj.get();
  const mjtNum* qacc = D->qacc + m.world.object_dof;
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(D->xmat +
                                                                            9 * m.world.object_body);
  model::Vector6 a;
  a << qacc[0], qacc[1], qacc[2], R_WO * Eigen::Vector3d(qacc[3], qacc[4], qacc[5]);
  return a;
}

TEST(AugmentedObject, PredictsTheWeldedObjectsAccelerationWithin2Percent) {
  // The model predicts what the commanded wrenches do: no sensed loop adding corrections of its own.
  const io::Scenario scenario =
      test::referenceScenario({"grasp.type=weld", "controller.internal_feedback=false"});
  const sim::LoopModel m(scenario.loop);
  sim::LoopData d(m);
  d.setpoint = scenario.setpoint;
  sim::reset(m, d);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  // At rest, then every 0.25 s while the controller carries the box along the sine (mu_plus matters). One
  // probe at a time: back-to-back probes leave the soft welds stretched, and their spring-back is not the
  // model.
  for (double until = 0.0; until < 3.0; until += 0.25) {
    while (d.world.mj->time < until - 1e-9) sim::cycle(m, d);
    {
      model::Vector6 a_wanted;
      for (int j = 0; j < 3; ++j) a_wanted[j] = 0.5 * u(rng);
      for (int j = 3; j < 6; ++j) a_wanted[j] = 1.0 * u(rng);
      model::Vector6 predicted;
      const model::Vector6 measured = applyAndMeasure(m, d, a_wanted, predicted);
      EXPECT_LT((measured - predicted).norm(), 0.02 * predicted.norm())
          << "t = " << d.world.mj->time << "\nmeasured  " << measured.transpose() << "\npredicted "
          << predicted.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
}

}  // namespace
