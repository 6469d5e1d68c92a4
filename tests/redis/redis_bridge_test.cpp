// The Redis bridge against a real redis-server (started by the test on a free port) and the real scene.

#include "redis/redis_bridge.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "redis/remote_link.hpp"
#include "support/cell_yaml.hpp"
#include "support/redis_server.hpp"
#include "support/reference_scene.hpp"

namespace coopmanip::redis {
namespace {

using Clock = std::chrono::steady_clock;

TEST(RedisAddress, TheFormsUsersWrite) {
  Address a = parseAddress("10.0.0.5:7000");
  EXPECT_EQ(a.host, "10.0.0.5");
  EXPECT_EQ(a.port, 7000);
  a = parseAddress("localhost");
  EXPECT_EQ(a.port, 6379);
  a = parseAddress("redis://:s3cret@robot-pc:6380/2");
  EXPECT_EQ(a.host, "robot-pc");
  EXPECT_EQ(a.port, 6380);
  EXPECT_EQ(a.password, "s3cret");
  EXPECT_EQ(a.db, 2);
  a = parseAddress("redis://127.0.0.1");
  EXPECT_EQ(a.port, 6379);
  EXPECT_EQ(a.db, 0);
  for (const char* bad : {"", ":6379", "host:port", "host:0", "host:70000", "redis://h:1/x"}) {
    try {
      parseAddress(bad);
      ADD_FAILURE() << bad;
    } catch (const RedisError& e) {
      EXPECT_NE(std::string(e.what()).find("--redis: expected HOST:PORT"), std::string::npos) << e.what();
    }
  }
}

TEST(RedisValues, JsonArraysBothWays) {
  const double v[] = {0.0, 0.149, 0.4};
  EXPECT_EQ(formatVector(v), "[0.0,0.149,0.4]");
  EXPECT_EQ(formatNumber(-15), "-15.0");
  EXPECT_EQ(parseVector("[0.0, 0.149, 0.4]", 3), std::vector<double>(std::begin(v), std::end(v)));
  EXPECT_EQ(parseNumber("-10"), -10.0);
  const auto error = [](auto f) {
    try {
      f();
    } catch (const RedisError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error([] { parseVector("[1, 2", 3); }), "not JSON");
  EXPECT_EQ(error([] { parseVector("[1, 2]", 3); }), "expected 3 numbers, got 2");
  EXPECT_EQ(error([] { parseVector("[1, \"a\", 2]", 3); }), "expected numbers, got \"a\"");
  EXPECT_EQ(error([] { parseVector("NaN", 1); }), "not JSON");
  EXPECT_NE(error([] { parseNumber("1e999"); }), "no error");  // out of range: JSON has no infinity
  EXPECT_EQ(error([] { parseNumber("[1]"); }), "expected a number");
}

class RedisBridgeTest : public ::testing::Test {
 protected:
  void SetUp() override { start(test::referenceScenario()); }

  void start(const io::Scenario& scenario) {
    scenario_ = scenario;
    model_ = std::make_unique<sim::LoopModel>(scenario_.loop);
    data_ = std::make_unique<sim::LoopData>(*model_);
    data_->setpoint = scenario_.setpoint;
    sim::reset(*model_, *data_);
    channel_ = std::make_unique<io::LiveChannel>(io::SignalSchema::of(*model_));
    BridgeOptions options;
    options.address = parseAddress(server_.address());
    options.who = "test";
    bridge_ = std::make_unique<RedisBridge>(options, *channel_, scenario_);
  }

  void cycles(int n) {
    auto frame = std::make_unique<io::LiveFrame>();
    for (int k = 0; k < n; ++k) {
      sim::cycle(*model_, *data_);
      channel_->fill(*model_, *data_, 0, *frame);
      channel_->publish(*frame);
    }
  }

  // Waits until `f` holds, up to `seconds`.
  template <typename F>
  bool eventually(F f, double seconds = 3.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
      if (f()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return f();
  }

  std::vector<double> vec(const std::string& key, std::size_t n) {
    return parseVector(server_.cli("GET coopmanip::" + key), n);
  }

  test::RedisServer server_;
  io::Scenario scenario_;
  std::unique_ptr<sim::LoopModel> model_;
  std::unique_ptr<sim::LoopData> data_;
  std::unique_ptr<io::LiveChannel> channel_;
  std::unique_ptr<RedisBridge> bridge_;
};

TEST_F(RedisBridgeTest, KeysHoldTheLoopsLatestState) {
  ASSERT_TRUE(bridge_->connectedAtStart());
  cycles(300);
  const std::string t = formatNumber(data_->sample.t);
  ASSERT_TRUE(eventually([&] { return server_.cli("GET coopmanip::sim::time") == t; }))
      << server_.cli("GET coopmanip::sim::time") << " vs " << t;
  const sim::Sample& s = data_->sample;
  const auto p = vec("object::position", 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(p[k], s.object.p_WC[k]);
  const auto q = vec("object::orientation", 4);
  EXPECT_EQ(q[0], s.object.q_WO.w());
  EXPECT_EQ(q[3], s.object.q_WO.z());
  EXPECT_EQ(vec("object::desired_position", 3)[1], s.desired.p.y());
  EXPECT_EQ(parseNumber(server_.cli("GET coopmanip::tension::measured")), s.tension_meas[0]);
  EXPECT_EQ(parseNumber(server_.cli("GET coopmanip::tension::commanded")), -15.0);
  EXPECT_EQ(vec("internal_moments::measured", 5)[2], s.moments_meas[2]);
  EXPECT_EQ(server_.cli("GET coopmanip::controller::mode"), "cooperative");
  for (int i = 0; i < 2; ++i) {
    const std::string robot = "robot" + std::to_string(i + 1) + "::";
    const auto qi = vec(robot + "q", 7), dqi = vec(robot + "dq", 7), tau = vec(robot + "torque", 7);
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(qi[k], s.arms[i].q[k]);
      EXPECT_EQ(dqi[k], s.arms[i].qd[k]);
      EXPECT_EQ(tau[k], s.torques[i][k]);
    }
  }
  // Written as the reference framework's plotter reads them: a JSON array string, no spaces.
  EXPECT_EQ(server_.cli("GET coopmanip::object::position").find(' '), std::string::npos);
}

// Three arms: keys per arm under its name, sized to that arm; a tension per member, in the members' order.
class RedisBridgeThreeArms : public RedisBridgeTest {
 protected:
  void SetUp() override { start(io::loadScenario(test::sourcePath("scenarios/three_puma_table.yaml"), {})); }
};

TEST_F(RedisBridgeThreeArms, KeysArePerArmByNameAndPerMember) {
  ASSERT_TRUE(bridge_->connectedAtStart());
  cycles(300);
  const std::string t = formatNumber(data_->sample.t);
  ASSERT_TRUE(eventually([&] { return server_.cli("GET coopmanip::sim::time") == t; }));
  const sim::Sample& s = data_->sample;
  const char* names[] = {"left", "right", "far"};
  for (int i = 0; i < 3; ++i) {
    const std::string arm = std::string(names[i]) + "::";
    const auto q = vec(arm + "q", 7), dq = vec(arm + "dq", 7), tau = vec(arm + "torque", 7);
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(q[k], s.arms[i].q[k]) << arm << k;
      EXPECT_EQ(dq[k], s.arms[i].qd[k]) << arm << k;
      EXPECT_EQ(tau[k], s.torques[i][k]) << arm << k;
    }
  }
  EXPECT_EQ(server_.cli("GET coopmanip::robot1::q"), "") << "no keys for arms the cell does not have";
  const auto tension = vec("tension::measured", 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(tension[k], s.tension_meas[k]);
  EXPECT_EQ(vec("tension::commanded", 3), std::vector<double>(3, -5.0));
  EXPECT_EQ(vec("internal_moments::measured", 9)[8], s.moments_meas[8]);
}

// The two-process link for three arms: what the simulation writes, the controller reads back exactly.
TEST_F(RedisBridgeThreeArms, TheRemoteLinkCarriesEveryArm) {
  cycles(50);
  RemoteLink sim_side("coopmanip", io::SignalSchema::of(*model_)), control_side = sim_side;
  SensorMessage sensors;
  sensors.t = data_->sample.t;
  sensors.measurement = data_->measurement;
  for (int i = 0; i < 3; ++i) sensors.wrenches[i] = data_->sample.grasp[i];
  std::vector<std::optional<std::string>> values;
  for (const auto& [key, value] : sim_side.sensorPairs(sensors)) values.emplace_back(value);
  ASSERT_EQ(values.size(), control_side.sensorKeys().size());
  EXPECT_EQ(control_side.sensorKeys()[1], "coopmanip::left::q");
  const auto read = control_side.parseSensors(values);
  ASSERT_TRUE(read);
  ASSERT_TRUE(sensors.measurement.wrist_sensed);
  EXPECT_TRUE(read->measurement.wrist_sensed);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(read->measurement.arms[i].q, sensors.measurement.arms[i].q) << i;
    EXPECT_EQ(read->wrenches[i].f_W, sensors.wrenches[i].f_W) << i;
    EXPECT_EQ(read->measurement.wrist[i].force, sensors.measurement.wrist[i].force) << i;
    EXPECT_EQ(read->measurement.wrist[i].torque, sensors.measurement.wrist[i].torque) << i;
  }
  // The wrist readings' key: six numbers, or [] from a simulation whose arms have no wrist sensors.
  const std::size_t wrist = 4;  // time, then per arm q, dq, grasp wrench, wrist reading
  EXPECT_EQ(control_side.sensorKeys()[wrist], "coopmanip::left::wrist_wrench");
  auto unsensed = values;
  unsensed[wrist] = "[]";
  EXPECT_FALSE(control_side.parseSensors(unsensed)->measurement.wrist_sensed);
  unsensed[wrist] = "[1,2,3]";
  try {
    control_side.parseSensors(unsensed);
    ADD_FAILURE() << "a short wrist reading was taken";
  } catch (const RedisError& e) {
    EXPECT_NE(std::string(e.what()).find("coopmanip::left::wrist_wrench: expected 6 numbers"),
              std::string::npos)
        << e.what();
  }
  CommandMessage command;
  command.t = sensors.t;
  for (int i = 0; i < 3; ++i) command.torques[i] = data_->sample.torques[i];
  command.moments = data_->setpoint.internal_moments;
  values.clear();
  for (const auto& [key, value] : control_side.commandPairs(command)) values.emplace_back(value);
  const auto back = sim_side.parseCommand(values);
  ASSERT_TRUE(back);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(back->torques[i], command.torques[i]) << i;
  EXPECT_EQ(back->moments.size(), 9);
  values[2] = "[1,2,3]";  // the second arm's torques, too short
  EXPECT_THROW(sim_side.parseCommand(values), RedisError);
}

TEST_F(RedisBridgeTest, InputKeysAreCheckedLikeSetAndGarbageIsNeverApplied) {
  io::LiveCommand cmd;
  const auto next = [&] { return eventually([&] { return channel_->poll(cmd); }, 2.0); };
  server_.cli("SET coopmanip::input::tension -10");
  ASSERT_TRUE(next());
  EXPECT_STREQ(cmd.assignment.data(), "controller.internal_tension=-10.0");
  server_.cli("SET coopmanip::input::trajectory_type circle_xy");
  ASSERT_TRUE(next());
  EXPECT_STREQ(cmd.assignment.data(), "trajectory.type=circle_xy");
  server_.cli("SET coopmanip::input::pause 1");
  ASSERT_TRUE(next());
  EXPECT_EQ(cmd.kind, io::LiveCommand::Kind::kPause);

  // One at a time: the bridge reads every 20 ms, and two values of one key between reads are one value.
  const char* garbage[] = {"SET coopmanip::input::amplitude abc",
                           "SET coopmanip::input::period '[3]'",
                           "SET coopmanip::input::period NaN",
                           "SET coopmanip::input::tension 5000",
                           "SET coopmanip::input::trajectory_type zigzag",
                           "SET coopmanip::input::pause maybe"};
  for (std::uint64_t k = 0; k < std::size(garbage); ++k) {
    server_.cli(garbage[k]);
    ASSERT_TRUE(eventually([&] { return bridge_->rejected() == k + 1; }))
        << garbage[k] << ": " << bridge_->rejected();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(channel_->poll(cmd)) << "a rejected value reached the loop: " << cmd.assignment.data();
  // A rejected value is not retried: the count stays until the value changes.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(bridge_->rejected(), 6u);
  server_.cli("SET coopmanip::input::period 2.5");
  ASSERT_TRUE(next());
  EXPECT_STREQ(cmd.assignment.data(), "trajectory.period=2.5");
}

TEST_F(RedisBridgeTest, AServerKilledAndRestartedIsReconnectedTo) {
  cycles(50);
  ASSERT_TRUE(eventually([&] { return !server_.cli("GET coopmanip::sim::time").empty(); }));
  server_.kill();
  cycles(200);  // the loop goes on while the server is away
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server_.start();
  EXPECT_TRUE(eventually([&] { return bridge_->reconnects() == 1; }, 5.0));
  cycles(50);
  const std::string t = formatNumber(data_->sample.t);
  EXPECT_TRUE(eventually([&] { return server_.cli("GET coopmanip::sim::time") == t; }));
  EXPECT_EQ(channel_->frames_dropped.load(), 0u);
}

// redis://:password@host:port/db: AUTH and SELECT against a server that requires a password.
TEST(RedisClient, PasswordAndDatabaseFromTheUrl) {
  test::RedisServer server("s3cret");
  Client client(parseAddress("redis://:s3cret@127.0.0.1:" + std::to_string(server.port()) + "/3"));
  ASSERT_TRUE(client.connect()) << client.error();
  const std::pair<std::string, std::string> kv[] = {{"coopmanip::probe", "[1.0]"}};
  ASSERT_TRUE(client.set(kv));
  EXPECT_EQ(server.cli("-n 3 GET coopmanip::probe"), "[1.0]");
  EXPECT_EQ(server.cli("-n 0 GET coopmanip::probe"), "") << "written to database 3 only";
  Client wrong(parseAddress("redis://:nope@127.0.0.1:" + std::to_string(server.port())));
  EXPECT_FALSE(wrong.connect());
  EXPECT_FALSE(wrong.error().empty());
  Client none(parseAddress("127.0.0.1:" + std::to_string(server.port())));
  EXPECT_FALSE(none.connect()) << "PING without AUTH must be refused";
}

}  // namespace
}  // namespace coopmanip::redis
