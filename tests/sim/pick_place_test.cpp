// Pick and place in the real MuJoCo scenes: two PUMAs take the box off one table and set it on another 0.3 m
// away and 5 cm higher (scenarios/pick_place_box.yaml); three Pandas lift a table top off a rack and lay it on
// a fixture turned 90 deg about the vertical (scenarios/pick_place_table.yaml). Each goes through every phase,
// each switched by what the controller measures; the supports carry what the arms do not while the load moves.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "coopmanip/run/run.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "support/cell_yaml.hpp"

namespace {

using namespace coopmanip;
using control::TaskPhase;

// What the tests read of each cycle.
struct Cycle {
  double t;
  TaskPhase phase;
  double load_share, support_z, sensed_z, weight_on_arms_z;
  double object_z;
  std::vector<Eigen::Vector3d> grasp_points, squeeze_axes;  // the hands' grasp sites and grasp z axes, world
};

struct PickPlaceRun {
  std::vector<Cycle> cycles;
  io::TaskSummary::Figures figures;
  std::vector<control::SafetyEvent> events;
  double weight = 0.0;
};

PickPlaceRun runPickPlace(const std::string& cell, const std::vector<std::string>& overrides = {}) {
  const io::Scenario s = io::loadScenario(test::sourcePath("scenarios/" + cell + ".yaml"), overrides);
  const sim::LoopModel model(s.loop);
  run::Run run(model, s.setpoint, s.duration);
  io::RunSummary summary;
  summary.describeCell(model, run.data());
  PickPlaceRun out;
  out.weight = s.cell.object.mass * 9.8;
  while (!run.done()) {
    if (const control::SafetyEvent* e = run.step()) summary.addEvent(*e);
    const sim::Sample& sample = run.sample();
    summary.add(sample);
    const control::ControlOutput<sim::kN>& o = run.data().output;
    double sensed = 0.0, simulated = 0.0;
    std::vector<Eigen::Vector3d> points, axes;
    for (std::size_t i = 0; i < model.world.arms.size(); ++i) {
      sensed += o.sensed ? o.f_sensed[3 * i + 2] : std::nan("");
      simulated += sample.grasp[i].f_W.z();
      points.push_back(sample.grasp[i].p_WG);
      axes.push_back(sample.grasp[i].z_W);
    }
    out.cycles.push_back({sample.t, sample.phase, sample.load_share, sample.support_force.z(), sensed, simulated,
                          sample.object.p_WC.z(), points, axes});
  }
  out.events = summary.events();
  out.figures = summary.task()->figures(out.events);
  return out;
}

// Each shipped pick and place, run once for all the tests that read it.
const PickPlaceRun& shippedRun(const std::string& cell) {
  static std::map<std::string, PickPlaceRun> runs;
  auto found = runs.find(cell);
  if (found == runs.end()) found = runs.emplace(cell, runPickPlace(cell)).first;
  return found->second;
}

class ShippedPickAndPlace : public ::testing::TestWithParam<const char*> {
 protected:
  const PickPlaceRun& run() const { return shippedRun(GetParam()); }
};

double start(const PickPlaceRun& r, TaskPhase p) { return r.figures.start_s[static_cast<int>(p)]; }

TEST_P(ShippedPickAndPlace, TheObjectGoesFromSupportToSupportThroughEveryPhaseInOrder) {
  const PickPlaceRun& r = run();
  ASSERT_TRUE(r.events.empty()) << r.events.front().message;
  std::vector<TaskPhase> seen;
  for (const Cycle& c : r.cycles)
    if (seen.empty() || seen.back() != c.phase) seen.push_back(c.phase);
  const std::vector<TaskPhase> every(std::begin(control::kTaskPhases), std::end(control::kTaskPhases));
  EXPECT_EQ(seen, every) << "each phase once, in order";
  EXPECT_TRUE(r.figures.success);
  EXPECT_EQ(r.figures.last_phase, "done");
}

// The placement error is against task.place, turn included (the table top's quarter turn).
TEST_P(ShippedPickAndPlace, ItPlacesWithinThreeMillimetresAndOneDegreeAndTouchesDownGently) {
  const io::TaskSummary::Figures& f = run().figures;
  EXPECT_LT(f.placement_error_m, 0.003);
  EXPECT_LT(f.placement_error_deg, 1.0);
  EXPECT_LT(f.object_speed_end_mps, 1e-3) << "at rest on the second support";
  EXPECT_LE(f.touchdown_force_N, 2.0 * f.object_weight_N);
  EXPECT_GT(f.touchdown_force_N, 0.5 * f.object_weight_N) << "the second support did take it";
  EXPECT_LT(f.load_slip_m, 0.002);
}

TEST_P(ShippedPickAndPlace, TheInternalForcesStayWithinHalfANewtonInEveryPhaseThatCarries) {
  const io::TaskSummary::Figures& f = run().figures;
  for (TaskPhase p : {TaskPhase::kLoad, TaskPhase::kLift, TaskPhase::kCarry, TaskPhase::kPlace, TaskPhase::kUnload})
    EXPECT_LT(f.tension_error_rms_N[static_cast<int>(p)], 0.5) << control::taskPhaseName(p);
}

// The load transfer model (docs/theory.md): the arms are asked for s m g, the support gives the rest (and the
// few per cent the pose loop, holding the object where it rested, keeps pressed on it until the lift); the
// wrist sensors feel what the arms carry.
TEST_P(ShippedPickAndPlace, TheSupportsCarryWhatTheArmsAreNotAskedFor) {
  const PickPlaceRun& r = run();
  const double load_end = start(r, TaskPhase::kLift), unload = start(r, TaskPhase::kUnload);
  const double release = start(r, TaskPhase::kRelease);
  int checked = 0;
  for (const Cycle& c : r.cycles) {
    // Between the impacts, the arms and the supports together hold the object's weight, and the wrists feel
    // what the arms hold (the simulator's grasp wrenches). A PUMA's fingers press the box onto its table until
    // its palm meets the box: the table gives back that press as the box rocks for the load's first 0.3 s.
    const bool quiet = (c.phase == TaskPhase::kLoad && c.t > start(r, TaskPhase::kLoad) + 0.3) ||
                       (c.phase == TaskPhase::kUnload && c.t > unload + 0.2);
    if (!quiet) continue;
    ++checked;
    if (c.phase == TaskPhase::kLoad)
      EXPECT_NEAR(c.support_z, (1.0 - c.load_share) * r.weight, 0.1 * r.weight) << "t = " << c.t;
    EXPECT_NEAR(c.support_z + c.weight_on_arms_z, r.weight, 0.1 * r.weight) << "t = " << c.t;
    EXPECT_NEAR(c.sensed_z, c.weight_on_arms_z, 0.05 * r.weight) << "t = " << c.t;
  }
  EXPECT_GT(checked, 1000);
  for (const Cycle& c : r.cycles) {
    if (c.t > load_end - 0.02 && c.t < load_end) {
      EXPECT_LT(c.support_z, 0.08 * r.weight) << "loaded: the arms carry (almost) all of it, t = " << c.t;
    }
    if (c.t > load_end + 0.1 && c.t < load_end + 0.2) {
      EXPECT_EQ(c.support_z, 0.0) << "lifted off, t = " << c.t;
    }
    if (c.t > release - 0.02 && c.t < release) {
      EXPECT_NEAR(c.support_z, r.weight, 0.1 * r.weight) << "unloaded: the support carries it all, t = " << c.t;
      EXPECT_LT(c.load_share, 0.025) << "the ramp at its end";
    }
  }
}

// The grippers close with the hands held where they arrived: no hand moves off its squeeze axis (a PUMA's
// hand rises along it to meet the box with its palm as its finger closes), and the object stays on its support.
TEST_P(ShippedPickAndPlace, TheHandsStayWhereTheyArrivedWhileTheGrippersClose) {
  const PickPlaceRun& r = run();
  const Cycle* first = nullptr;
  int checked = 0;
  double support = 0.0;
  for (const Cycle& c : r.cycles) {
    if (c.phase != TaskPhase::kGrasp) continue;
    if (!first) first = &c;
    ++checked;
    for (std::size_t i = 0; i < c.grasp_points.size(); ++i) {
      const Eigen::Vector3d moved = c.grasp_points[i] - first->grasp_points[i];
      const Eigen::Vector3d& z = c.squeeze_axes[i];
      EXPECT_LT((moved - z * z.dot(moved)).norm(), 0.002) << "hand " << i << ", t = " << c.t;
    }
    EXPECT_NEAR(c.object_z, first->object_z, 0.001) << "t = " << c.t;
    support += c.support_z;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(support / checked, 0.9 * r.weight) << "on average over the phase (the pads' impacts rock it)";
}

INSTANTIATE_TEST_SUITE_P(Cells, ShippedPickAndPlace, ::testing::Values("pick_place_box", "pick_place_table"),
                         [](const ::testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

TEST(PickAndPlace, APlaceInTheAirNeverTouchesDownAndTimesOutNamingThePhase) {
  // 10 cm above the second table: the guarded descent stops 5 cm below the target, still in the air.
  const PickPlaceRun r = runPickPlace("pick_place_box", {"task.place.position=[0.2, 0.005, 0.555]", "task.timeout.place=4"});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kPhaseTimeout);
  EXPECT_EQ(r.events[0].message.rfind("place: not done in 4.0 s", 0), 0u) << r.events[0].message;
  EXPECT_NEAR(r.events[0].t, start(r, TaskPhase::kPlace) + 4.0, 0.01);
  EXPECT_FALSE(r.figures.success);
  EXPECT_EQ(r.figures.last_phase, "place");
}

}  // namespace
