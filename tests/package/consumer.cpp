#include <coopmanip/grasp/grasp_matrix.hpp>
#include <coopmanip/grasp/mobility.hpp>

int main() {
  coopmanip::grasp::GraspLayout<3> layout;
  layout.p_W << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const coopmanip::grasp::GraspMatrix<3> grasp(layout);
  const auto mob = coopmanip::grasp::mobility({7, 7, 7});
  return grasp.G().rows() == 18 && mob.redundant == 3 ? 0 : 1;
}
