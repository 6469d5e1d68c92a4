// 02: the closed loop from C++, without the command line or a scenario file: the cell (two PUMAs and the box)
// described in code and composed into the world, the PUMAs carry the box for 3 s with the weld grasp, then
// the same again with the internal tension raised to -25 N, and the measured tension of both runs is printed
// beside the commanded one.
//
//   build/bin/02_carry_the_box [MODELS_DIR]

#include <cmath>
#include <coopmanip/sim/closed_loop.hpp>
#include <cstdio>
#include <string>

#include "io/cell_scene.hpp"

int main(int argc, char** argv) {
  using namespace coopmanip;
  const std::string models = argc > 1 ? argv[1] : COOPMANIP_MODELS_DIR;

  const double deg = M_PI / 180.0;
  const double q[2][6] = {{90, -22.5, 212, 90, 100, 180}, {90, 202.5, -28, -90, 97, 180}};
  sim::Cell cell;
  for (int i = 0; i < 2; ++i) {
    sim::CellArm arm;
    arm.name = "robot" + std::to_string(i + 1);
    arm.model_file = models + "/puma560_gripper.xml";
    arm.p_WB = Eigen::Vector3d(0.15, i == 0 ? -0.6 : 0.6, 0.0);
    arm.q0.setZero(7);  // six arm joints, then the gripper (open)
    for (int j = 0; j < 6; ++j) arm.q0[j] = q[i][j] * deg;
    cell.arms.push_back(arm);
  }
  cell.object.inertia = Eigen::Vector3d(0.0012, 0.0012, 0.0022);  // the course's; size, mass, pose: defaults

  sim::LoopConfig config;
  config.world.scene_xml = io::composeScene(cell, "two_puma_box");
  config.world.arms = cell.arms;
  config.world.grasp = sim::GraspType::kWeld;
  config.object.mass = cell.object.mass;
  config.object.I_C = sim::objectInertia(cell.object).asDiagonal();

  const sim::LoopModel model(config);  // const: shared by every run below
  for (const double tension : {-15.0, -25.0}) {
    sim::LoopData data(model);                                // one per run (or per thread)
    data.setpoint.internal_tensions.setConstant(1, tension);  // every member
    sim::reset(model, data);
    double sum = 0.0, worst_mm = 0.0;
    int n = 0;
    for (int k = 0; k < 3000; ++k) {
      if (const control::SafetyEvent* e = sim::cycle(model, data))
        std::printf("safety: %s\n", e->message.c_str());
      const sim::Sample& s = data.sample;
      if (s.mode == control::Mode::kCooperative && s.t > 1.0) {
        sum += s.tension_meas[0];
        worst_mm = std::max(worst_mm, 1e3 * (s.desired.p - s.object.p_WC).norm());
        ++n;
      }
    }
    std::printf("tension asked %6.1f N, measured %7.2f N on average; tracking error at most %.2f mm\n",
                tension, sum / n, worst_mm);
    if (n == 0 || std::abs(sum / n - tension) > 0.5 || worst_mm > 3.0) return 1;
  }
  return 0;
}
