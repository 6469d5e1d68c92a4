// coopmanip run --redis against a real redis-server: the run's keys, a server that is absent or killed
// mid-run.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include "io/run_log.hpp"
#include "support/redis_server.hpp"
#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::RedisServer;
using coopmanip::test::runCommand;
using coopmanip::test::Spawned;

const std::string kBin = COOPMANIP_BIN;

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Waits until `f` holds, up to `seconds`.
template <typename F>
bool eventually(F f, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return f();
}

std::string freshDir(const std::string& name) { return coopmanip::test::freshDir("redis", name, true); }

std::size_t countLines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(RunRedis, AnAbsentServerIsAWarningAndALocalRun) {
  RedisServer server;  // for a port nobody listens on once it is gone
  const std::string address = server.address();
  server.kill();
  const std::string out = freshDir("absent");
  const CommandResult r = runCommand(std::string(COOPMANIP_BIN) + " run --headless --duration 1 --redis " +
                                     address + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("warning: cannot reach Redis at " + address), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("running locally"), std::string::npos) << r.err;
  EXPECT_EQ(countLines(out + "/log.csv"), 1001u);
  EXPECT_EQ(runCommand(std::string(COOPMANIP_BIN) + " run --headless --redis host:port").exit_code, 2);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

TEST(RunRedis, KeysMatchTheLogAndInputKeysSetTheSetpoint) {
  RedisServer server;
  server.cli("SET coopmanip::input::tension -10");
  server.cli("SET coopmanip::input::amplitude '[0.1'");  // garbage: refused, the scenario's 0.15 stays
  const std::string out = freshDir("keys");
  const CommandResult r =
      runCommand(kBin + " run --headless --duration 2 --redis " + server.address() + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rejected coopmanip::input::amplitude = '[0.1'"), std::string::npos) << r.err;
  std::ifstream log(out + "/log.csv");
  std::string header, row, last;
  std::getline(log, header);
  double max_y_d = 0.0;
  while (std::getline(log, row)) {
    last = row;
    const auto cells = split(row);
    max_y_d = std::max(max_y_d, std::stod(cells[10]));
  }
  const auto names = split(header), cells = split(last);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return std::stod(cells[it - names.begin()]);
  };
  EXPECT_EQ(column("tension_cmd"), -10.0) << "the input key set the tension";
  EXPECT_NEAR(max_y_d, 0.15, 1e-3) << "the refused amplitude changed the trajectory";
  const auto p = nlohmann::json::parse(server.cli("GET coopmanip::object::position"));
  EXPECT_NEAR(p[0].get<double>(), column("obj_x"), 1e-8);
  EXPECT_NEAR(p[1].get<double>(), column("obj_y"), 1e-8);
  EXPECT_NEAR(p[2].get<double>(), column("obj_z"), 1e-8);
  const auto q = nlohmann::json::parse(server.cli("GET coopmanip::robot2::q"));
  EXPECT_NEAR(q[3].get<double>(), column("q2_4"), 1e-8);
  const auto tau = nlohmann::json::parse(server.cli("GET coopmanip::robot1::torque"));
  EXPECT_NEAR(tau[1].get<double>(), column("tau1_2"), 1e-6);
  EXPECT_NEAR(std::stod(server.cli("GET coopmanip::tension::measured")), column("tension_meas"), 1e-6);
  EXPECT_EQ(server.cli("GET coopmanip::controller::mode"), "cooperative");
}

// A push in the input key acts on the object until the key changes, and the log says what the world applied; a
// push beyond the bound is a warning line naming the key and the bound, and pushes nothing.
TEST(RunRedis, APushInTheInputKeyIsLoggedAsTheWorldAppliesIt) {
  for (const auto& [value, expected] : {std::pair{"[0, 0, 5]", 5.0}, std::pair{"[0, 0, 60]", 0.0}}) {
    RedisServer server;
    server.cli(std::string("SET coopmanip::input::push '") + value + "'");
    const std::string out = freshDir(std::string("push") + (expected > 0.0 ? "" : "_refused"));
    const CommandResult r =
        runCommand(kBin + " run --headless --duration 1 --redis " + server.address() + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (expected == 0.0)
      EXPECT_NE(r.err.find(std::string("rejected coopmanip::input::push = '") + value +
                           "': expected [x, y, z] (N, world) of at most 50 N"),
                std::string::npos)
          << r.err;
    std::ifstream log(out + "/log.csv");
    std::string header, row;
    std::getline(log, header);
    const auto names = split(header);
    const auto at = std::find(names.begin(), names.end(), "push_f_z");
    ASSERT_NE(at, names.end()) << header;
    int pushed = 0, rows = 0;
    while (std::getline(log, row)) {
      ++rows;
      const double f = std::stod(split(row)[at - names.begin()]);
      if (f != 0.0) {
        EXPECT_EQ(f, expected);
        ++pushed;
      }
    }
    if (expected > 0.0)
      EXPECT_GT(pushed, rows - 100) << "pushed from the first cycles (the key was set before the run) to the end";
    else
      EXPECT_EQ(pushed, 0);
  }
}

// A pick and place publishes its phase beside the mode; a carry has no phase key.
TEST(RunRedis, APickAndPlacePublishesItsPhase) {
  RedisServer server;
  const CommandResult r = runCommand(kBin + " run --headless " COOPMANIP_SOURCE_DIR
                                     "/scenarios/pick_place_box.yaml --redis " + server.address() + " --out " +
                                     freshDir("pick_place"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(server.cli("GET coopmanip::task::phase"), "done");
  EXPECT_EQ(server.cli("GET coopmanip::controller::mode"), "independent");
  RedisServer other;
  ASSERT_EQ(runCommand(kBin + " run --headless --duration 0.2 --redis " + other.address() + " --out " +
                       freshDir("carry_no_phase")).exit_code,
            0);
  EXPECT_EQ(other.cli("EXISTS coopmanip::task::phase"), "0");
}

const std::string kThreePumas = COOPMANIP_SOURCE_DIR "/scenarios/three_puma_table.yaml";

// Three arms: keys per arm under its name, a tension per member; what the log says, by column name.
TEST(RunRedis, AThreeArmCellPublishesKeysPerArmAndPerMember) {
  RedisServer server;
  const std::string out = freshDir("three");
  const CommandResult r = runCommand(kBin + " run --headless --duration 1 --redis " + server.address() +
                                     " --out " + out + " " + kThreePumas);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream log(out + "/log.csv");
  std::string header, row, last;
  std::getline(log, header);
  while (std::getline(log, row)) last = row;
  const auto names = split(header), cells = split(last);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return it == names.end() ? 0.0 : std::stod(cells[it - names.begin()]);
  };
  const char* arms[] = {"left", "right", "far"};
  for (int i = 0; i < 3; ++i) {
    const auto q = nlohmann::json::parse(server.cli(std::string("GET coopmanip::") + arms[i] + "::q"));
    const auto tau = nlohmann::json::parse(server.cli(std::string("GET coopmanip::") + arms[i] + "::torque"));
    ASSERT_EQ(q.size(), 7u) << arms[i];
    for (int j = 0; j < 7; ++j) {
      const std::string ij = std::to_string(i + 1) + "_" + std::to_string(j + 1);
      EXPECT_NEAR(q[j].get<double>(), column("q" + ij), 1e-8) << ij;
      EXPECT_NEAR(tau[j].get<double>(), column("tau" + ij), 1e-6) << ij;
    }
  }
  const auto tension = nlohmann::json::parse(server.cli("GET coopmanip::tension::measured"));
  ASSERT_EQ(tension.size(), 3u);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(tension[k].get<double>(), column("tension_meas_" + std::to_string(k + 1)), 1e-6) << k;
  EXPECT_EQ(nlohmann::json::parse(server.cli("GET coopmanip::internal_moments::measured")).size(), 9u);
}

TEST(RunRedis, AServerKilledMidRunLosesNoLogRowsAndIsReconnected) {
  RedisServer server;
  const std::string out = freshDir("killed");
  CommandResult r;
  std::thread run([&] {
    r = runCommand(std::string(COOPMANIP_BIN) + " run --no-web --duration 3 --redis " + server.address() +
                   " --out " + out);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  server.kill();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  server.start();
  run.join();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(count(r.err, "lost the connection to Redis"), 1u) << r.err;
  EXPECT_EQ(count(r.err, "redis: connected to " + server.address()), 1u) << r.err;
  EXPECT_EQ(countLines(out + "/log.csv"), 3001u) << "a header and 3000 rows";
  // The restarted server has the run's last state.
  EXPECT_NEAR(std::stod(server.cli("GET coopmanip::sim::time")), 2.999, 1e-9);
}

// The two-process mode against the single process: the simulation and the controller as separate programs
// through Redis. In lockstep every cycle runs on the answer to its own sensors, so the run is the single
// process's whatever the machine's load (the keys carry 17 significant digits; the figures agree to 1e-9).
TEST(SimAndControl, InLockstepTheyReproduceTheSingleProcessRun) {
  const std::string single = freshDir("single");
  const CommandResult one = runCommand(kBin + " run --headless --duration 5 --out " + single);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto b = readJson(single + "/summary.json");
  RedisServer server;
  const std::string out = freshDir("two");
  Spawned control(kBin + " control --redis " + server.address());
  const CommandResult sim =
      runCommand(kBin + " sim --redis " + server.address() + " --lockstep --duration 5 --out " + out);
  ASSERT_EQ(sim.exit_code, 0) << sim.out << sim.err;
  EXPECT_EQ(control.wait(), 0) << "the controller ends when the simulation says it has finished\n"
                               << control.out();
  EXPECT_NE(control.out().find("mode cooperative"), std::string::npos) << control.out();
  EXPECT_NE(sim.out.find("5000 cycles, 0 on an older command"), std::string::npos) << sim.out;
  const auto a = readJson(out + "/summary.json");
  EXPECT_EQ(a["control_steps"], 5000);
  EXPECT_TRUE(a["safety_events"].empty());
  for (const char* figure : {"tracking_rms_m", "tracking_max_m"})
    EXPECT_NEAR(a[figure].get<double>(), b[figure].get<double>(), 1e-9) << figure;
  for (const char* figure : {"tension_meas_mean_N", "tension_meas_std_N", "internal_moment_meas_max_Nm"})
    EXPECT_NEAR(a[figure].get<double>(), b[figure].get<double>(), 1e-6) << figure;
  // Paced to real time, never ahead of it (behind only as far as a busy machine holds both back).
  EXPECT_LE(a["realtime_factor"].get<double>(), 1.02) << "the simulation paces itself in real time";
}

// Three arms in two processes: the figures of the three-PUMA cell.
TEST(SimAndControl, ThreeArmsCarryTheTableThroughRedis) {
  RedisServer server;
  const std::string out = freshDir("two-three");
  Spawned control(kBin + " control --redis " + server.address() + " " + kThreePumas);
  const CommandResult sim = runCommand(kBin + " sim --redis " + server.address() + " --lockstep --duration 3 --out " +
                                       out + " " + kThreePumas);
  ASSERT_EQ(sim.exit_code, 0) << sim.out << sim.err;
  EXPECT_EQ(control.wait(), 0) << control.out();
  const auto a = readJson(out + "/summary.json");
  EXPECT_EQ(a["arms"], nlohmann::json({"left", "right", "far"}));
  EXPECT_TRUE(a["safety_events"].empty()) << a["safety_events"];
  EXPECT_LE(a["tracking_rms_m"].get<double>(), 1e-3);
  EXPECT_LE(a["tracking_max_m"].get<double>(), 3e-3);
  EXPECT_LE(a["tension_error_max_N"].get<double>(), 0.5);
  EXPECT_EQ(server.cli("EXISTS coopmanip::far::torque_command"), "1");
}

TEST(SimAndControl, TheSimulationLogsAtItsRateInItsFormat) {
  RedisServer server;
  const std::string out = freshDir("sim-hdf5");
  Spawned control(kBin + " control --redis " + server.address());
  const CommandResult sim = runCommand(kBin + " sim --redis " + server.address() +
                                       " --duration 2 --log-format hdf5 --set run.log_rate=100 --out " + out);
  ASSERT_EQ(sim.exit_code, 0) << sim.out << sim.err;
  EXPECT_EQ(control.wait(), 0) << control.out();
  EXPECT_NE(sim.out.find("(log.h5, summary.json)"), std::string::npos) << sim.out;
  const coopmanip::io::LogTable log = coopmanip::io::readLog(out + "/log.h5");
  ASSERT_EQ(log.rows(), 200u);
  EXPECT_NEAR(log.at(199, log.column("t")), 1.99, 1e-9);
  EXPECT_EQ(readJson(out + "/summary.json")["control_steps"], 2000) << "the summary sees every cycle";
}

TEST(SimAndControl, TheSimulationHoldsTheArmsWhenTheControllerStopsAndResumes) {
  RedisServer server;
  const std::string out = freshDir("watchdog");
  auto control = std::make_unique<Spawned>(kBin + " control --redis " + server.address());
  Spawned sim(kBin + " sim --redis " + server.address() + " --duration 4 --out " + out);
  ASSERT_TRUE(eventually([&] { return control->out().find("mode cooperative") != std::string::npos; }, 10.0))
      << control->out() << control->err();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  control->signal(SIGKILL);  // as a crash would
  control->wait();
  ASSERT_TRUE(eventually([&] { return sim.out().find("holding the arms") != std::string::npos; }, 2.0))
      << sim.out();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  control = std::make_unique<Spawned>(kBin + " control --redis " + server.address());
  EXPECT_EQ(sim.wait(), 0) << sim.err();
  const std::string said = sim.out();
  // "t = T s: watchdog: the last torque command answers t = C s (X ms old, limit 20.0 ms); holding ..."
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(said, m, std::regex(R"(answers t = [0-9.]+ s \(([0-9.]+) ms old, limit 20.0 ms\))")))
      << said;
  EXPECT_LE(std::stod(m[1]), 21.0 + 1e-9) << "the watchdog fired after the limit";
  EXPECT_NE(said.find("fresh torque commands again"), std::string::npos) << said;
  EXPECT_EQ(countLines(out + "/log.csv"), 4001u);
  control->signal(SIGINT);
  control->wait();
}

TEST(SimAndControl, TheControllerRefusesStaleAndGarbageSensorData) {
  RedisServer server;
  Spawned control(kBin + " control --redis " + server.address());
  auto sim = std::make_unique<Spawned>(kBin + " sim --redis " + server.address() + " --duration 30 --out " +
                                       freshDir("stale"));
  ASSERT_TRUE(eventually([&] { return control.out().find("mode cooperative") != std::string::npos; }, 10.0))
      << control.out();
  sim->signal(SIGKILL);
  sim->wait();
  ASSERT_TRUE(
      eventually([&] { return control.out().find("the sensor data is stale") != std::string::npos; }, 2.0))
      << control.out();
  const std::string before = server.cli("GET coopmanip::control::time");
  server.cli("MSET coopmanip::sim::time 99.0 coopmanip::robot1::q '[1, 2'");  // one message, garbage in it
  ASSERT_TRUE(
      eventually([&] { return control.err().find("rejected the sensor message") != std::string::npos; }, 2.0))
      << control.err();
  EXPECT_NE(control.err().find("coopmanip::robot1::q: not JSON"), std::string::npos) << control.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(server.cli("GET coopmanip::control::time"), before) << "the controller acted on garbage";
  control.signal(SIGINT);
  EXPECT_EQ(control.wait(), 0);
  EXPECT_NE(control.out().find("1 sensor messages rejected"), std::string::npos) << control.out();
}

TEST(SimAndControl, ARedisRestartMidRunIsRiddenOut) {
  RedisServer server;
  const std::string out = freshDir("restart");
  Spawned control(kBin + " control --redis " + server.address());
  Spawned sim(kBin + " sim --redis " + server.address() + " --duration 4 --out " + out);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  server.kill();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  server.start();
  EXPECT_EQ(sim.wait(), 0) << sim.err();
  EXPECT_EQ(countLines(out + "/log.csv"), 4001u) << "no row lost";
  EXPECT_EQ(count(sim.err(), "lost the connection to Redis"), 1u) << sim.err();
  EXPECT_NE(sim.out().find("redis: connected to " + server.address() + " again"), std::string::npos)
      << sim.out();
  EXPECT_NE(sim.out().find("holding the arms"), std::string::npos) << sim.out();
  EXPECT_NE(sim.out().find("fresh torque commands again"), std::string::npos) << sim.out() << control.out();
  EXPECT_EQ(control.wait(), 0) << control.out() << control.err();
}

TEST(SimAndControl, WithoutAServerTheyRefuseToStart) {
  RedisServer server;
  const std::string address = server.address();
  server.kill();
  for (const std::string& cmd : {" sim --out " + freshDir("none"), std::string(" control")}) {
    const CommandResult r = runCommand(kBin + cmd + " --redis " + address);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("cannot reach Redis at " + address), std::string::npos) << r.err;
  }
}

}  // namespace
