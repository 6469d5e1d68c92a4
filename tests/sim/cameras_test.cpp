// The cell's cameras, framed when the world is built: each looks at the object's centre, has every geom of the
// cell at its initial pose in view, and turns away from an arm that stands between it and the object.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "coopmanip/sim/cameras.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"

namespace {

using namespace coopmanip;
using Eigen::Vector3d;

const std::string kScenarios = std::string(COOPMANIP_SOURCE_DIR) + "/scenarios/";

struct Cell {
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  std::unique_ptr<sim::WorldData> data;
  explicit Cell(const std::string& name) : scenario(io::loadScenario(kScenarios + name + ".yaml", {})) {
    model = std::make_unique<sim::LoopModel>(scenario.loop);
    data = std::make_unique<sim::WorldData>(model->world);
    sim::reset(model->world, *data);
  }
  const mjModel* m() const { return model->world.mj.get(); }
  Vector3d objectCentre() const { return Eigen::Map<const Vector3d>(data->mj->xipos + 3 * model->world.object_body); }
  // The geom a ray from p toward q meets first (the views' groups 0 to 2), or -1.
  int firstHit(const Vector3d& p, const Vector3d& q) const {
    const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 0, 0};
    const Vector3d ray = q - p;
    int hit = -1;
    mj_ray(m(), data->mj.get(), p.data(), ray.data(), groups, 1, -1, &hit);
    return hit;
  }
};

TEST(Cameras, EachCellCameraLooksAtTheObjectWithTheWholeCellInView) {
  for (const char* scenario :
       {"two_puma_box", "three_panda_table", "four_arm_panel", "pick_place_box", "eight_panda_table"}) {
    const Cell cell(scenario);
    const std::vector<sim::CameraView> views = sim::cellCameras(cell.m());
    ASSERT_EQ(views.size(), 3u) << scenario;
    for (const sim::CameraView& view : views) {
      const std::string where = std::string(scenario) + ", " + view.name;
      const Eigen::Matrix3d r = view.quat.toRotationMatrix();  // columns: the camera's x, y, z in the world
      const Vector3d to_object = (cell.objectCentre() - view.pos).normalized();
      EXPECT_GT(to_object.dot(-r.col(2)), 1.0 - 1e-9) << where << ": the camera does not look at the object";
      EXPECT_NEAR(r.col(0).z(), 0.0, 1e-9) << where << ": the horizon is tilted";
      const double tan_v = std::tan(0.5 * view.fovy * M_PI / 180.0), tan_h = 1.6 * tan_v;
      double widest = 0.0;  // of the geoms' centres: how much of the half-width they use
      for (int g = 0; g < cell.m()->ngeom; ++g) {
        if (g == cell.model->world.ground_geom || cell.m()->geom_group[g] > 2) continue;
        const Vector3d v = r.transpose() * (Eigen::Map<const Vector3d>(cell.data->mj->geom_xpos + 3 * g) - view.pos);
        const double depth = -v.z();
        ASSERT_GT(depth, 0.0) << where << ": geom " << g << " is behind the camera";
        EXPECT_LE(std::abs(v.x()) / depth, tan_h) << where << ": geom " << g << " is out of view";
        EXPECT_LE(std::abs(v.y()) / depth, tan_v) << where << ": geom " << g << " is out of view";
        widest = std::max({widest, std::abs(v.x()) / depth / tan_h, std::abs(v.y()) / depth / tan_v});
      }
      EXPECT_GT(widest, 0.5) << where << ": the cell fills less than half the view (framed from too far)";
    }
  }
}

TEST(Cameras, TheFrontCameraTurnsAwayFromTheArmBetweenItAndThePanel) {
  const Cell cell("four_arm_panel");
  const sim::CameraView front = sim::cellCameras(cell.m()).at(0);
  ASSERT_EQ(front.name, "front");
  const Vector3d centre = cell.objectCentre();
  const auto inObject = [&](int geom) {
    for (int b = geom < 0 ? 0 : cell.m()->geom_bodyid[geom]; b > 0; b = cell.m()->body_parentid[b])
      if (b == cell.model->world.object_body) return true;
    return false;
  };
  // From the nominal direction (+x, 12 deg up) at the same distance, the near Panda hides the panel's centre.
  const double distance = (front.pos - centre).norm(), up = 12.0 * M_PI / 180.0;
  const Vector3d nominal = centre + distance * Vector3d(std::cos(up), 0.0, std::sin(up));
  const int blocking = cell.firstHit(nominal, centre);
  ASSERT_GE(blocking, 0);
  EXPECT_FALSE(inObject(blocking)) << "nothing stands before the panel from +x: this test shows nothing";
  // The chosen view sees it.
  EXPECT_TRUE(inObject(cell.firstHit(front.pos, centre))) << "the front camera looks at the panel through an arm";
  EXPECT_GT((front.pos - nominal).norm(), 0.1) << "the front camera did not move from the nominal direction";
}

}  // namespace
