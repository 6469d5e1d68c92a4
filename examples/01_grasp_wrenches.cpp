// 01: the grasp wrenches two grippers must apply to hold a 0.5 kg box and squeeze it with 15 N, and the
// decomposition of those wrenches back into resultant, tension and internal moments.
//
//   build/bin/01_grasp_wrenches

#include <coopmanip/grasp/grasp_matrix.hpp>
#include <iostream>

int main() {
  using namespace coopmanip::grasp;

  // The reference scene: grasp points at the box ends, gripper z axes vertical. O is left to its default, the
  // centroid of the grasp points: the box centre.
  GraspLayout<2> layout;
  layout.p_W << 0.0, 0.0,  //  x of grasp 1, grasp 2 (m)
      -0.158, 0.168,       //  y
      0.401, 0.404;        //  z
  layout.z_W = GraspTypes<2>::Points();
  *layout.z_W << 0, 0, 0, 0, 1, 1;
  const GraspMatrix<2> grasp(layout);

  // Hold the box against gravity (0.5 kg * 9.8 m/s^2), squeeze with 15 N, no internal moments.
  GraspMatrix<2>::Wrench F_O;
  F_O << 0, 0, 0.5 * 9.8, 0, 0, 0;
  GraspMatrix<2>::Tensions t;
  t << -15.0;
  const GraspMatrix<2>::InternalMoments tau = GraspMatrix<2>::InternalMoments::Zero();
  GraspMatrix<2>::Stacked f, m;
  grasp.solve(F_O, t, tau, f, m);

  for (int i = 0; i < 2; ++i)
    std::cout << "grasp " << i + 1 << ": f = " << f.segment<3>(3 * i).transpose()
              << " N, m = " << m.segment<3>(3 * i).transpose() << " N m\n";

  GraspMatrix<2>::Wrench F_back;
  GraspMatrix<2>::Tensions t_back;
  GraspMatrix<2>::InternalMoments tau_back;
  grasp.decompose(f, m, F_back, t_back, tau_back);
  std::cout << "back: resultant " << F_back.transpose() << ", tension " << t_back(0) << " N\n";
  return (F_back - F_O).norm() < 1e-12 && std::abs(t_back(0) - t(0)) < 1e-12 ? 0 : 1;
}
