// `coopmanip run` as a user runs it: the files it writes, its exit codes, its error lines, Ctrl-C.

#include "support/run_command.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "support/cell_yaml.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;

CommandResult coopmanip(const std::string& args) {
  return runCommand(std::string(COOPMANIP_BIN) + " " + args);
}

std::string freshDir(const std::string& name) { return coopmanip::test::freshDir("run", name, false); }

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(RunCommand, DefaultScenarioHeadlessWritesTheLogAndTheSummary) {
  const std::string out = freshDir("default");
  const CommandResult r = coopmanip("run --headless --duration 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("mode cooperative"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("results: " + out), std::string::npos) << r.out;
  const auto rows = lines(out + "/log.csv");
  ASSERT_EQ(rows.size(), 2001u) << "a header and one row per 1 kHz control cycle";
  EXPECT_EQ(rows[0].rfind("t,mode,obj_x,obj_y,obj_z,obj_qw,obj_qx,obj_qy,obj_qz,des_x,des_y,des_z,des_qw,des_qx,des_qy,des_qz,g1_x", 0),
            0u);
  const auto j = readJson(out + "/summary.json");
  EXPECT_EQ(j["control_steps"], 2000);
  EXPECT_NEAR(j["duration_s"].get<double>(), 2.0, 1e-9);
  EXPECT_GT(j["realtime_factor"].get<double>(), 0.0);  // how fast is for the benchmarks, not this test
  // The homework's -15 N slides its pads a little all along: 1.6 mm RMS in the second second, 0.9 over 9 s.
  EXPECT_LE(j["tracking_rms_m"].get<double>(), 2e-3);
  EXPECT_FALSE(j["dropped"].get<bool>());
  EXPECT_TRUE(j["safety_events"].empty());
}

// A pick and place: a line per phase as it starts, one per phase at the end and the verdict; the phase in the
// log by name; the task's figures in summary.json.
TEST(RunCommand, APickAndPlaceSaysEachPhaseAndTheVerdict) {
  const std::string out = freshDir("pick_place");
  const CommandResult r = coopmanip("run " + coopmanip::test::sourcePath("scenarios/pick_place_box.yaml") +
                                    " --headless --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* p : {"phase grasp", "phase load", "phase lift", "phase carry", "phase place", "phase unload",
                        "phase release", "phase retreat", "phase done"})
    EXPECT_NE(r.out.find(p), std::string::npos) << p << "\n" << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\n  unload   from t = +[0-9.]+ s for +[0-9.]+ s; tension error "
                                                  "[0-9.]+ N RMS")))
      << r.out;
  EXPECT_NE(r.out.find("task: success (last phase done): placement error "), std::string::npos) << r.out;
  const auto rows = lines(out + "/log.csv");
  ASSERT_GT(rows.size(), 2u);
  EXPECT_NE(rows[0].find(",phase,load_share,support_f_x,support_f_y,support_f_z"), std::string::npos) << rows[0];
  EXPECT_NE(rows[1].find(",approach,"), std::string::npos) << rows[1];
  EXPECT_NE(rows.back().find(",done,"), std::string::npos) << rows.back();
  const auto j = readJson(out + "/summary.json");
  EXPECT_TRUE(j["task"]["success"].get<bool>());
  EXPECT_LT(j["task"]["placement_error_mm"].get<double>(), 3.0);
  EXPECT_GT(j["task"]["phases"]["carry"]["duration_s"].get<double>(), 1.0);
  EXPECT_TRUE(j["task"]["phases"]["approach"]["tension_error_rms_N"].is_null() ||
              !j["task"]["phases"]["approach"].contains("tension_error_rms_N"));
}

// A run shorter than the window: the terminal says there are no window figures (never "0.00 mm RMS"), and
// the whole phase's figures are there.
TEST(RunCommand, ARunTooShortForTheWindowSaysSo) {
  const std::string out = freshDir("short");
  const CommandResult r = coopmanip("run --headless --duration 0.5 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("no window figures"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("mm RMS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("whole cooperative phase (from t = 0.091 s)"), std::string::npos) << r.out;
  const auto j = readJson(out + "/summary.json");
  EXPECT_TRUE(j["tracking_rms_m"].is_null());
  EXPECT_GT(j["cooperative_phase"]["steps"].get<int>(), 400);
}

// Video and the live page together, on an address other than loopback (which warns); headless with --port
// serves for the run and ends with it.
TEST(RunCommand, ServesThePageWhileRecordingAndWarnsOffLoopback) {
  const std::string out = freshDir("served");
  const CommandResult r = coopmanip("run --headless --duration 1 --host 0.0.0.0 --port 0 --record " + out +
                                    "/run.mp4 --video-size 320x240 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("Serving on http://0.0.0.0:"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: --host 0.0.0.0 is not a loopback address"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("video: " + out + "/run.mp4 (30 frames"), std::string::npos) << r.out;
  EXPECT_EQ(lines(out + "/log.csv").size(), 1001u);
}

// The page's address carries its access token: a new random one, or --token's; --no-token only on loopback.
TEST(RunCommand, ThePagesAddressCarriesItsToken) {
  const CommandResult fresh =
      coopmanip("run --headless --duration 0.01 --port 0 --out " + freshDir("token-new"));
  ASSERT_EQ(fresh.exit_code, 0) << fresh.out << fresh.err;
  const std::regex served(R"(Serving on http://127\.0\.0\.1:\d+/\?token=([0-9a-f]{32})\n)");
  std::smatch first, second;
  ASSERT_TRUE(std::regex_search(fresh.out, first, served)) << fresh.out;
  const CommandResult again =
      coopmanip("run --headless --duration 0.01 --port 0 --out " + freshDir("token-new"));
  ASSERT_TRUE(std::regex_search(again.out, second, served)) << again.out;
  EXPECT_NE(first[1], second[1]) << "every run gets a token of its own";

  const CommandResult own = coopmanip(
      "run --headless --duration 0.01 --port 0 --token my-own-token-0123 --out " + freshDir("token-own"));
  EXPECT_NE(own.out.find("/?token=my-own-token-0123\n"), std::string::npos) << own.out;
  const CommandResult none =
      coopmanip("run --headless --duration 0.01 --port 0 --no-token --out " + freshDir("token-none"));
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_TRUE(std::regex_search(none.out, std::regex(R"(Serving on http://127\.0\.0\.1:\d+/\n)")))
      << none.out;

  for (const std::string& bad : {std::string("--host 0.0.0.0 --no-token"), std::string("--token short"),
                                 std::string("--token 'with spaces in it, long enough'")}) {
    const std::string out = freshDir("token-bad");
    const CommandResult r = coopmanip("run --headless --duration 0.01 --port 0 " + bad + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_TRUE(r.err.find("--token") != std::string::npos || r.err.find("--no-token") != std::string::npos)
        << r.err;
  }
}

TEST(RunCommand, ABusyPortIsAOneLineError) {
  // A listening socket of our own holds a port; the run is asked for it.
  const int held = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(held, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(held, 1), 0);
  socklen_t n = sizeof a;
  getsockname(held, reinterpret_cast<sockaddr*>(&a), &n);
  const CommandResult r = coopmanip("run --headless --duration 0.01 --port " +
                                    std::to_string(ntohs(a.sin_port)) + " --out " + freshDir("busy"));
  close(held);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("coopmanip run: cannot listen on 127.0.0.1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--port 0 picks a free port"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
}

TEST(RunCommand, ATorqueTripExits3AndIsInTheSummary) {
  const std::string out = freshDir("trip");
  const CommandResult r = coopmanip("run --headless --duration 1 --set controller.kp=1e6 --out " + out);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("safety: torque_limit: robot"), std::string::npos) << r.out;
  const auto j = readJson(out + "/summary.json");
  ASSERT_EQ(j["safety_events"].size(), 1u);
  EXPECT_EQ(j["safety_events"][0]["kind"], "torque_limit");
  // The log goes on to the end, in the safe mode, with finite numbers only.
  const auto rows = lines(out + "/log.csv");
  ASSERT_EQ(rows.size(), 1001u);
  EXPECT_NE(rows.back().find(",safe,"), std::string::npos);
  for (const std::string& row : rows) EXPECT_EQ(row.find("nan"), std::string::npos) << row;
}

TEST(RunCommand, ADropIsReported) {
  const std::string out = freshDir("drop");
  const CommandResult r = coopmanip(
      "run --headless --duration 2 --set gripper.force=0 --set controller.internal_feedback=false --out " +
      out);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(readJson(out + "/summary.json")["dropped"].get<bool>());
}

// A cell of redundant arms says its mobility when it starts and in summary.json, with the joints' closest
// approach to their limits; bad posture settings are one line naming the field.
TEST(RunCommand, RedundantArmsReportMobilityAndTheirPostureSettingsAreChecked) {
  const std::string panda_cell = coopmanip::test::sourcePath("scenarios/three_panda_table.yaml");
  const std::string out = freshDir("pandas");
  const CommandResult r = coopmanip("run " + panda_cell + " --headless --duration 1.5 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("mobility: 21 DOF = 6 object + 12 internal + 3 redundant\n"), std::string::npos)
      << r.out;
  const auto j = readJson(out + "/summary.json");
  EXPECT_EQ(j["mobility"]["total"], 21);
  EXPECT_EQ(j["mobility"]["redundant"], 3);
  EXPECT_EQ(j["mobility"]["redundant_per_arm"], nlohmann::json::array({1, 1, 1}));
  ASSERT_TRUE(j["joint_limit_margin_min_deg"].is_number());
  EXPECT_GT(j["joint_limit_margin_min_deg"].get<double>(), 5.0);

  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"--set arms.left.posture_deg=[0,0,0]", "arms.left.posture_deg: expected 7 numbers"},
           {"--set controller.posture_kp=-1", "controller.posture_kp: expected a number from 0 to 10000"},
           {"--set controller.posture_kv=1e9", "controller.posture_kv: expected a number from 0 to 1000"},
           {"--set controller.limit_zone_deg=120",
            "controller.limit_zone_deg: expected a number from 0 to 90"}}) {
    const CommandResult bad =
        coopmanip("run " + panda_cell + " " + args + " --headless --out " + freshDir("bad"));
    EXPECT_EQ(bad.exit_code, 2) << args << "\n" << bad.out << bad.err;
    EXPECT_NE(bad.err.find(says), std::string::npos) << args << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << args << ": " << bad.err;
  }
}

TEST(RunCommand, BadInputIsOneLineAndExit2) {
  for (const std::string& args :
       {std::string("run --set controller.kq=1"), std::string("run --set grasp.type=glue"),
        std::string("run --set controller.kp=-5"), std::string("run --duration -1"),
        std::string("run /nonexistent.yaml")}) {
    const CommandResult r = coopmanip(args + " --headless --out " + freshDir("bad"));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  const std::string scenario = coopmanip::test::writeTempFile(
      "bad_scenario.yaml", "controller:\n  kp: fast\n" + coopmanip::test::twoPumaArms());
  const CommandResult r = coopmanip("run " + scenario + " --headless --out " + freshDir("bad2"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad_scenario.yaml:2: controller.kp: expected a number"), std::string::npos) << r.err;
}

TEST(RunCommand, RealTimeRunStopsOnCtrlCAndKeepsWhatItComputed) {
  const std::string out = freshDir("sigint");
  const std::string log = out + ".stdout";
  fs::create_directories(fs::path(out).parent_path());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string(COOPMANIP_BIN) + " run --duration 30 --out " + out + " > " + log;
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // paced to real time: ~2.5 s of sim time
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(log);
  const std::string printed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(printed.find("stopped at t ="), std::string::npos) << printed;
  EXPECT_NE(printed.find("x real time"), std::string::npos) << "a status line each second:\n" << printed;
  const auto j = readJson(out + "/summary.json");
  const long steps = j["control_steps"].get<long>();
  EXPECT_GT(steps, 500);
  EXPECT_LT(steps, 4000) << "2.5 s of wall time cannot hold much more than 2.5 s of paced sim time";
  EXPECT_LE(j["realtime_factor"].get<double>(), 1.1) << "paced to real time, not faster";
  EXPECT_EQ(lines(out + "/log.csv").size(), static_cast<std::size_t>(steps + 1)) << "no row lost";
}

}  // namespace

namespace {

TEST(RunCommand, HelpListsEverySetting) {
  const CommandResult r = coopmanip("run --help");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* path : {"trajectory.type: one of: sine, hold, circle_xy, circle_yz, point_to_point",
                           "controller.kp: a number from 0 to 1e+09", "safety.torque_limit", "grasp.type"})
    EXPECT_NE(r.out.find(path), std::string::npos) << path;
}

}  // namespace
