// A run of a cell: stepped to its duration, started over exactly, and the same whether its cycles are whole
// or in halves; what it leaves in its folder (io::RunRecord).

#include "coopmanip/run/run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/run_record.hpp"
#include "support/alloc_counter.hpp"
#include "support/gantry_cell.hpp"
#include "support/scratch.hpp"

namespace {

using namespace coopmanip;
namespace fs = std::filesystem;

using test::squeeze;

TEST(Run, StepsToItsDurationAndStartsOverExactly) {
  const sim::LoopModel model(test::gantryCell(3));
  run::Run run(model, squeeze(-10.0), 0.5);
  EXPECT_EQ(run.totalCycles(), 500);
  std::vector<double> first;
  while (!run.done()) {
    ASSERT_EQ(run.step(), nullptr) << run.events().front().message;
    first.push_back(run.sample().object.p_WC.y() + run.sample().tension_meas[0]);
  }
  EXPECT_EQ(run.cycles(), 500);
  EXPECT_NEAR(run.time(), 0.5, 1e-9);
  EXPECT_EQ(run.sample().mode, control::Mode::kCooperative);

  run.reset(squeeze(-10.0));
  EXPECT_EQ(run.cycles(), 0);
  EXPECT_EQ(run.time(), 0.0);
  for (std::size_t k = 0; k < first.size(); ++k) {
    run.step();
    ASSERT_EQ(run.sample().object.p_WC.y() + run.sample().tension_meas[0], first[k]) << "cycle " << k;
  }
}

// Two runs of one model (as threads of a batch would have them) do not disturb each other, and a cycle in
// halves with the controller's own torques is the whole cycle.
TEST(Run, RunsShareTheirModelAndHalvesMakeACycle) {
  const sim::LoopModel model(test::gantryCell(3));
  run::Run a(model, squeeze(-10.0), 0.3), b(model, squeeze(-20.0), 0.3);
  while (!a.done()) {
    a.step();
    b.step();
  }
  EXPECT_NEAR(a.sample().tension_meas[0], -10.0, 0.5);
  EXPECT_NEAR(b.sample().tension_meas[0], -20.0, 0.5);

  run::Run whole(model, squeeze(-10.0), 0.3), halves(model, squeeze(-10.0), 0.3);
  std::size_t allocations = 0;
  while (!whole.done()) {
    test::AllocationCounter counter;
    whole.step();
    halves.sense();
    sim::LoopData& d = halves.data();
    control::step(model.controller, d.controller, d.measurement, d.setpoint, d.output);
    halves.actuate();
    allocations += counter.count();
    ASSERT_EQ(halves.sample().object.p_WC, whole.sample().object.p_WC) << "t = " << whole.sample().t;
  }
  EXPECT_EQ(halves.cycles(), whole.cycles());
  if (test::allocationCountingAvailable()) EXPECT_EQ(allocations, 0u);
}

TEST(RunRecord, LeavesTheLogAndTheSummaryAndKeepsEarlierOnesOnStartingOver) {
  const fs::path folder = coopmanip::test::freshDir("run_record", "three_gantries", true);
  const sim::LoopModel model(test::gantryCell(3));
  run::Run run(model, squeeze(-10.0), 0.2);
  io::RunRecord record(folder.string(), run, "three_gantries");
  while (!run.done()) record.add(run.sample(), run.step());
  EXPECT_EQ(record.finish(), "");
  EXPECT_EQ(record.finish(), "") << "finishing twice is finishing once";
  const auto lines = [](const fs::path& p) {
    std::ifstream in(p);
    std::size_t n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  };
  EXPECT_EQ(lines(folder / "log.csv"), 201u);
  std::ifstream in(folder / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scenario"], "three_gantries");
  EXPECT_EQ(j["control_steps"], 200);
  EXPECT_EQ(j["arms"].size(), 3u);

  run.reset(squeeze(-10.0));
  record.startOver(1, run);
  for (int k = 0; k < 50; ++k) record.add(run.sample(), run.step());
  EXPECT_EQ(record.finish(), "");
  EXPECT_EQ(lines(folder / "log.1.csv"), 201u);
  EXPECT_TRUE(fs::exists(folder / "summary.1.json"));
  EXPECT_EQ(lines(folder / "log.csv"), 51u);
  fs::remove_all(folder);
}

// The same record kept as HDF5 at a tenth of the control rate: log.1.h5 beside the new log.h5 after a reset.
TEST(RunRecord, AnHdf5RecordAtItsLogRateStartsOverBesideTheOldOne) {
  const fs::path folder = coopmanip::test::freshDir("run_record", "three_gantries_h5", true);
  const sim::LoopModel model(test::gantryCell(3));
  run::Run run(model, squeeze(-10.0), 0.2);
  io::LogSettings log;
  log.rate = 100;
  log.format = io::LogFormat::kHdf5;
  io::RunRecord record(folder.string(), run, "three_gantries", log);
  EXPECT_EQ(record.logPath(), (folder / "log.h5").string());
  while (!run.done()) record.add(run.sample(), run.step());
  run.reset(squeeze(-10.0));
  record.startOver(1, run);
  for (int k = 0; k < 50; ++k) record.add(run.sample(), run.step());
  EXPECT_EQ(record.finish(), "");
  EXPECT_EQ(io::readLog((folder / "log.1.h5").string()).rows(), 20u);
  EXPECT_EQ(io::readLog((folder / "log.h5").string()).rows(), 5u);
  EXPECT_FALSE(fs::exists(folder / "log.csv"));
  std::ifstream in(folder / "summary.1.json");
  EXPECT_EQ(nlohmann::json::parse(in)["control_steps"], 200) << "the summary of every cycle";
  fs::remove_all(folder);
}

}  // namespace
