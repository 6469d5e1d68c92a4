// 02: the closed loop from C++, without the command line or a scenario file: two PUMAs carry the box for 3 s
// with the weld grasp, then the same again with the internal tension raised to -25 N, and the measured
// tension of both runs is printed beside the commanded one.
//
//   build/bin/02_carry_the_box [MODELS_DIR]

#include <cmath>
#include <coopmanip/sim/closed_loop.hpp>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  using namespace coopmanip;
  const std::string models = argc > 1 ? argv[1] : COOPMANIP_MODELS_DIR;

  sim::LoopConfig config;
  config.world.scene_file = models + "/two_puma_box.xml";
  config.world.grasp = sim::GraspType::kWeld;
  config.arm_file = models + "/puma560_gripper.xml";
  const double deg = M_PI / 180.0;
  const double q1[6] = {90, -22.5, 212, 90, 100, 180}, q2[6] = {90, 202.5, -28, -90, 97, 180};
  model::ArmVector a(7), b(7);
  for (int j = 0; j < 6; ++j) {
    a[j] = q1[j] * deg;
    b[j] = q2[j] * deg;
  }
  a[6] = b[6] = 0.0;  // grippers open
  config.q0 = {a, b};

  const sim::LoopModel model(config);  // const: shared by every run below
  for (const double tension : {-15.0, -25.0}) {
    sim::LoopData data(model);  // one per run (or per thread)
    data.setpoint.internal_tension = tension;
    sim::reset(model, data);
    double sum = 0.0, worst_mm = 0.0;
    int n = 0;
    for (int k = 0; k < 3000; ++k) {
      if (const control::SafetyEvent* e = sim::cycle(model, data))
        std::printf("safety: %s\n", e->message.c_str());
      const sim::Sample& s = data.sample;
      if (s.mode == control::Mode::kCooperative && s.t > 1.0) {
        sum += s.tension_meas;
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
