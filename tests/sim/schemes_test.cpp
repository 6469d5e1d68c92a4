// The control schemes side by side in the real MuJoCo scenes: every scheme holds the box of two PUMAs, the
// three Pandas' table and the four-arm panel; and each does what sets it apart: the decentralized arms make
// internal forces nobody asked for, the followers give way to a push as soft as their stiffness, the object
// impedance squeezes with its springs, and the minimum-norm load distribution twists the object where the
// virtual linkage does not.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "coopmanip/run/run.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "support/alloc_counter.hpp"
#include "support/cell_yaml.hpp"
#include "support/gantry_cell.hpp"

namespace {

using namespace coopmanip;

struct SchemeRun {
  io::RunSummary::Figures figures;
  std::vector<control::SafetyEvent> events;
  // Follower 1's grasp point against its held pose in the leader's frame (m, world), per cycle, and when.
  std::vector<Eigen::Vector3d> follower_offset;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> follower_force;  // its wrist's sensed grasp force (N, world; NaN: not sensed)
  // Means of the offset and of the sensed force over [t0, t1].
  Eigen::Vector3d meanOffset(double t0, double t1) const { return mean(follower_offset, t0, t1); }
  Eigen::Vector3d meanForce(double t0, double t1) const { return mean(follower_force, t0, t1); }
  Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& v, double t0, double t1) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= t0 && t[k] <= t1) sum += v[k], ++n;
    return sum / std::max(n, 1);
  }
  // How far that offset moved from where it was at t0 during [t0, t1] (m).
  double offsetChange(double t0, double t1) const {
    Eigen::Vector3d before = Eigen::Vector3d::Zero();
    double most = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] <= t0) before = follower_offset[k];
      if (t[k] >= t0 && t[k] <= t1) most = std::max(most, (follower_offset[k] - before).norm());
    }
    return most;
  }
};

SchemeRun runScheme(const std::string& scenario, const std::vector<std::string>& overrides) {
  const io::Scenario s = io::loadScenario(test::sourcePath(scenario), overrides);
  const sim::LoopModel model(s.loop);
  run::Run run(model, s.setpoint, s.duration);
  io::RunSummary summary;
  summary.describeCell(model, run.data());
  SchemeRun out;
  while (!run.done()) {
    if (const control::SafetyEvent* e = run.step()) summary.addEvent(*e);
    summary.add(run.sample());
    const control::ControllerData<sim::kN>& c = run.data().controller;
    if (c.scheme_started) {
      const Eigen::Isometry3d X_WL = model::graspPose(model.controller.arms[0], c.arms[0]);
      const Eigen::Isometry3d X_WF = model::graspPose(model.controller.arms[1], c.arms[1]);
      out.follower_offset.push_back(X_WF.translation() - (X_WL * c.X_LG_held[1]).translation());
      out.t.push_back(run.sample().t);
      const control::ControlOutput<sim::kN>& o = run.data().output;
      out.follower_force.push_back(o.sensed ? Eigen::Vector3d(o.f_sensed.segment<3>(3))
                                            : Eigen::Vector3d::Constant(std::nan("")));
    }
  }
  out.events = summary.events();
  out.figures = summary.figures();
  return out;
}

std::string message(const SchemeRun& r) { return r.events.empty() ? "" : r.events.front().message; }

struct CellCase {
  const char* scenario;
  const char* scheme;
};

class EveryScheme : public ::testing::TestWithParam<CellCase> {};

// Nominally every scheme carries every cell along its path: no safety event (no drop, no slip past the
// limit, no torque past a limit), the object within a few centimetres of its path.
// The leader's own gains (studies/scheme_gains.yaml): the followers hold on to it, so it carries the object.
const std::vector<std::string> kLeaderGains{"controller.kp=1000", "controller.kv=63"};

TEST_P(EveryScheme, HoldsTheObjectAlongItsPath) {
  const CellCase c = GetParam();
  std::vector<std::string> settings{std::string("controller.scheme=") + c.scheme, "sim.duration=6"};
  if (std::string(c.scheme) == "leader_follower") settings.insert(settings.end(), kLeaderGains.begin(), kLeaderGains.end());
  const SchemeRun r = runScheme(c.scenario, settings);
  EXPECT_TRUE(r.events.empty()) << message(r);
  EXPECT_GT(r.figures.window_steps, 1000);
  EXPECT_LT(r.figures.tracking_max_m, 0.05);
  EXPECT_LT(r.figures.grasp_slip_max_m, 0.005);
}

INSTANTIATE_TEST_SUITE_P(
    Cells, EveryScheme,
    ::testing::Values(CellCase{"scenarios/two_puma_box.yaml", "decentralized"},
                      CellCase{"scenarios/two_puma_box.yaml", "leader_follower"},
                      CellCase{"scenarios/two_puma_box.yaml", "object_impedance"},
                      CellCase{"scenarios/three_panda_table.yaml", "decentralized"},
                      CellCase{"scenarios/three_panda_table.yaml", "leader_follower"},
                      CellCase{"scenarios/three_panda_table.yaml", "object_impedance"},
                      CellCase{"scenarios/four_arm_panel.yaml", "decentralized"},
                      CellCase{"scenarios/four_arm_panel.yaml", "leader_follower"},
                      CellCase{"scenarios/four_arm_panel.yaml", "object_impedance"}),
    [](const ::testing::TestParamInfo<CellCase>& info) {
      std::string name = std::string(info.param.scenario).substr(10);
      name = name.substr(0, name.find('.')) + "_" + info.param.scheme;
      return name;
    });

// Eight arms (the synthetic gantry cell, weld grasp) under every scheme: the disc follows its sine, nothing
// latches, and the cycle allocates nothing.
TEST(EverySchemeOnEightArms, CarriesTheDiscWithoutAllocating) {
  for (const control::Scheme scheme : control::kSchemes) {
    sim::LoopConfig config = test::gantryCell(8);
    config.gains.scheme = scheme;
    if (scheme == control::Scheme::kLeaderFollower) config.gains.kp = 1000.0, config.gains.kv = 63.0;
    if (scheme == control::Scheme::kObjectImpedance)
      config.gains.load_distribution = control::LoadDistribution::kPseudoInverse;
    const sim::LoopModel model(config);
    sim::LoopData data(model);
    sim::reset(model, data);
    io::RunSummary summary;
    std::size_t allocations = 0;
    const std::string name(control::schemeName(scheme));
    for (long k = 0; k < 3000; ++k) {
      if (k == 2000 && test::allocationCountingAvailable()) {
        test::AllocationCounter counter;
        for (int j = 0; j < 200; ++j, ++k) sim::cycle(model, data);
        allocations = counter.count();
      }
      if (const control::SafetyEvent* e = sim::cycle(model, data)) FAIL() << name << ": " << e->message;
      summary.add(data.sample);
    }
    const io::RunSummary::Figures f = summary.figures();
    EXPECT_GT(f.window_steps, 1000) << name;
    EXPECT_LT(f.tracking_max_m, 0.02) << name;
    EXPECT_EQ(allocations, 0u) << name << ": the cycle allocated";
  }
}

// A follower is a spring to its held pose: the box held still and pushed, the grasp force its own wrist feels changes
// by its stiffness times how far it gave way, for a stiff and a soft follower alike.
TEST(LeaderFollower, AFollowerGivesWayToAPushByItsStiffness) {
  for (const double k : {1000.0, 4000.0}) {
    std::vector<std::string> push{"controller.scheme=leader_follower", "sim.duration=4", "trajectory.type=hold",
                                  "disturbance.push.force=[0, 20, 0]", "disturbance.push.at=2",
                                  "disturbance.push.duration=1.5", "controller.follower.stiffness=" + std::to_string(k)};
    push.insert(push.end(), kLeaderGains.begin(), kLeaderGains.end());
    const SchemeRun r = runScheme("scenarios/two_puma_box.yaml", push);
    ASSERT_TRUE(r.events.empty()) << message(r);
    const Eigen::Vector3d gave_way = r.meanOffset(3.0, 3.5) - r.meanOffset(1.5, 2.0);
    const Eigen::Vector3d felt = r.meanForce(3.0, 3.5) - r.meanForce(1.5, 2.0);
    ASSERT_TRUE(felt.allFinite()) << "the follower's wrist is sensed";
    EXPECT_GT(gave_way.norm(), 5e-4) << "K = " << k;
    EXPECT_NEAR(felt.norm() / gave_way.norm(), k, 0.3 * k) << "K = " << k;
  }
}

// Nobody asks the decentralized arms for a squeeze, and their tracking errors make one: what the pads
// measure strays from the asked -15 N by more than the augmented object's sensed loop lets it.
TEST(Decentralized, ItsInternalForcesAreWhateverTheTrackingErrorsMake) {
  const SchemeRun augmented = runScheme("scenarios/three_panda_table.yaml", {"sim.duration=6"});
  const SchemeRun decentralized =
      runScheme("scenarios/three_panda_table.yaml", {"controller.scheme=decentralized", "sim.duration=6"});
  ASSERT_TRUE(augmented.events.empty()) << message(augmented);
  ASSERT_TRUE(decentralized.events.empty()) << message(decentralized);
  EXPECT_GT(decentralized.figures.tension_error_rms_N, 2.0 * augmented.figures.tension_error_rms_N);
}

// The object impedance's springs squeeze: the pads measure about the asked -15 N, and a smaller squeeze asked
// (-2 N) is a smaller one measured.
TEST(ObjectImpedance, ItsSpringsSqueezeAsAsked) {
  const std::vector<std::string> base{"controller.scheme=object_impedance", "sim.duration=5"};
  std::vector<std::string> none = base;
  none.push_back("controller.internal_tension=-2");
  const SchemeRun asked = runScheme("scenarios/two_puma_box.yaml", base);
  const SchemeRun little = runScheme("scenarios/two_puma_box.yaml", none);
  ASSERT_TRUE(asked.events.empty()) << message(asked);
  ASSERT_TRUE(little.events.empty()) << message(little);
  EXPECT_NEAR(asked.figures.tension_meas_mean_N, -15.0, 5.0);
  EXPECT_GT(little.figures.tension_meas_mean_N, asked.figures.tension_meas_mean_N + 6.0);
}

// The minimum-norm G^+ carries the four-arm panel with internal moments the virtual linkage does not make:
// every grasp gets the same moment, which twists the panel between them (no tension: G^+'s force differences
// lie across the members). Without the sensed loop, which would take them out again.
TEST(LoadDistribution, ThePseudoInverseTwistsWhereTheVirtualLinkageDoesNot) {
  const SchemeRun linkage =
      runScheme("scenarios/four_arm_panel.yaml", {"controller.internal_feedback=false", "sim.duration=6"});
  const SchemeRun pinv = runScheme("scenarios/four_arm_panel.yaml", {"controller.internal_feedback=false",
                                                                     "controller.load_distribution=pseudo_inverse",
                                                                     "sim.duration=6"});
  ASSERT_TRUE(linkage.events.empty()) << message(linkage);
  ASSERT_TRUE(pinv.events.empty()) << message(pinv);
  EXPECT_GT(pinv.figures.internal_moment_meas_max_Nm, 5.0 * linkage.figures.internal_moment_meas_max_Nm);
  EXPECT_NEAR(pinv.figures.tension_error_rms_N, linkage.figures.tension_error_rms_N, 0.05);
}

}  // namespace
