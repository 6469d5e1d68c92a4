// coopmanip's inverse kinematics against Orocos KDL's solvers (Debian's liborocos-kdl-dev), on the PUMA 560:
// the same 16 grasp frames from the same cold start (zero), in one binary. Built only where KDL is installed
// (bench/CMakeLists.txt); the figures are in docs/performance.md. KDL's chain is written from the same joint
// table as models/puma560_gripper.xml (a fixed segment per joint origin, then the joint), the grasp site as
// its tip; a check at start-up refuses to time two chains that disagree.
//   BM_KdlIk/0   coopmanip: model::solveIk on the arm's own model
//   BM_KdlIk/1   KDL ChainIkSolverPos_LMA (Levenberg-Marquardt)
//   BM_KdlIk/2   KDL ChainIkSolverPos_NR (Newton-Raphson on the pseudo-inverse velocity solver)

#include <benchmark/benchmark.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <random>
#include <stdexcept>

#include "coopmanip/model/inverse_kinematics.hpp"

namespace {

using namespace coopmanip;

KDL::Chain pumaChain() {
  constexpr double pi = 3.14159265358979323846;
  struct Origin {
    double x, y, z, roll, pitch, yaw;
    KDL::Joint::JointType axis;
  };
  const Origin joints[6] = {{0, 0, 0.66, 0, 0, 0, KDL::Joint::RotZ},
                            {0, 0.2435, 0, -pi / 2, 0, 0, KDL::Joint::RotZ},
                            {0.4318, 0, -0.0934, 0, 0, 0, KDL::Joint::RotZ},
                            {-0.0203, -0.4331, 0, pi / 2, 0, 0, KDL::Joint::RotZ},
                            {0, 0, 0, 0, pi / 2, -pi, KDL::Joint::RotZ},
                            {-0.07, 0, 0, pi / 2, 0, 0, KDL::Joint::RotX}};
  KDL::Chain chain;
  for (const Origin& o : joints) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                  KDL::Frame(KDL::Rotation::RPY(o.roll, o.pitch, o.yaw), KDL::Vector(o.x, o.y, o.z))));
    chain.addSegment(KDL::Segment(KDL::Joint(o.axis), KDL::Frame::Identity()));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                KDL::Frame(KDL::Rotation::RotZ(pi), KDL::Vector(-0.025, 0, -0.005))));
  return chain;
}

struct Cases {
  Cases()
      : robot(std::string(COOPMANIP_SOURCE_DIR) + "/models/puma560_gripper.xml", Eigen::Isometry3d::Identity(),
              Eigen::Vector3d(0, 0, -9.8)),
        data(robot),
        chain(pumaChain()) {
    KDL::ChainFkSolverPos_recursive fk(chain);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 16; ++k) {
      model::ArmVector q = model::ArmVector::Zero(7);
      KDL::JntArray jq(6);
      for (int j = 0; j < 6; ++j) jq(j) = q[j] = u(rng);
      model::update(robot, data, q, model::ArmVector::Zero(7));
      ours.push_back(model::graspPose(robot, data));
      KDL::Frame f;
      fk.JntToCart(jq, f);
      if ((Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z()) - ours.back().translation()).norm() > 1e-9)
        throw std::logic_error("KDL's PUMA chain does not match models/puma560_gripper.xml");
      theirs.push_back(f);
    }
  }
  model::RobotModel robot;
  model::RobotData data;
  KDL::Chain chain;
  std::vector<Eigen::Isometry3d> ours;
  std::vector<KDL::Frame> theirs;
};

void BM_KdlIk(benchmark::State& state) {
  Cases c;
  KDL::ChainFkSolverPos_recursive fk(c.chain);
  KDL::ChainIkSolverPos_LMA lma(c.chain, 1e-7, 500);
  KDL::ChainIkSolverVel_pinv vel(c.chain);
  KDL::ChainIkSolverPos_NR nr(c.chain, fk, vel, 500, 1e-7);
  const model::ArmVector seed = model::ArmVector::Zero(7);
  KDL::JntArray init(6), out(6);
  std::size_t k = 0;
  long converged = 0, solves = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % c.ours.size();
    if (state.range(0) == 0)
      converged += model::solveIk(c.robot, c.data, c.ours[i], seed, model::ArmVector()).converged;
    else
      converged += (state.range(0) == 1 ? lma.CartToJnt(init, c.theirs[i], out) : nr.CartToJnt(init, c.theirs[i], out)) >= 0;
    ++solves;
  }
  state.counters["converged"] = static_cast<double>(converged) / static_cast<double>(solves);
}
BENCHMARK(BM_KdlIk)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
