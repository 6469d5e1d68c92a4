// Supports in the world (scenario `environment:`), in the real MuJoCo scene: the object comes to rest on one;
// the arms pass through a support unless it collides with them, and then the feasibility check names it.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "coopmanip/sim/closed_loop.hpp"
#include "coopmanip/sim/feasibility.hpp"
#include "io/feasibility_report.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

// The reference cell with the box set down 1 cm above a table away from the hands, and a screen around
// robot1's hand (its pads are what of the PUMA collides).
io::Scenario withSupports(bool screen_collides, bool box_on_table = true) {
  std::vector<std::string> overrides = {
      "environment=[{name: table, position: [0.6, 0, 0.1], size: [0.4, 0.4, 0.2], friction: 0.8}, "
       "{name: screen, position: [0, -0.2, 0.4], size: [0.12, 0.12, 0.12], collides_with_arms: " +
           std::string(screen_collides ? "true" : "false") + "}]"};
  if (box_on_table) overrides.push_back("object.position=[0.6, 0, 0.235]");
  return test::referenceScenario(overrides);
}

// Contacts of the screen with anything, at d's state.
int screenContacts(const mjModel* m, const mjData* d) {
  const int screen = mj_name2id(m, mjOBJ_GEOM, "screen");
  int n = 0;
  for (int c = 0; c < d->ncon; ++c) n += d->contact[c].geom1 == screen || d->contact[c].geom2 == screen;
  return n;
}

TEST(Environment, TheObjectComesToRestOnATableAndTheArmsPassThroughAScreen) {
  const io::Scenario s = withSupports(false);
  const sim::LoopModel model(s.loop);
  sim::LoopData data(model);
  sim::reset(model, data);
  const mjModel* m = data.world.stick_model ? data.world.stick_model.get() : model.world.mj.get();
  mjData* d = data.world.mj.get();
  int touched = 0;
  for (int k = 0; k < 1000; ++k) {  // 1 s, the arms held against gravity by their own bias forces
    mj_forward(m, d);
    touched += screenContacts(m, d);
    for (const sim::ArmIndex& arm : model.world.arms)
      for (int dof : arm.dof) d->qfrc_applied[dof] = d->qfrc_bias[dof];
    mj_step(m, d);
  }
  EXPECT_EQ(touched, 0) << "the screen does not collide with the arms";
  const double* p = d->qpos + model.world.object_qpos;
  EXPECT_NEAR(p[2], 0.2 + 0.025, 1e-3) << "the box rests on the table's top";
  EXPECT_NEAR(p[0], 0.6, 1e-3);
  const double* v = d->qvel + model.world.object_dof;
  EXPECT_LT(std::abs(v[2]), 1e-3);
}

// The box in the hands as in the reference scene, the screen round robot1's hand at the start.
TEST(Environment, ASupportThatCollidesWithTheArmsIsWhereTheFeasibilityCheckSeesThem) {
  {
    const io::Scenario s = withSupports(true, false);
    const sim::LoopModel model(s.loop);
    sim::LoopData data(model);
    sim::reset(model, data);
    mj_forward(model.world.mj.get(), data.world.mj.get());
    EXPECT_GT(screenContacts(model.world.mj.get(), data.world.mj.get()), 0);
    const sim::FeasibilityReport r = io::checkScenario(s, model);
    ASSERT_FALSE(r.feasible());
    bool named = false;
    for (const sim::FeasibilityFailure& f : r.failures)
      named = named || f.message.find("robot1: collides with the support screen") != std::string::npos;
    EXPECT_TRUE(named) << r.failures.front().message;
  }
  const io::Scenario s = withSupports(false, false);
  const sim::LoopModel model(s.loop);
  const sim::FeasibilityReport r = io::checkScenario(s, model);
  for (const sim::FeasibilityFailure& f : r.failures) EXPECT_EQ(f.message.find("support"), std::string::npos) << f.message;
}

}  // namespace
