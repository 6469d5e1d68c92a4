// A run's log: the reference cell's columns, one row per appended sample across many chunks, in CSV and HDF5,
// values read back; what a selection of signals and a log rate keep; a header of chosen signals read back.

#include "io/run_log.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "io/input_error.hpp"
#include "io/log_hdf5.hpp"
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
    io::RunLog log(path, twoPumas(), 100);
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
  EXPECT_THROW(io::RunLog log("/nonexistent-dir/log.csv", twoPumas()), io::InputError);
  EXPECT_THROW(io::RunLog log("/nonexistent-dir/log.h5", twoPumas(), io::LogSelection(twoPumas()),
                              io::LogFormat::kHdf5),
               io::InputError);
}

// Samples whose every value says its row: t = k ms, the mode switching at row 40, a stick flag on odd rows.
sim::Sample sampleOf(long k) {
  sim::Sample s;
  for (int i = 0; i < 2; ++i) {
    s.torques[i] = model::ArmVector::Constant(7, 1.5 * (i + 1) + 1e-4 * k);
    s.arms[i].q = model::ArmVector::Constant(7, 0.25);
    s.arms[i].qd = model::ArmVector::Zero(7);
  }
  s.moments_cmd.setZero();
  s.moments_meas.setZero();
  s.t = 0.001 * k;
  s.mode = k < 40 ? control::Mode::kStabilising : k < 20000 ? control::Mode::kCooperative : control::Mode::kSafe;
  s.object.p_WC = Eigen::Vector3d(0.0, 0.15 * std::sin(0.01 * k), 0.4);
  s.tension_meas[0] = -15.0 + 1e-3 * k;
  s.grasp[1].sticking = k % 2 == 1;
  return s;
}

// Rows across several of HDF5's 8192-row chunks and a partial one: every value back, the time in double
// precision (an hour of milliseconds), the rest to single precision, the mode and the flags exact.
TEST(RunLog, AnHdf5LogReadsBackAsItsCsvTwin) {
  const std::string csv = test::writeTempFile("twin.csv", ""), h5 = test::writeTempFile("twin.h5", "");
  const long rows = 20100;
  {
    io::RunLog a(csv, twoPumas(), 1000);
    io::RunLog b(h5, twoPumas(), io::LogSelection(twoPumas()), io::LogFormat::kHdf5, {"cell", "arms: []", "", "<mujoco/>", 1000});
    for (long k = 0; k < rows; ++k) {
      const sim::Sample s = sampleOf(k + (k > 20000 ? 3600000 : 0));  // the last rows an hour in
      a.append(s);
      b.append(s);
    }
  }
  ASSERT_TRUE(io::isHdf5File(h5));
  ASSERT_FALSE(io::isHdf5File(csv));
  const io::LogTable x = io::readLog(csv), y = io::readLog(h5);
  ASSERT_EQ(x.columns, y.columns);
  ASSERT_EQ(x.rows(), static_cast<std::size_t>(rows));
  ASSERT_EQ(y.rows(), static_cast<std::size_t>(rows));
  EXPECT_EQ(y.units[y.column("obj_x")], "m");
  EXPECT_EQ(y.units[y.column("tau1_1")], "N m or N");
  for (std::size_t r = 0; r < x.rows(); r += 7) {
    for (std::size_t c = 0; c < x.columns.size(); ++c) {
      const double v = x.at(r, c), w = y.at(r, c);
      if (std::isnan(v)) {  // a value the samples leave unset: a NaN stays a NaN
        ASSERT_TRUE(std::isnan(w)) << x.columns[c] << " row " << r;
        continue;
      }
      if (x.columns[c] == "mode" || x.columns[c].rfind("stuck_", 0) == 0)
        ASSERT_EQ(v, w) << x.columns[c] << " row " << r;
      else if (x.columns[c] == "t")  // the CSV's 9 digits are the coarser
        ASSERT_NEAR(v, w, 1e-9 * std::max(1.0, std::abs(v))) << " row " << r;
      else
        ASSERT_NEAR(v, w, 1e-7 * std::max(1.0, std::abs(v))) << x.columns[c] << " row " << r;
    }
  }
  EXPECT_EQ(y.at(rows - 1, y.column("mode")), static_cast<double>(control::Mode::kSafe));
  EXPECT_EQ(y.at(rows - 1, y.column("t")), 0.001 * (rows - 1 + 3600000)) << "the time to the bit";
  // The CSV written back from the table is the CSV the log wrote.
  std::ifstream in(csv);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(io::csvText(x), text);
}

io::LogSettings settings(double rate, std::vector<std::string> signals) {
  io::LogSettings s;
  s.rate = rate;
  s.signals = std::move(signals);
  s.source = "cell.yaml";
  return s;
}

TEST(LogSelection, KeepsTimeAndWhatThePatternsMatchInTheSchemasOrder) {
  const io::SignalSchema cell = twoPumas();
  const io::LogSelection s(cell, settings(100, {"tension_*", "obj_?", "arm.torque"}), 1000);
  EXPECT_EQ(s.every, 10);
  const std::vector<std::string>& c = s.schema.columns();
  ASSERT_EQ(c.size(), 1u + 3 + 3 + 14);  // t; obj_x..z; tension_cmd, _meas, _sensed; 14 torques
  EXPECT_EQ(c[0], "t");
  EXPECT_EQ(c[1], "obj_x");
  EXPECT_EQ(c[4], "tension_cmd");
  EXPECT_EQ(c[6], "tau1_1");
  EXPECT_EQ(c.back(), "tension_sensed");
  for (std::size_t k = 0; k < c.size(); ++k) EXPECT_EQ(cell.columns()[s.source[k]], c[k]);
  ASSERT_NE(s.schema.find("arm.torque", 1), nullptr);
  EXPECT_EQ(s.schema.find("arm.torque", 1)->columns.size(), 7u);
  EXPECT_EQ(s.schema.find("object.orientation"), nullptr) << "obj_? matches obj_x, not obj_qw";
}

TEST(LogSelection, ARateThatDoesNotDivideOrAPatternThatMatchesNothingIsNamed) {
  const io::SignalSchema cell = twoPumas();
  for (double rate : {300.0, 2000.0, 0.3, -1.0}) {
    try {
      io::LogSelection(cell, settings(rate, {}), 1000);
      ADD_FAILURE() << rate << " Hz accepted";
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.field(), "run.log_rate");
      EXPECT_NE(std::string(e.what()).find("divides the control rate (1000 Hz"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(io::LogSelection(cell, settings(1000, {}), 1000).every, 1);
  EXPECT_EQ(io::LogSelection(cell, settings(0.5, {}), 1000).every, 2000);
  try {
    io::LogSelection(cell, settings(0, {"obj_*", "tension_measured"}), 1000);
    ADD_FAILURE() << "a pattern matching nothing accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.field(), "run.log_signals");
    EXPECT_NE(std::string(e.what()).find("'tension_measured', which matches none"), std::string::npos) << e.what();
  }
}

TEST(RunLog, ARateKeepsTheFirstCycleAndEveryKthAfter) {
  const io::SignalSchema cell = twoPumas();
  const std::string path = test::writeTempFile("decimated.csv", "");
  {
    io::RunLog log(path, cell, io::LogSelection(cell, settings(100, {"tension_meas"}), 1000), io::LogFormat::kCsv);
    for (long k = 0; k < 1005; ++k) log.append(sampleOf(k));
    EXPECT_EQ(log.rows(), 101u);
  }
  const io::LogTable t = io::readLog(path);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t", "tension_meas"}));
  ASSERT_EQ(t.rows(), 101u);
  for (std::size_t r = 0; r < t.rows(); ++r) EXPECT_NEAR(t.at(r, 1), -15.0 + 1e-2 * r, 1e-9);
}

TEST(RunLog, AChosenSignalsHeaderReadsBackIntoItsSchema) {
  const io::SignalSchema cell = twoPumas();
  const io::LogSelection s(cell, settings(0, {"tau2_*", "grip_2", "moment_meas_3"}), 1000);
  const io::SignalSchema back = io::SignalSchema::fromHeader(s.schema.columns(), {"robot1", "robot2"});
  EXPECT_EQ(back.columns(), s.schema.columns());
  ASSERT_NE(back.find("arm.torque", 1), nullptr);
  EXPECT_EQ(back.find("arm.torque", 1)->labels[6], "joint 7");
  EXPECT_EQ(back.armNames()[1], "robot2");
  EXPECT_THROW(io::SignalSchema::fromHeader({"t", "bogus"}), std::invalid_argument);
  EXPECT_THROW(io::SignalSchema::fromHeader({"obj_x", "t"}), std::invalid_argument);
}

TEST(ReadLog, AFileThatIsNoLogIsAnInputError) {
  EXPECT_THROW(io::readLog("/nonexistent/log.h5"), io::InputError);
  const std::string text = test::writeTempFile("notalog.csv", "t,x\n0,fast\n");
  try {
    io::readLog(text);
    ADD_FAILURE();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: x: expected a number, got 'fast'"), std::string::npos) << e.what();
  }
}

}  // namespace
