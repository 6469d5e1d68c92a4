// The whole closed loop on the real simulation: the figures the reference scene must show, for the
// friction grasp and the weld grasp, cells of 2 to 8 arms, and the safety monitor's trips.

#include "coopmanip/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "io/live_setting.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "io/signal_schema.hpp"
#include "support/alloc_counter.hpp"
#include "support/gantry_cell.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

struct LoopRun {
  io::RunSummary::Figures figures;
  std::vector<control::SafetyEvent> events;
  bool finite = true;
  double last_t = 0.0;
  double last_stabilising_t = -1.0;  // the last cycle that sent stabilising torques
};

// Runs a scenario for `duration` s of sim time: `hook` sees every measurement before the controller, `each`
// the loop's data after every cycle.
LoopRun runScenario(const io::Scenario& scenario, double duration,
                    std::function<void(control::Measurement<sim::kN>&)> hook = {},
                    const std::function<void(const sim::LoopData&)>& each = {}) {
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  data.measurement_hook = std::move(hook);
  sim::reset(model, data);
  io::RunSummary summary;
  summary.describeCell(model, data);
  LoopRun r;
  const long cycles = std::lround(duration / model.control_period);
  for (long k = 0; k < cycles; ++k) {
    if (const control::SafetyEvent* e = sim::cycle(model, data)) summary.addEvent(*e);
    summary.add(data.sample);
    const sim::Sample& s = data.sample;
    r.finite = r.finite && s.object.p_WC.allFinite() && s.object.q_WO.coeffs().allFinite() &&
               std::isfinite(s.tension_meas[0]);
    for (std::size_t i = 0; i < model.world.arms.size(); ++i)
      r.finite = r.finite && Eigen::VectorXd(s.torques[i]).allFinite();
    r.last_t = s.t;
    if (s.mode == control::Mode::kStabilising) r.last_stabilising_t = s.t;
    if (each) each(data);
  }
  r.figures = summary.figures();
  r.events = summary.events();
  return r;
}

LoopRun runLoop(const std::vector<std::string>& overrides, double duration,
                std::function<void(control::Measurement<sim::kN>&)> hook = {},
                const std::function<void(const sim::LoopData&)>& each = {}) {
  return runScenario(test::referenceScenario(overrides), duration, std::move(hook), each);
}

// No safety event, at least `window` cycles after the first cooperative second, the pose tracked within 1 mm
// RMS, 3 mm and 0.5 deg.
void expectTrackedWithoutEvent(const LoopRun& r, long window) {
  const auto& f = r.figures;
  EXPECT_TRUE(r.events.empty()) << r.events.front().message;
  EXPECT_GT(f.window_steps, window);
  EXPECT_LE(f.tracking_rms_m, 1e-3);
  EXPECT_LE(f.tracking_max_m, 3e-3);
  EXPECT_LE(f.orientation_max_deg, 0.5);
}

void expectTheReferenceFigures(const LoopRun& r) {
  const auto& f = r.figures;
  expectTrackedWithoutEvent(r, 8000);
  EXPECT_NEAR(f.tension_meas_mean_N, -15.0, 0.5);
  EXPECT_LE(f.tension_meas_std_N, 0.5);
  EXPECT_LE(f.internal_moment_meas_max_Nm, 0.5);
  EXPECT_TRUE(r.finite);
}

TEST(ClosedLoop, FrictionGraspCarriesTheBoxAsAsked) {
  const LoopRun r = runLoop({}, 10.0);
  expectTheReferenceFigures(r);
  EXPECT_LT(r.figures.friction_use_max, 1.0) << "no grasp reached its friction limit";
  EXPECT_LT(r.figures.grasp_slip_max_m, 5e-3);
}

// The cell from its task: the box's grasps declared on its side faces, no joint angles; the solved cell
// carries the box as the homework's angles do.
TEST(ClosedLoop, TheBoxCellSolvedFromItsGraspsCarriesItAsTheHomeworksAngles) {
  const LoopRun given = runLoop({}, 10.0);
  const LoopRun solved =
      runScenario(io::loadScenario(test::writeTempFile("box_from_grasps.yaml", test::referenceBoxFromGrasps()), {}),
                  10.0);
  expectTheReferenceFigures(solved);
  const auto& a = given.figures;
  const auto& b = solved.figures;
  EXPECT_NEAR(b.tracking_rms_m, a.tracking_rms_m, 0.1e-3);
  EXPECT_NEAR(b.tracking_max_m, a.tracking_max_m, 0.1e-3);
  EXPECT_NEAR(b.tension_meas_mean_N, a.tension_meas_mean_N, 0.05);
  EXPECT_NEAR(b.tension_meas_std_N, a.tension_meas_std_N, 0.05);
  EXPECT_NEAR(b.tension_error_max_N, a.tension_error_max_N, 0.05);
  EXPECT_NEAR(b.grasp_slip_max_m, a.grasp_slip_max_m, 0.1e-3);
  std::printf("given angles: %.3f mm RMS, %.3f mm max, %.3f N; solved: %.3f mm RMS, %.3f mm max, %.3f N\n",
              1e3 * a.tracking_rms_m, 1e3 * a.tracking_max_m, a.tension_meas_mean_N, 1e3 * b.tracking_rms_m,
              1e3 * b.tracking_max_m, b.tension_meas_mean_N);
}

// A cell built from its task alone (its grasps declared, every joint angle solved), run through its whole
// full-pose task: tracked without a safety event, every member within 0.2 N of its command and every joint 5 deg
// inside its range. Returns the run's figures and how far the desired orientation went round (deg).
std::pair<io::RunSummary::Figures, double> expectTheFullPoseTaskDone(const std::string& file, std::size_t arms) {
  const io::Scenario scenario = io::loadScenario(test::sourcePath(file), {});
  EXPECT_EQ(scenario.solved.size(), arms) << file << ": joint angles in the file";
  double turned = 0.0;
  const LoopRun r = runScenario(scenario, scenario.duration, {}, [&](const sim::LoopData& d) {
    turned = std::max(turned, d.sample.desired.q_WO.angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI);
  });
  const auto& f = r.figures;
  expectTrackedWithoutEvent(r, 7500);
  EXPECT_LE(f.tension_error_max_N, 0.2) << file << ": a member off its command";
  EXPECT_GE(f.joint_limit_margin_min * 180.0 / M_PI, 5.0) << file;
  std::printf("%s: %.2f mm RMS, %.2f mm max, %.3f deg max, tension error %.3f N max, friction use %.2f, "
              "joints >= %.1f deg from limits, turned %.1f deg\n",
              file.c_str(), 1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.orientation_max_deg,
              f.tension_error_max_N, f.friction_use_max, f.joint_limit_margin_min * 180.0 / M_PI, turned);
  return {f, turned};
}

// The second reference cell: two Pandas lift a tray, tilt it, turn it and bring it back in 8 s.
TEST(ClosedLoop, TwoPandasCarryTheTrayThroughItsFullPoseTask) {
  const auto [f, turned] = expectTheFullPoseTaskDone("scenarios/two_panda_tray.yaml", 2);
  EXPECT_GT(turned, 45.0) << "the path tilts 20 deg and turns 45";
}

// The largest shipped cell: eight Pandas lift a banquet top by its lugs, tilt it, turn it and set it back, the
// optimiser holding every grasp inside its friction cone with the least squeeze.
TEST(ClosedLoop, EightPandasCarryTheBanquetTopThroughItsFullPoseTask) {
  const auto [f, turned] = expectTheFullPoseTaskDone("scenarios/eight_panda_table.yaml", 8);
  EXPECT_GT(turned, 15.0) << "the path tilts 8 deg and turns 15";
  EXPECT_LE(f.friction_use_max, 0.7) << "every grasp inside its friction margin";
  EXPECT_LE(f.grasp_slip_max_m, 0.5e-3);
}

// MuJoCo's soft friction alone lets a loaded grasp creep along the box (it dropped the box after 74 to 143 s);
// with static friction's memory the grasps stay where they stuck.
TEST(ClosedLoop, AFrictionGraspCarriedForAMinuteStaysWhereItStuck) {
  const LoopRun stuck = runLoop({}, 60.0);
  const LoopRun soft = runLoop({"contact.stick=false"}, 60.0);
  EXPECT_TRUE(stuck.events.empty()) << stuck.events.front().message;
  EXPECT_LE(stuck.figures.whole.grasp_slip_max_m, 0.2e-3) << "m in 60 s";
  EXPECT_GT(soft.figures.whole.grasp_slip_max_m, 5e-3) << "m in 60 s: the soft friction's creep";
  EXPECT_NEAR(stuck.figures.tension_meas_mean_N, -15.0, 0.05);
  std::printf("slip in 60 s: %.3f mm sticking, %.2f mm with the soft friction alone\n",
              1e3 * stuck.figures.whole.grasp_slip_max_m, 1e3 * soft.figures.whole.grasp_slip_max_m);
}

// A stick holds no more than friction could: where the pads cannot carry the -15 N (mu x 0.6, open loop) the
// sticks let go and the box drops, as it does with the soft friction alone.
TEST(ClosedLoop, AStickLetsGoWhereFrictionCannotCarryTheLoad) {
  long releases = 0;
  const LoopRun r = runLoop({"errors.friction=0.6", "controller.internal_feedback=false"}, 2.0, {},
                            [&](const sim::LoopData& d) { releases = d.world.stick_releases; });
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kDropped);
  EXPECT_GT(releases, 0);
  const LoopRun soft = runLoop({"errors.friction=0.6", "controller.internal_feedback=false", "contact.stick=false"}, 2.0);
  ASSERT_FALSE(soft.events.empty());
  EXPECT_EQ(soft.events[0].kind, control::SafetyKind::kDropped);
}

// Runs sharing one model (a study's cases) each stick in their own copy: a run that started earlier and sticks
// already changes nothing in one that starts later, and a reset run repeats itself exactly.
TEST(ClosedLoop, RunsSharingAModelDoNotSeeEachOthersSticking) {
  const io::Scenario scenario = test::referenceScenario();
  const sim::LoopModel model(scenario.loop);
  sim::LoopData early(model), late(model);
  early.setpoint = late.setpoint = scenario.setpoint;
  sim::reset(model, early);
  sim::reset(model, late);
  constexpr int kCycles = 600;
  std::vector<Eigen::Vector3d> first;
  for (int k = 0; k < kCycles; ++k) {
    sim::cycle(model, early);
    first.push_back(early.sample.object.p_WC);
  }
  ASSERT_TRUE(early.world.sticking[0] && early.world.sticking[1]);
  for (int k = 0; k < kCycles; ++k) {
    sim::cycle(model, early);
    sim::cycle(model, late);
    ASSERT_EQ(late.sample.object.p_WC, first[k]) << "cycle " << k;
  }
  sim::reset(model, early);
  for (int k = 0; k < kCycles; ++k) {
    sim::cycle(model, early);
    ASSERT_EQ(early.sample.object.p_WC, first[k]) << "after the reset, cycle " << k;
  }
}

TEST(ClosedLoop, WeldGraspCarriesTheBoxAsAsked) {
  const LoopRun r = runLoop({"grasp.type=weld"}, 10.0);
  expectTheReferenceFigures(r);
  EXPECT_EQ(r.figures.friction_use_max, 0.0);
}

// What a cell of 3 or more arms must show over the cooperative phase after its first second (a joint margin
// of infinity where no joint has a range).
void expectCellFigures(const LoopRun& r, const std::string& what) {
  const auto& f = r.figures;
  EXPECT_TRUE(r.events.empty()) << what << ": " << r.events.front().message;
  EXPECT_GT(f.window_steps, 8000) << what;
  EXPECT_LE(f.tracking_rms_m, 1e-3) << what;
  EXPECT_LE(f.tracking_max_m, 3e-3) << what;
  EXPECT_LE(f.tension_error_max_N, 0.5) << what << ": some member's tension strayed from its command";
  EXPECT_LE(f.internal_moment_meas_max_Nm, 0.2) << what;
  EXPECT_GE(f.joint_limit_margin_min * 180.0 / M_PI, 5.0)
      << what << ": a joint came within 5 deg of its limit";
  EXPECT_TRUE(r.finite) << what;
  std::printf("%s: %.2f mm RMS, %.2f mm max, worst member %.3f N off, moments %.3f N m, margin %.1f deg\n",
              what.c_str(), 1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.tension_error_max_N,
              f.internal_moment_meas_max_Nm, f.joint_limit_margin_min * 180.0 / M_PI);
}

// The second reference cell: three PUMAs clamp three edges of a square table top and carry it along a sine,
// each pair of grasps at 5 N of compression (the homework's Problem 1 figure).
TEST(ClosedLoop, ThreePumasCarryTheTableInBothGrasps) {
  for (const char* type : {"friction", "weld"}) {
    const LoopRun r = runScenario(io::loadScenario(test::sourcePath("scenarios/three_puma_table.yaml"),
                                                   {std::string("grasp.type=") + type}),
                                  10.0);
    expectCellFigures(r, std::string("three PUMAs, ") + type);
    EXPECT_NEAR(r.figures.tension_meas_mean_N, -5.0, 0.1) << type;
    EXPECT_LT(r.figures.friction_use_max, 1.0) << type;
  }
}

// Three Pandas carry the three-person table along a sine, 5 N of compression on every member.
TEST(ClosedLoop, ThreePandasCarryTheTableInBothGrasps) {
  for (const char* type : {"friction", "weld"}) {
    const LoopRun r = runScenario(io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"),
                                                   {std::string("grasp.type=") + type}),
                                  10.0);
    expectCellFigures(r, std::string("three Pandas, ") + type);
    EXPECT_LT(r.figures.friction_use_max, 1.0) << type;
  }
}

// The optimal internal forces on the reference box: where −15 N of fixed compression keeps the pads at the
// edge of sliding for the whole phase, the optimiser takes the least squeeze that keeps every grasp within
// the margin, and the measured internal forces follow what it chose.
TEST(ClosedLoop, OptimalInternalForcesKeepTheBoxFarFromSliding) {
  // Both open loop: the homework's controller against the optimiser alone.
  const LoopRun fixed = runLoop({"controller.internal_feedback=false"}, 10.0);
  const LoopRun optimal =
      runLoop({"controller.internal_forces=optimal", "controller.internal_feedback=false"}, 10.0);
  const auto& f = optimal.figures;
  const auto& w = f.whole;
  EXPECT_TRUE(optimal.events.empty()) << optimal.events.front().message;
  EXPECT_TRUE(optimal.finite);
  EXPECT_LE(f.friction_use_max, 0.7) << "after the first second";
  EXPECT_EQ(w.friction_over_margin_steps, 0) << "of " << w.steps << " cycles, from the first";
  EXPECT_GT(fixed.figures.whole.friction_over_margin_steps, w.steps * 9 / 10)
      << "the fixed -15 N runs at the edge the whole phase";
  EXPECT_LE(f.grasp_slip_max_m, 1e-3) << "slip over the last 9 s";
  EXPECT_LE(w.grasp_slip_max_m, 0.1e-3) << "slip over the whole phase: the pads stick from the first cycle";
  EXPECT_LE(w.tension_error_rms_N, 0.3) << "measured tension against the chosen one, whole phase";
  EXPECT_LE(f.tracking_rms_m, 1e-3);
  std::printf(
      "optimal: friction use %.2f max after 1 s, %ld of %ld cycles over the margin; slip %.2f mm "
      "(fixed %.2f mm); tension error %.2f N RMS\n",
      f.friction_use_max, w.friction_over_margin_steps, w.steps, 1e3 * w.grasp_slip_max_m,
      1e3 * fixed.figures.whole.grasp_slip_max_m, w.tension_error_rms_N);
}

// The sensed loops (internal force feedback with the slip reflex, the joint disturbance observer) on the
// reference box as it is modelled: the whole phase within the friction margin, from its first cycle, slip and
// internal forces as asked; and nothing measurable changed against the optimal forces alone.
const std::vector<std::string> kSensedLoops = {"controller.internal_forces=optimal",
                                               "controller.internal_feedback=true",
                                               "controller.disturbance_observer=true"};

TEST(ClosedLoop, WithTheSensedLoopsTheNominalGraspStaysWithinItsMargin) {
  const LoopRun sensed = runLoop(kSensedLoops, 10.0);
  const LoopRun open = runLoop({"controller.internal_forces=optimal"}, 10.0);
  const auto& w = sensed.figures.whole;
  EXPECT_TRUE(sensed.events.empty());
  EXPECT_LE(w.friction_use_max, 0.7) << "the whole phase";
  EXPECT_EQ(w.friction_over_margin_steps, 0);
  EXPECT_LE(w.grasp_slip_max_m, 1e-3) << "m in 10 s";
  EXPECT_LE(w.tension_error_rms_N, 0.3) << "N, the whole phase";
  const auto& o = open.figures.whole;
  EXPECT_NEAR(w.tension_error_rms_N, o.tension_error_rms_N, 0.02) << "N: the feedback changes nothing here";
  EXPECT_NEAR(w.grasp_slip_max_m, o.grasp_slip_max_m, 0.1e-3);
  EXPECT_NEAR(sensed.figures.tracking_rms_m, open.figures.tracking_rms_m, 0.05e-3);
  EXPECT_NEAR(w.friction_use_max, o.friction_use_max, 0.02);
  std::printf(
      "sensed loops: friction use %.3f max, slip %.2f mm, tension error %.3f N RMS, tracking %.3f mm "
      "RMS (optimal alone: %.3f, %.2f mm, %.3f N, %.3f mm)\n",
      w.friction_use_max, 1e3 * w.grasp_slip_max_m, w.tension_error_rms_N,
      1e3 * sensed.figures.tracking_rms_m, o.friction_use_max, 1e3 * o.grasp_slip_max_m,
      o.tension_error_rms_N, 1e3 * open.figures.tracking_rms_m);
}

// Every model error of docs/robustness.md, the controller keeping its beliefs: with the sensed loops none
// drops the box, tracking stays within 3 mm (after the first second) and the internal forces within 0.5 N RMS
// (the whole phase). Joint friction, which the optimal forces alone let lag, is where the observer shows.
TEST(ClosedLoop, WithTheSensedLoopsEveryModelErrorIsHeld) {
  const std::vector<std::vector<std::string>> errors = {
      {"errors.object_mass=1.3", "errors.object_com=[0, 0.02, 0]"},
      {"errors.friction=0.6"},
      {"errors.arm_mass=[0.85, 1]"},
      {"errors.joint_friction=1"}};
  for (const auto& error : errors) {
    std::vector<std::string> settings = kSensedLoops;
    settings.insert(settings.end(), error.begin(), error.end());
    const LoopRun r = runLoop(settings, 10.0);
    const auto& f = r.figures;
    EXPECT_TRUE(r.events.empty()) << error[0] << ": " << r.events.front().message;
    EXPECT_LE(f.tracking_max_m, 3e-3) << error[0];
    EXPECT_LE(f.whole.tension_error_rms_N, 0.5) << error[0];
    std::printf("%s: tracking %.2f mm max, tension error %.3f N RMS, friction use %.2f max, slip %.2f mm\n",
                error[0].c_str(), 1e3 * f.tracking_max_m, f.whole.tension_error_rms_N,
                f.whole.friction_use_max, 1e3 * f.whole.grasp_slip_max_m);
    if (error[0] == "errors.joint_friction=1") {
      const LoopRun open = runLoop({"controller.internal_forces=optimal", "errors.joint_friction=1"}, 10.0);
      EXPECT_GT(open.figures.tracking_max_m, 3 * f.tracking_max_m) << "the optimal forces alone lag the friction";
    }
  }
}

// A smooth start: the cooperative phase holds the object where the grasp left it and blends into the sine
// over a second; the sine's sudden 0.31 m/s start is what made the whole phase's 17 mm tracking error and the
// single steps over the friction margin.
TEST(ClosedLoop, ASmoothStartKeepsTheWholePhaseOnTrackAndWithinTheMargin) {
  const io::Scenario scenario = test::referenceScenario(
      {"controller.internal_forces=optimal", "controller.internal_feedback=true", "trajectory.ramp=1"});
  double start = -1.0, blended_off = 0.0;
  const LoopRun smooth = runScenario(scenario, 3.0, {}, [&](const sim::LoopData& data) {
    const sim::Sample& s = data.sample;
    if (s.mode != control::Mode::kCooperative) return;
    if (start < 0.0) {
      start = s.t;
      EXPECT_LE((s.desired.p - s.object.p_WC).norm(), 1e-12) << "it starts where the object is";
      EXPECT_LE(s.desired.v.norm(), 1e-12) << "at rest";
    }
    if (s.t >= start + 1.0) {  // blended in: the sine itself
      const control::DesiredState d = control::sample(scenario.setpoint.trajectory, s.t - start);
      blended_off = std::max(blended_off, (s.desired.p - d.p).norm() + (s.desired.v - d.v).norm());
    }
  });
  EXPECT_TRUE(smooth.events.empty());
  const io::RunSummary::Figures& f = smooth.figures;
  EXPECT_LE(blended_off, 1e-12);
  EXPECT_LE(f.whole.tracking_max_m, 3e-3) << "the whole phase, from its first cycle";
  EXPECT_LE(f.whole.friction_use_max, 0.7);
  EXPECT_EQ(f.whole.friction_over_margin_steps, 0);
  EXPECT_LE(f.tension_error_rms_N, 0.1) << "N, after the first second";
  const LoopRun sudden =
      runLoop({"controller.internal_forces=optimal", "controller.internal_feedback=true"}, 1.0);
  EXPECT_GT(sudden.figures.whole.tracking_max_m, 3 * f.whole.tracking_max_m) << "without the ramp";
}

// The pose loop's integral takes out what a wrong arm model leaves steady (a lighter arm than modelled sags),
// its term within its bound.
TEST(ClosedLoop, ThePoseIntegralTakesOutAWrongArmsSag) {
  const std::vector<std::string> lighter = {"controller.internal_forces=optimal", "errors.arm_mass=[0.85, 1]",
                                            "trajectory.ramp=1"};
  std::vector<std::string> with = lighter;
  with.insert(with.end(), {"controller.ki=100", "controller.integral_limit=1"});
  const LoopRun open = runLoop(lighter, 4.0);
  double term_max = 0.0;
  const LoopRun closed = runLoop(with, 4.0, {}, [&](const sim::LoopData& data) {
    term_max = std::max(term_max, 100.0 * data.controller.pose_integral.cwiseAbs().maxCoeff());
  });
  EXPECT_TRUE(closed.events.empty());
  const io::RunSummary::Figures& f = closed.figures;
  EXPECT_GT(open.figures.tracking_rms_m, 5e-3) << "the lighter arm sags";
  EXPECT_LE(f.tracking_rms_m, 2e-3);
  EXPECT_LE(f.tracking_max_m, 3e-3);
  EXPECT_LE(term_max, 1.0 + 1e-12) << "m/s^2: the integral's term within its bound";
  EXPECT_GT(term_max, 0.05);
}

TEST(ClosedLoop, OptimalInternalForcesHoldThreePandasTable) {
  const LoopRun r = runScenario(io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"),
                                                 {"controller.internal_forces=optimal"}),
                                5.0);
  EXPECT_TRUE(r.events.empty()) << r.events.front().message;
  EXPECT_LE(r.figures.whole.friction_use_max, 0.7) << "from the first cooperative cycle";
  EXPECT_LE(r.figures.whole.tension_error_rms_N, 0.3);
  EXPECT_LE(r.figures.tracking_rms_m, 1e-3);
}

// Two PUMAs and two Pandas carry the panel: N = 4, six members at 3 N of compression, twelve internal
// moments; sine and point-to-point.
TEST(ClosedLoop, TwoPumasAndTwoPandasCarryThePanel) {
  const std::string file = test::sourcePath("scenarios/four_arm_panel.yaml");
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {"four arms, sine, friction", {}},
      {"four arms, point to point, friction",
       {"trajectory.type=point_to_point", "trajectory.target=[0.05, 0.05, 0.66]"}},
      {"four arms, sine, weld", {"grasp.type=weld"}}};
  for (const auto& [what, overrides] : runs) {
    const io::Scenario scenario = io::loadScenario(file, overrides);
    ASSERT_EQ(scenario.cell.arms.size(), 4u);
    ASSERT_EQ(scenario.setpoint.internal_moments.size(), 12);
    expectCellFigures(runScenario(scenario, 10.0), what);
  }
}

// The posture task holds a redundant arm's self-motion: carrying the table (welded, so the grasps cannot
// move on it), the arms' joints at the same phase of the sine stay within 2 deg over 20 s; without the task
// (posture gains zero) the self-motion, driven by the arms' own velocity coupling, drifts far or runs a joint
// into its limit.
TEST(ClosedLoop, ThePostureTaskHoldsTheSelfMotion) {
  const auto selfMotion = [](const std::vector<std::string>& overrides, std::string& event) {
    std::vector<std::string> all = {"grasp.type=weld"};
    all.insert(all.end(), overrides.begin(), overrides.end());
    const io::Scenario scenario = io::loadScenario(test::sourcePath("scenarios/three_panda_table.yaml"), all);
    const sim::LoopModel model(scenario.loop);
    sim::LoopData data(model);
    data.setpoint = scenario.setpoint;
    sim::reset(model, data);
    const double period = scenario.setpoint.trajectory.period;
    double start = -1.0, drift = 0.0;
    int next = 1;
    std::array<model::ArmVector, 3> reference;
    for (long k = 0; k < 20000 && event.empty(); ++k) {
      if (const control::SafetyEvent* e = sim::cycle(model, data)) event = e->message;
      const sim::Sample& s = data.sample;
      if (s.mode != control::Mode::kCooperative) continue;
      if (start < 0.0) start = s.t;
      if (std::abs(s.t - (start + next * period)) > 1e-6) continue;  // the same phase, period after period
      for (int i = 0; i < 3; ++i) {
        if (next == 1)
          reference[i] = s.arms[i].q.head(7);
        else
          drift = std::max(drift, (s.arms[i].q.head(7) - reference[i]).cwiseAbs().maxCoeff());
      }
      ++next;
    }
    return drift * 180.0 / M_PI;
  };
  std::string event;
  const double held = selfMotion({}, event);
  EXPECT_TRUE(event.empty()) << event;
  EXPECT_LE(held, 2.0) << "with the posture task";
  std::string free_event;
  const double free = selfMotion({"controller.posture_kp=0", "controller.posture_kv=0"}, free_event);
  EXPECT_TRUE(free > 10.0 || free_event.find("past its range") != std::string::npos)
      << "without the posture task the self-motion drifted only " << free << " deg";
  std::printf("self-motion over 20 s: %.3f deg with the posture task, %.1f deg without%s%s\n", held, free,
              free_event.empty() ? "" : "; then ", free_event.c_str());
}

TEST(ClosedLoop, OtherTrajectoriesAndSetpointsAreTracked) {
  for (const char* type : {"hold", "circle_xy", "circle_yz", "point_to_point"}) {
    const LoopRun r = runLoop({std::string("trajectory.type=") + type, "trajectory.amplitude=0.08",
                               "trajectory.period=4", "controller.internal_tension=-10"},
                              5.0);
    EXPECT_TRUE(r.events.empty()) << type << ": " << r.events.front().message;
    EXPECT_LE(r.figures.tracking_rms_m, 2e-3) << type;
    EXPECT_NEAR(r.figures.tension_meas_mean_N, -10.0, 0.5) << type;
  }
}

// What the live page does: change the trajectory and the tension while the box is carried. The blend keeps
// the desired state continuous, so the arms follow without a trip and the tension moves to the new value.
TEST(ClosedLoop, LiveChangesBlendInWithoutATrip) {
  io::Scenario scenario = test::referenceScenario();
  const sim::LoopModel model(scenario.loop);
  sim::LoopData data(model);
  data.setpoint = scenario.setpoint;
  sim::reset(model, data);
  double max_error = 0.0, max_jump = 0.0;
  Eigen::Vector3d last_desired = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> tension;
  for (long k = 0; k < 7000; ++k) {
    const double t = data.world.mj->time;
    if (k == 1500) io::applyLiveSetting(scenario, data, "controller.internal_tension=-10", t);
    if (k == 2300) {
      io::applyLiveSetting(scenario, data, "trajectory.amplitude=0.08", t);
      io::applyLiveSetting(scenario, data, "trajectory.period=2", t);
    }
    if (k == 3000) io::applyLiveSetting(scenario, data, "trajectory.type=circle_yz", t);
    const control::SafetyEvent* event = sim::cycle(model, data);
    ASSERT_EQ(event, nullptr) << "a safety event at t = " << t << ": " << event->message;
    const sim::Sample& s = data.sample;
    if (s.mode != control::Mode::kCooperative) continue;
    if (last_desired.allFinite()) max_jump = std::max(max_jump, (s.desired.p - last_desired).norm());
    last_desired = s.desired.p;
    if (t > 1.5) max_error = std::max(max_error, (s.desired.p - s.object.p_WC).norm());
    if (t > 3.5) tension.push_back(s.tension_meas[0]);
  }
  EXPECT_LT(max_jump, 1e-3) << "the desired position jumped (m per cycle)";
  EXPECT_LT(max_error, 5e-3);
  ASSERT_FALSE(tension.empty());
  double mean = 0.0;
  for (double v : tension) mean += v / tension.size();
  EXPECT_NEAR(mean, -10.0, 0.5);
  EXPECT_EQ(data.setpoint.trajectory.type, control::TrajectoryType::kCircleYZ);
}

TEST(ClosedLoop, ATorqueTripLatchesWithinOneCycleAndTheRunStaysFinite) {
  const LoopRun r = runLoop({"controller.kp=1e6"}, 2.0);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kTorqueLimit);
  // The first cooperative cycle computes the torque and is the one that latches: it is never sent.
  EXPECT_NEAR(r.events[0].t, r.last_stabilising_t + 0.001, 1e-9);
  EXPECT_LT(r.figures.cooperative_start_s, 0.0) << "no cycle sent cooperative torques";
  EXPECT_TRUE(r.finite);
  EXPECT_NEAR(r.last_t, 2.0 - 0.001, 1e-9) << "the run goes on to the end";
}

// An arm's own limit, below what carrying the box takes on its shoulder (about 50 N m): the monitor latches,
// naming the arm, the joint and that limit; the other arm's limits are its model's.
TEST(ClosedLoop, AnArmsOwnTorqueLimitLatchesNamingTheJoint) {
  const LoopRun r = runLoop({"arms.robot2.torque_limit=[97.6, 30, 89.4, 24.2, 20.1, 21.3, 21.3]"}, 3.0);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kTorqueLimit);
  EXPECT_NE(r.events[0].message.find("robot2 joint 2: commanded torque"), std::string::npos)
      << r.events[0].message;
  EXPECT_NE(r.events[0].message.find("beyond the limit 30.0"), std::string::npos) << r.events[0].message;
  EXPECT_TRUE(r.finite);
}

TEST(ClosedLoop, ADropIsDetected) {
  // No grip and no slip reflex to raise it (the reflex alone holds the box: the test below).
  const LoopRun r = runLoop({"gripper.force=0", "controller.internal_feedback=false"}, 3.0);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kDropped);
  EXPECT_TRUE(r.finite);
}

// Each gripper has its own settings: its force, the opening past which it has dropped the object (its own, or
// a fraction of its gripper's range), and they are checked against its gripper's limits.
TEST(ClosedLoop, EachGripperHasItsOwnForceAndDropRule) {
  double grip_1 = 0.0, grip_2 = 0.0;
  const LoopRun r = runLoop({"arms.robot1.gripper_force=18", "controller.internal_feedback=false"}, 1.0, {},
                            [&](const sim::LoopData& d) {
                              grip_1 = d.sample.grip[0];
                              grip_2 = d.sample.grip[1];
                            });
  EXPECT_TRUE(r.events.empty()) << r.events.front().message;
  EXPECT_EQ(grip_1, 18.0);
  EXPECT_EQ(grip_2, 15.0) << "the other arm keeps gripper.force";

  // robot2's own drop opening below where its gripper closes on the box: robot2, not robot1, dropped it.
  const LoopRun own = runLoop({"arms.robot2.drop_gripper_q=0.01"}, 0.5);
  ASSERT_FALSE(own.events.empty());
  EXPECT_EQ(own.events[0].kind, control::SafetyKind::kDropped);
  EXPECT_EQ(own.events[0].message.rfind("robot2 dropped the object", 0), 0u) << own.events[0].message;
  // A fraction of each gripper's range: 0.1 of the PUMA's [-0.005, 0.068] is 0.0023, closed past at once.
  const LoopRun fraction = runLoop({"safety.drop_gripper_fraction=0.1"}, 0.5);
  ASSERT_FALSE(fraction.events.empty());
  EXPECT_NE(fraction.events[0].message.find("(limit 0.0023)"), std::string::npos) << fraction.events[0].message;
  EXPECT_TRUE(runLoop({"safety.drop_gripper_fraction=0.9"}, 1.0).events.empty()) << "0.9: 0.0607, never reached";

  const auto problem = [](const std::vector<std::string>& overrides) {
    try {
      const sim::LoopModel model(test::referenceScenario(overrides).loop);
    } catch (const sim::SimError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(problem({"arms.robot1.gripper_force=25"}),
            "arms.robot1.gripper_force: expected at most robot1's gripper force limit 21.3 N, got 25");
  EXPECT_EQ(problem({"gripper.force=22"}), "gripper.force: expected at most robot1's gripper force limit 21.3 N, got 22");
  EXPECT_EQ(problem({"arms.robot2.drop_gripper_q=0.09"}),
            "arms.robot2.drop_gripper_q: expected an opening within robot2's gripper range [-0.005, 0.068], got 0.09");
  EXPECT_EQ(problem({"safety.drop_gripper_q=-0.5"}),
            "safety.drop_gripper_q: expected an opening within robot1's gripper range [-0.005, 0.068], got -0.5");
}

// The reference scene's slip reflex, given no grip force at all: the wrist sensors see the pads' friction
// near its margin and the grippers squeeze as hard as that needs, so the box is carried, not dropped.
TEST(ClosedLoop, TheSlipReflexGripsABoxItWasGivenNoGripFor) {
  const LoopRun r = runLoop({"gripper.force=0"}, 3.0);
  EXPECT_TRUE(r.events.empty()) << r.events.front().message;
  EXPECT_TRUE(r.finite);
  EXPECT_LE(r.figures.friction_use_max, 0.75) << "after the first second: held at the margin (0.7)";
  EXPECT_LE(r.figures.tracking_rms_m, 1e-3);
}

// Arms that cannot settle their grasp (here: no gripper is ever slow enough to count as still) latch no_grasp
// after the timeout instead of stabilising for ever.
TEST(ClosedLoop, AGraspThatNeverSettlesLatchesAfterTheTimeout) {
  const LoopRun r = runLoop({"stabilise.speed=0", "safety.stabilise_timeout=0.5"}, 1.0);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kNoGrasp);
  EXPECT_NEAR(r.events[0].t, 0.5, 0.002);
  EXPECT_NE(r.events[0].message.find("did not settle in 0.5 s"), std::string::npos) << r.events[0].message;
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(runLoop({"safety.stabilise_timeout=0.5"}, 1.0).events.empty()) << "the reference grasp settles";
}

TEST(ClosedLoop, ANaNInAMeasurementLatches) {
  double injected_at = -1.0;
  const LoopRun r = runLoop({}, 2.0, [&](control::Measurement<sim::kN>& m) {
    if (m.t >= 1.0 && injected_at < 0.0) {
      injected_at = m.t;
      m.arms[1].q[3] = std::numeric_limits<double>::quiet_NaN();
    }
  });
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kNonFinite);
  EXPECT_DOUBLE_EQ(r.events[0].t, injected_at);
  EXPECT_TRUE(r.finite);
}

}  // namespace

namespace {

using namespace coopmanip;

// Cells of 2, 3, 4 and 8 arms (the synthetic gantry cell, weld grasp): every member holds its own tension (a
// different one each, -6 to -14 N), the object follows the sine, and the cycle allocates nothing.
class ManyArms : public ::testing::TestWithParam<int> {};

TEST_P(ManyArms, CarryTheObjectWithEveryMembersTension) {
  const int n = GetParam();
  const sim::LoopModel model(test::gantryCell(n));
  sim::LoopData data(model);
  const int members = grasp::memberCount(n);
  data.setpoint.internal_tensions = sim::Sample::Types::Tensions::LinSpaced(members, -6.0, -14.0);
  sim::reset(model, data);
  ASSERT_EQ(data.sensing.memberCount(), n == 2 ? 1 : 3 * n - 6);
  io::RunSummary summary;
  double worst_member = 0.0, worst_moment = 0.0;
  std::size_t allocations = 0;
  for (long k = 0; k < 4000; ++k) {
    if (k == 2000 && test::allocationCountingAvailable()) {
      test::AllocationCounter counter;
      for (int j = 0; j < 200; ++j, ++k) sim::cycle(model, data);
      allocations = counter.count();
    }
    if (const control::SafetyEvent* e = sim::cycle(model, data)) FAIL() << e->message;
    summary.add(data.sample);
    const sim::Sample& s = data.sample;
    if (s.mode == control::Mode::kCooperative && s.t > summary.figures().cooperative_start_s + 1.0) {
      worst_member = std::max(worst_member, (s.tension_meas - s.tension_cmd).cwiseAbs().maxCoeff());
      worst_moment = std::max(worst_moment, s.moments_meas.cwiseAbs().maxCoeff());
    }
  }
  const io::RunSummary::Figures f = summary.figures();
  std::printf("%d arms: tracking %.3f mm RMS, %.3f mm max; members within %.4f N; moments within %.4f N m\n",
              n, 1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, worst_member, worst_moment);
  EXPECT_GT(f.window_steps, 2000);
  EXPECT_LE(f.tracking_rms_m, 1e-3) << n << " arms";
  EXPECT_LE(f.tracking_max_m, 3e-3) << n << " arms";
  EXPECT_LE(worst_member, 0.5) << n << " arms: a member's tension off its command";
  EXPECT_LE(worst_moment, 0.2) << n << " arms";
  EXPECT_EQ(allocations, 0u) << n << " arms: the cycle allocated";
  EXPECT_EQ(data.sample.tension_meas.size(), data.sensing.memberCount());
  EXPECT_EQ(data.sample.tension_cmd, data.setpoint.internal_tensions) << "each member its own command";
}

INSTANTIATE_TEST_SUITE_P(Cells, ManyArms, ::testing::Values(2, 3, 4, 8));

// Members listed by the user, in their own order: the controller, the loop's sensing, the signal schema and
// the members' names all take that order, and each member holds the tension given for it.
TEST(ListedMembers, AreHeldInTheirOwnOrder) {
  sim::LoopConfig config = test::gantryCell(4);
  config.members = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};  // the defaults' reverse
  const sim::LoopModel model(config);
  sim::LoopData data(model);
  data.setpoint.internal_tensions = sim::Sample::Types::Tensions::LinSpaced(6, -5.0, -15.0);
  sim::reset(model, data);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(data.sensing.members()(0, k), config.members[k][0]) << k;
    EXPECT_EQ(data.sensing.members()(1, k), config.members[k][1]) << k;
  }
  EXPECT_EQ(io::SignalSchema::of(model).memberPairs(), config.members);
  // The status line and the video's overlay name a member by its arms, in the same order.
  const std::vector<std::string> names = sim::memberNames(model);
  ASSERT_EQ(names.size(), 6u);
  EXPECT_EQ(names[0], "gantry3-gantry4");
  EXPECT_EQ(names[5], "gantry1-gantry2");
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    if (const control::SafetyEvent* e = sim::cycle(model, data)) FAIL() << e->message;
    if (data.sample.mode == control::Mode::kCooperative && data.sample.t > 1.5)
      worst = std::max(worst, (data.sample.tension_meas - data.sample.tension_cmd).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(data.sample.tension_cmd[0], -5.0) << "member [3, 4] has the first tension";
  EXPECT_LE(worst, 0.5);
}

}  // namespace
