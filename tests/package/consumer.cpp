#include <coopmanip/grasp/grasp_matrix.hpp>
#include <coopmanip/grasp/mobility.hpp>
#include <coopmanip/run/run.hpp>

using Step = const coopmanip::control::SafetyEvent* (coopmanip::run::Run::*)();
volatile Step keep;  // a store the optimiser must keep: the installed library has to define the run type

int main() {
  keep = &coopmanip::run::Run::step;
  coopmanip::grasp::GraspLayout<3> layout;
  layout.p_W << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const coopmanip::grasp::GraspMatrix<3> grasp(layout);
  const auto mob = coopmanip::grasp::mobility({7, 7, 7});
  return grasp.G().rows() == 18 && mob.redundant == 3 ? 0 : 1;
}
