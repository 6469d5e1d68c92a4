// `coopmanip batch` as a user runs it: results.csv, the same figures whatever the jobs or the shard, resuming
// after Ctrl-C or a crash, merging shards, plots, and the one-line errors.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;

CommandResult coopmanip(const std::string& args) {
  return runCommand(std::string(COOPMANIP_BIN) + " " + args);
}

std::string freshDir(const std::string& name) { return coopmanip::test::freshDir("batch", name, false); }

const std::string kScenario = std::string(COOPMANIP_SOURCE_DIR) + "/scenarios/two_puma_box.yaml";

// Six short cases: three position gains by two object masses.
std::string sixCases(const std::string& name, double duration = 0.4) {
  return coopmanip::test::writeTempFile(
      name + ".yaml", "scenario: " + kScenario + "\nduration: " + std::to_string(duration) +
                          "\nparameters:\n  controller.kp: [20, 30, 45]\n  errors.object_mass: [1.0, 1.1]\n");
}

struct Table {
  std::vector<std::string> header;
  std::map<long, std::map<std::string, std::string>> rows;  // case -> column -> value
  std::vector<long> order;                                  // the cases in file order
};

Table readResults(const std::string& dir) {
  Table t;
  std::ifstream in(dir + "/results.csv");
  std::string line;
  std::getline(in, line);
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    t.header.push_back(line.substr(a, b - a));
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted) {
        cells.push_back(cell);
        cell.clear();
      } else
        cell += c;
    }
    cells.push_back(cell);
    EXPECT_EQ(cells.size(), t.header.size()) << line;
    const long index = std::stol(cells[0]);
    t.order.push_back(index);
    for (std::size_t i = 0; i < cells.size() && i < t.header.size(); ++i)
      t.rows[index][t.header[i]] = cells[i];
  }
  return t;
}

// Every column but the wall time: what a case computed.
std::map<std::string, std::string> figures(std::map<std::string, std::string> row) {
  row.erase("wall_s");
  return row;
}

TEST(BatchCommand, RunsEveryCaseIntoOneRowEachWithItsParametersAndFigures) {
  const std::string out = freshDir("whole");
  const CommandResult r = coopmanip("batch " + sixCases("whole") + " --jobs 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("6 cases run"), std::string::npos) << r.out;
  const Table t = readResults(out);
  ASSERT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.order, (std::vector<long>{0, 1, 2, 3, 4, 5})) << "the finished table is in case order";
  for (const char* column :
       {"case", "repeat", "controller.kp", "errors.object_mass", "tracking_rms_m",
        "cooperative_phase.grasp_slip_max_m", "friction_use_max", "status", "message", "wall_s"})
    EXPECT_NE(std::find(t.header.begin(), t.header.end(), column), t.header.end()) << column;
  EXPECT_EQ(t.rows.at(3).at("controller.kp"), "30");
  EXPECT_EQ(t.rows.at(3).at("errors.object_mass"), "1.1");
  for (const auto& [index, row] : t.rows) {
    EXPECT_EQ(row.at("status"), "ok") << row.at("message");
    EXPECT_EQ(row.at("control_steps"), "400");
  }
  EXPECT_EQ(t.rows.at(0).at("tracking_max_m"), "") << "the run ends before the window after the first second";
  EXPECT_NE(t.rows.at(0).at("cooperative_phase.tracking_max_m"),
            t.rows.at(4).at("cooperative_phase.tracking_max_m"))
      << "the gains change the run";
}

TEST(BatchCommand, ACaseHasTheSameFiguresWhateverTheJobsOrTheShard) {
  const std::string study = sixCases("same");
  const std::string one = freshDir("jobs1"), two = freshDir("jobs2"), a = freshDir("shard0"),
                    b = freshDir("shard1"), merged = freshDir("merged");
  ASSERT_EQ(coopmanip("batch " + study + " --jobs 1 --out " + one).exit_code, 0);
  ASSERT_EQ(coopmanip("batch " + study + " --jobs 2 --out " + two).exit_code, 0);
  const CommandResult s0 = coopmanip("batch " + study + " --jobs 1 --shard 0/2 --out " + a);
  ASSERT_EQ(s0.exit_code, 0) << s0.err;
  EXPECT_NE(s0.out.find("shard 0/2: 3"), std::string::npos) << s0.out;
  ASSERT_EQ(coopmanip("batch " + study + " --jobs 2 --shard 1/2 --out " + b).exit_code, 0);
  const Table shard0 = readResults(a);
  EXPECT_EQ(shard0.order, (std::vector<long>{0, 2, 4}));
  const CommandResult m = coopmanip("batch merge " + a + " " + b + " --out " + merged);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.out.find("6 of 6 cases"), std::string::npos) << m.out;
  const Table t1 = readResults(one), t2 = readResults(two), tm = readResults(merged);
  ASSERT_EQ(t1.rows.size(), 6u);
  EXPECT_EQ(t1.header, tm.header);
  for (long i = 0; i < 6; ++i) {
    EXPECT_EQ(figures(t1.rows.at(i)), figures(t2.rows.at(i))) << "case " << i << ", --jobs 1 and 2";
    EXPECT_EQ(figures(t1.rows.at(i)), figures(tm.rows.at(i))) << "case " << i << ", sharded and merged";
  }
}

TEST(BatchCommand, RerunningSkipsTheCasesDoneAndACrashLosesOnlyItsPartRow) {
  const std::string study = sixCases("resume"), out = freshDir("resume");
  ASSERT_EQ(coopmanip("batch " + study + " --jobs 2 --out " + out).exit_code, 0);
  const Table whole = readResults(out);
  // As a crash leaves it: rows 4 and 5 never written, and row 3 cut off halfway.
  std::ifstream in(out + "/results.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 7u);
  {
    std::ofstream cut(out + "/results.csv", std::ios::trunc);
    for (int i = 0; i < 4; ++i) cut << lines[i] << "\n";
    cut << lines[4].substr(0, lines[4].size() / 2);
  }
  const CommandResult r = coopmanip("batch " + study + " --jobs 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 cases were in results.csv already"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 cases run"), std::string::npos) << r.out;
  const Table again = readResults(out);
  ASSERT_EQ(again.rows.size(), 6u);
  for (long i = 0; i < 6; ++i)
    EXPECT_EQ(figures(again.rows.at(i)), figures(whole.rows.at(i))) << "case " << i;
  const CommandResult nothing = coopmanip("batch " + study + " --out " + out);
  EXPECT_NE(nothing.out.find("0 cases run"), std::string::npos) << nothing.out;
}

TEST(BatchCommand, CtrlCKeepsEveryRowWrittenAndTheSameCommandFinishes) {
  const std::string study = sixCases("interrupt", 20.0), out = freshDir("interrupt");
  coopmanip::test::Spawned batch(std::string(COOPMANIP_BIN) + " batch " + study + " --jobs 2 --out " + out);
  // Stop it once the first row is there (or after 60 s, whatever it did by then).
  for (int i = 0; i < 600; ++i) {
    std::ifstream in(out + "/results.csv");
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    if (n >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  batch.signal(SIGINT);
  const int code = batch.wait();
  const Table partial = readResults(out);
  ASSERT_LT(partial.rows.size(), 6u) << "20-s cases: the study was still going";
  ASSERT_GE(partial.rows.size(), 1u);
  EXPECT_EQ(code, 130) << batch.out() << batch.err();
  EXPECT_NE(batch.out().find("the same command resumes"), std::string::npos) << batch.out();
  const CommandResult r = coopmanip("batch " + study + " --jobs 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(partial.rows.size()) + " cases were in results.csv already"),
            std::string::npos)
      << r.out;
  const Table t = readResults(out);
  EXPECT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.order, (std::vector<long>{0, 1, 2, 3, 4, 5}));
}

TEST(BatchCommand, ALatchedCaseIsARowAndTheStudyGoesOn) {
  const std::string study = coopmanip::test::writeTempFile(
      "latching.yaml", "scenario: " + kScenario +
                           "\nduration: 0.8\nset:\n  controller.internal_forces: fixed\nparameters:\n"
                           "  errors.friction: [0.2, 1.0]\n");
  const std::string out = freshDir("latching");
  const CommandResult r = coopmanip("batch " + study + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = readResults(out);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows.at(0).at("status"), "latched");
  EXPECT_NE(t.rows.at(0).at("message").find("dropped"), std::string::npos) << t.rows.at(0).at("message");
  EXPECT_EQ(t.rows.at(1).at("status"), "ok");
}

TEST(BatchCommand, BadInputIsOneLineAndExitTwoBeforeAnyCaseRuns) {
  const std::string out = freshDir("bad");
  const std::string bad = coopmanip::test::writeTempFile(
      "bad_study.yaml",
      "scenario: " + kScenario + "\nduration: 0.5\nparameters:\n  controller.kp: [30, -1]\n");
  CommandResult r = coopmanip("batch " + bad + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad_study.yaml:4: parameters.controller.kp: expected a number from 0"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out + "/results.csv")) << "nothing ran";
  r = coopmanip("batch " + sixCases("shard_bad") + " --shard 2/2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard: expected K/N with 0 <= K < N"), std::string::npos) << r.err;
  // A folder of another study is refused, not mixed.
  const std::string other = freshDir("other");
  ASSERT_EQ(coopmanip("batch " + sixCases("first", 0.2) + " --out " + other).exit_code, 0);
  r = coopmanip("batch " + sixCases("second", 0.3) + " --out " + other);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("study.json: fingerprint: this folder holds the results of another study"),
            std::string::npos)
      << r.err;
  const std::string third = freshDir("third");
  ASSERT_EQ(coopmanip("batch " + sixCases("third", 0.3) + " --shard 0/3 --out " + third).exit_code, 0);
  r = coopmanip("batch merge " + other + " " + third + " --out " + freshDir("mixed"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("shards of different studies do not merge"), std::string::npos) << r.err;
}

TEST(BatchCommand, PlotsEveryFigureAgainstEachParameterAndKeepsLogsWhenAsked) {
  const std::string out = freshDir("plots");
  const CommandResult r = coopmanip("batch " + sixCases("plots", 0.3) + " --keep-logs --plots --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* png :
       {"cooperative_phase_tracking_rms_m.png", "cooperative_phase_tracking_max_m.png", "wall_s.png"}) {
    const fs::path p = fs::path(out) / "plots" / png;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream f(p, std::ios::binary);
    char magic[4] = {};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "plots" / "duration_s.png"))
      << "the same in every case: not plotted";
  for (const char* c : {"000000", "000005"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / "cases" / c / "log.csv")) << c;
    EXPECT_TRUE(fs::exists(fs::path(out) / "cases" / c / "summary.json")) << c;
  }
}

}  // namespace
