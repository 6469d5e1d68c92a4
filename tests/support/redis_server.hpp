#pragma once

// A real redis-server for tests: started on a free loopback port in a temporary folder, stopped (SIGKILL, as
// a crash would) and restarted on the same port when a test asks.

#include <sys/types.h>

#include <string>

namespace coopmanip::test {

class RedisServer {
 public:
  /// Starts it (requiring `password` when not empty); throws std::runtime_error if redis-server cannot start.
  explicit RedisServer(std::string password = "");
  ~RedisServer();
  RedisServer(const RedisServer&) = delete;
  RedisServer& operator=(const RedisServer&) = delete;

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  void kill();   // SIGKILL, then waits for it to be gone
  void start();  // again, on the same port
  /// redis-cli with these arguments against this server; its output without the trailing newline.
  std::string cli(const std::string& args) const;

 private:
  int port_ = 0;
  std::string password_;
  pid_t pid_ = -1;
};

}  // namespace coopmanip::test
