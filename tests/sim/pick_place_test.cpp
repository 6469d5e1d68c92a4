// Pick and place in the real MuJoCo scene (scenarios/pick_place_box.yaml): two PUMAs take the box off one
// table and set it on another 0.3 m away and 5 cm higher, through every phase, each switched by what the
// controller measures; the supports carry what the arms do not while the load moves.

#include <gtest/gtest.h>

#include <cmath>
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
};

struct PickPlaceRun {
  std::vector<Cycle> cycles;
  io::TaskSummary::Figures figures;
  std::vector<control::SafetyEvent> events;
  double weight = 0.0;
};

PickPlaceRun runPickPlace(const std::vector<std::string>& overrides = {}) {
  const io::Scenario s = io::loadScenario(test::sourcePath("scenarios/pick_place_box.yaml"), overrides);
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
    for (std::size_t i = 0; i < model.world.arms.size(); ++i) {
      sensed += o.sensed ? o.f_sensed[3 * i + 2] : std::nan("");
      simulated += sample.grasp[i].f_W.z();
    }
    out.cycles.push_back({sample.t, sample.phase, sample.load_share, sample.support_force.z(), sensed, simulated});
  }
  out.events = summary.events();
  out.figures = summary.task()->figures(out.events);
  return out;
}

const PickPlaceRun& referenceRun() {
  static const PickPlaceRun run = runPickPlace();
  return run;
}

double start(const PickPlaceRun& r, TaskPhase p) { return r.figures.start_s[static_cast<int>(p)]; }

TEST(PickAndPlace, TheBoxGoesFromTableToTableThroughEveryPhaseInOrder) {
  const PickPlaceRun& r = referenceRun();
  ASSERT_TRUE(r.events.empty()) << r.events.front().message;
  std::vector<TaskPhase> seen;
  for (const Cycle& c : r.cycles)
    if (seen.empty() || seen.back() != c.phase) seen.push_back(c.phase);
  const std::vector<TaskPhase> every(std::begin(control::kTaskPhases), std::end(control::kTaskPhases));
  EXPECT_EQ(seen, every) << "each phase once, in order";
  EXPECT_TRUE(r.figures.success);
  EXPECT_EQ(r.figures.last_phase, "done");
}

TEST(PickAndPlace, ItPlacesWithinThreeMillimetresAndOneDegreeAndTouchesDownGently) {
  const io::TaskSummary::Figures& f = referenceRun().figures;
  EXPECT_LT(f.placement_error_m, 0.003);
  EXPECT_LT(f.placement_error_deg, 1.0);
  EXPECT_LT(f.object_speed_end_mps, 1e-3) << "at rest on the second table";
  EXPECT_LE(f.touchdown_force_N, 2.0 * f.object_weight_N);
  EXPECT_GT(f.touchdown_force_N, 0.5 * f.object_weight_N) << "the second table did take it";
  EXPECT_LT(f.load_slip_m, 0.002);
}

TEST(PickAndPlace, TheInternalForcesStayWithinHalfANewtonInEveryPhaseThatCarries) {
  const io::TaskSummary::Figures& f = referenceRun().figures;
  for (TaskPhase p : {TaskPhase::kLoad, TaskPhase::kLift, TaskPhase::kCarry, TaskPhase::kPlace, TaskPhase::kUnload})
    EXPECT_LT(f.tension_error_rms_N[static_cast<int>(p)], 0.5) << control::taskPhaseName(p);
}

// The load transfer model (docs/theory.md): the arms are asked for s m g, the support gives the rest; the
// wrist sensors feel what the arms carry.
TEST(PickAndPlace, TheSupportsCarryWhatTheArmsAreNotAskedFor) {
  const PickPlaceRun& r = referenceRun();
  const double load_end = start(r, TaskPhase::kLift), unload = start(r, TaskPhase::kUnload);
  const double release = start(r, TaskPhase::kRelease);
  int checked = 0;
  for (const Cycle& c : r.cycles) {
    // Between the impacts, the arms and the supports together hold the box's weight, and the wrists feel
    // what the arms hold (the simulator's grasp wrenches).
    const bool quiet = (c.phase == TaskPhase::kLoad && c.t > start(r, TaskPhase::kLoad) + 0.2) ||
                       (c.phase == TaskPhase::kUnload && c.t > unload + 0.2);
    if (!quiet) continue;
    ++checked;
    EXPECT_NEAR(c.support_z + c.weight_on_arms_z, r.weight, 0.1 * r.weight) << "t = " << c.t;
    EXPECT_NEAR(c.sensed_z, c.weight_on_arms_z, 0.05 * r.weight) << "t = " << c.t;
  }
  EXPECT_GT(checked, 1000);
  for (const Cycle& c : r.cycles) {
    if (c.t > load_end - 0.02 && c.t < load_end) {
      EXPECT_LT(c.support_z, 0.05 * r.weight) << "lifted off: the arms carry it all, t = " << c.t;
    }
    if (c.t > release - 0.02 && c.t < release) {
      EXPECT_NEAR(c.support_z, r.weight, 0.1 * r.weight) << "unloaded: the table carries it all, t = " << c.t;
      EXPECT_LT(c.load_share, 0.025) << "the ramp at its end";
    }
  }
}

TEST(PickAndPlace, APlaceInTheAirNeverTouchesDownAndTimesOutNamingThePhase) {
  // 10 cm above the second table: the guarded descent stops 5 cm below the target, still in the air.
  const PickPlaceRun r = runPickPlace({"task.place.position=[0.2, 0.005, 0.555]", "task.timeout.place=4"});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, control::SafetyKind::kPhaseTimeout);
  EXPECT_EQ(r.events[0].message.rfind("place: not done in 4.0 s", 0), 0u) << r.events[0].message;
  EXPECT_NEAR(r.events[0].t, start(r, TaskPhase::kPlace) + 4.0, 0.01);
  EXPECT_FALSE(r.figures.success);
  EXPECT_EQ(r.figures.last_phase, "place");
}

}  // namespace
