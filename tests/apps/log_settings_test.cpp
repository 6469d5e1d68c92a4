// A run's log as its settings ask (run.log_format, run.log_rate, run.log_signals), on the real run through
// the command line: the same values at the same times in CSV and HDF5, a log rate's rows every tenth row of the
// full log, chosen signals, an HDF5 run cut off readable, plots and studies from HDF5 logs, bad settings.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/run_log.hpp"
#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;

CommandResult coopmanip(const std::string& args) { return runCommand(std::string(COOPMANIP_BIN) + " " + args); }

std::string freshDir(const std::string& name) { return coopmanip::test::freshDir("log_settings", name, false); }

std::vector<std::vector<std::string>> csvRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      cells.push_back(line.substr(a, b - a));
    }
    rows.push_back(cells);
  }
  return rows;
}

TEST(LogSettings, CsvAndHdf5HoldTheSameValuesAtTheSameTimes) {
  const std::string csv = freshDir("csv"), h5 = freshDir("hdf5");
  ASSERT_EQ(coopmanip("run --headless --duration 2 --out " + csv).exit_code, 0);
  const CommandResult r = coopmanip("run --headless --duration 2 --log-format hdf5 --out " + h5);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("(log.h5, summary.json)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(h5 + "/log.csv"));
  const coopmanip::io::LogTable a = coopmanip::io::readLog(csv + "/log.csv");
  const coopmanip::io::LogTable b = coopmanip::io::readLog(h5 + "/log.h5");
  ASSERT_EQ(a.columns, b.columns);
  ASSERT_EQ(a.rows(), 2000u);
  ASSERT_EQ(b.rows(), 2000u);
  for (std::size_t row = 0; row < a.rows(); ++row)
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      const double v = a.at(row, c), w = b.at(row, c);
      // Single precision in HDF5 (but the time), 9 digits in the CSV.
      ASSERT_NEAR(v, w, 1.2e-7 * std::max(1.0, std::abs(v))) << a.columns[c] << " at row " << row;
    }
  EXPECT_EQ(b.at(1999, b.column("mode")), a.at(1999, a.column("mode")));
}

TEST(LogSettings, ALogRateKeepsEveryTenthRowOfTheFullLogAndTheChosenSignals) {
  const std::string full = freshDir("full"), thin = freshDir("thin");
  ASSERT_EQ(coopmanip("run --headless --duration 1.5 --out " + full).exit_code, 0);
  const CommandResult r = coopmanip("run --headless --duration 1.5 --set run.log_rate=100 --set "
                                    "'run.log_signals=[obj_*, tension_*, arm.torque]' --out " + thin);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto all = csvRows(full + "/log.csv"), kept = csvRows(thin + "/log.csv");
  ASSERT_EQ(all.size(), 1501u);
  ASSERT_EQ(kept.size(), 151u) << "the first cycle and every tenth after";
  const std::vector<std::string>& header = kept[0];
  EXPECT_EQ(header[0], "t");
  EXPECT_EQ(header.size(), 1u + 7 + 3 + 14);  // t, obj_x ... obj_qz, three tensions, 14 torques
  std::vector<std::size_t> from;
  for (const std::string& column : header) {
    const auto at = std::find(all[0].begin(), all[0].end(), column);
    ASSERT_NE(at, all[0].end()) << column;
    from.push_back(static_cast<std::size_t>(at - all[0].begin()));
  }
  for (std::size_t row = 1; row < kept.size(); ++row)
    for (std::size_t c = 0; c < header.size(); ++c)
      ASSERT_EQ(kept[row][c], all[1 + 10 * (row - 1)][from[c]]) << header[c] << " at row " << row;
  // The summary is still computed from every cycle: the same figures.
  const auto figures = [](const std::string& path) {
    std::ifstream in(path);
    nlohmann::json j = nlohmann::json::parse(in);
    j.erase("wall_s");
    j.erase("realtime_factor");
    return j;
  };
  EXPECT_EQ(figures(full + "/summary.json"), figures(thin + "/summary.json"));
}

// Killed outright (no chance to close its file), an HDF5 run leaves every whole chunk it had written readable.
TEST(LogSettings, AnHdf5RunCutOffKeepsEveryChunkItWrote) {
  const std::string out = freshDir("cut");
  fs::create_directories(out);
  coopmanip::test::Spawned run(std::string(COOPMANIP_BIN) +
                               " run --no-web --slowdown 0.25 --duration 60 --log-format hdf5 --out " + out);
  const fs::path log = fs::path(out) / "log.h5";
  // A log of one row is its header and attributes: the first chunk (8192 cycles: 2 s at 4x real time) makes
  // the file 100 kB larger than that at least; the next is 2 s away: kill between the two.
  const std::string empty = freshDir("cut_empty");
  ASSERT_EQ(coopmanip("run --headless --duration 0.001 --log-format hdf5 --out " + empty).exit_code, 0);
  const auto header = fs::file_size(fs::path(empty) / "log.h5");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::error_code ec;
  while ((!fs::exists(log, ec) || fs::file_size(log, ec) < header + 100000) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  run.signal(SIGKILL);
  EXPECT_EQ(run.wait(), -1);
  const coopmanip::io::LogTable t = coopmanip::io::readLog(log.string());
  ASSERT_GE(t.rows(), 8192u) << run.err();
  EXPECT_EQ(t.rows() % 8192, 0u);
  const int time = t.column("t"), y = t.column("obj_y");
  for (std::size_t r = 0; r < t.rows(); ++r) {
    ASSERT_NEAR(t.at(r, time), 0.001 * r, 1e-9);
    ASSERT_TRUE(std::isfinite(t.at(r, y)));
  }
}

TEST(LogSettings, PlotsAndStudiesReadHdf5Logs) {
  const std::string run = freshDir("plotted");
  ASSERT_EQ(coopmanip("run --headless --duration 1.5 --log-format hdf5 --out " + run).exit_code, 0);
  const CommandResult p = coopmanip("plot " + run + " --size 400x300");
  ASSERT_EQ(p.exit_code, 0) << p.out << p.err;
  for (const char* png : {"object_position.png", "internal_tension.png", "grasp_friction_use.png", "arm_torques_robot1.png"})
    EXPECT_GT(fs::file_size(fs::path(run) / png), 1000u) << png;
  for (const auto& f : fs::directory_iterator(run)) EXPECT_NE(f.path().extension(), ".csv") << f.path();

  const std::string study = coopmanip::test::writeTempFile(
      "two_gains.yaml", "scenario: " + std::string(COOPMANIP_SOURCE_DIR) +
                            "/scenarios/two_puma_box.yaml\nduration: 0.3\nparameters:\n  controller.kp: [20, 30]\n");
  const std::string out = freshDir("study");
  const CommandResult b = coopmanip("batch " + study + " --jobs 2 --keep-logs --log-format hdf5 --out " + out);
  ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
  for (const char* c : {"000000", "000001"}) {
    const fs::path log = fs::path(out) / "cases" / c / "log.h5";
    ASSERT_TRUE(fs::exists(log)) << log;
    EXPECT_EQ(coopmanip::io::readLog(log.string()).rows(), 300u) << c;
  }
}

TEST(LogSettings, BadLogSettingsAreOneLineNamingTheFieldAndExit2) {
  const std::string run = "run --headless --duration 0.1 --out " + freshDir("bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {run + " --set run.log_rate=300", "run.log_rate: expected a rate that divides the control rate (1000 Hz"},
      {run + " --set 'run.log_signals=[obj_*, torque_of_everything]'", "run.log_signals: expected signal names"},
      {run + " --set run.log_format=xml", "run.log_format: expected one of: csv, hdf5, got 'xml'"},
      {run + " --log-format xml", "--log-format: xml not in {csv,hdf5}"},
      {"batch " + std::string(COOPMANIP_SOURCE_DIR) + "/studies/gain_sweep.yaml --log-format parquet --out " +
           freshDir("bad_study"),
       "--log-format: parquet not in {csv,hdf5}"}};
  for (const auto& [args, says] : cases) {
    const CommandResult r = coopmanip(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
  }
}

}  // namespace
