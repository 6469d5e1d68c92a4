// coopmanip run --redis against a real redis-server: the run's keys, a server that is absent or killed mid-run.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/redis_server.hpp"
#include "support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::RedisServer;
using coopmanip::test::runCommand;

std::string freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("coopmanip_redis_test_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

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
  const CommandResult r =
      runCommand(std::string(COOPMANIP_BIN) + " run --headless --duration 1 --redis " + address + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("warning: cannot reach Redis at " + address), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("running locally"), std::string::npos) << r.err;
  EXPECT_EQ(countLines(out + "/log.csv"), 1001u);
  EXPECT_EQ(runCommand(std::string(COOPMANIP_BIN) + " run --headless --redis host:port").exit_code, 2);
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

}  // namespace
