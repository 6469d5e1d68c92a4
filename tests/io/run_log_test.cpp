// log.csv: the reference cell's columns, one row per appended sample across many chunks, values read back.

#include "io/run_log.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "io/input_error.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

// The reference cell's schema: two PUMAs of seven joints (six and the gripper).
io::SignalSchema twoPumas() { return io::SignalSchema({"robot1", "robot2"}, {7, 7}, {{0, 1}}, 5); }

TEST(RunLog, EveryRowIsWrittenAndReadsBack) {
  const std::string path = test::writeTempFile("log.csv", "");
  const long rows = 2500;  // several chunks of 100 and a partial one
  {
    io::CsvLog log(path, twoPumas(), 100);
    sim::Sample s;
    for (int i = 0; i < 2; ++i) {
      s.torques[i] = model::ArmVector::Constant(7, 1.5 * (i + 1));
      s.arms[i].q = model::ArmVector::Constant(7, 0.25);
      s.arms[i].qd = model::ArmVector::Zero(7);
    }
    s.moments_cmd.setZero();
    s.moments_meas.setZero();
    for (long k = 0; k < rows; ++k) {
      s.t = 0.001 * k;
      s.mode = k < 40 ? control::Mode::kStabilising : control::Mode::kCooperative;
      s.object.p_WC = Eigen::Vector3d(0.0, 0.15 * std::sin(0.01 * k), 0.4);
      s.tension_meas[0] = -15.0 + 1e-3 * k;
      s.grasp[1].friction_use = 0.123456789;
      log.append(s);
    }
    EXPECT_EQ(log.rows(), static_cast<std::size_t>(rows));
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  ASSERT_EQ(header, twoPumas().columns());
  const auto col = [&](const char* name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  long count = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << "row " << count;
    EXPECT_NEAR(std::stod(cells[col("t")]), 0.001 * count, 1e-12);
    EXPECT_EQ(cells[col("mode")], count < 40 ? "stabilising" : "cooperative");
    EXPECT_NEAR(std::stod(cells[col("obj_y")]), 0.15 * std::sin(0.01 * count), 1e-9);
    EXPECT_NEAR(std::stod(cells[col("tension_meas")]), -15.0 + 1e-3 * count, 1e-7);
    EXPECT_EQ(cells[col("tau2_7")], "3");
    EXPECT_EQ(cells[col("friction_use_2")], "0.123456789");
    ++count;
  }
  EXPECT_EQ(count, rows);
}

TEST(RunLog, AnUnwritableFileIsAClearError) {
  EXPECT_THROW(io::CsvLog log("/nonexistent-dir/log.csv", twoPumas()), io::InputError);
}

}  // namespace
