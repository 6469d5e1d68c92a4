#include "support/redis_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <utility>

#include "support/run_command.hpp"

namespace coopmanip::test {

namespace {

int freePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  close(s);
  return ntohs(a.sin_port);
}

}  // namespace

RedisServer::RedisServer(std::string password) : port_(freePort()), password_(std::move(password)) {
  start();
}

RedisServer::~RedisServer() { kill(); }

void RedisServer::start() {
  pid_ = fork();
  if (pid_ == 0) {
    freopen("/dev/null", "w", stdout);  // its start-up warnings are not the test's output
    freopen("/dev/null", "w", stderr);
    const std::string port = std::to_string(port_);
    const char* requirepass = password_.empty() ? nullptr : "--requirepass";
    execlp("redis-server", "redis-server", "--port", port.c_str(), "--bind", "127.0.0.1", "--save", "",
           "--appendonly", "no", "--dir", "/tmp", "--loglevel", "warning", requirepass, password_.c_str(),
           static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int k = 0; k < 200; ++k) {
    if (cli("PING") == "PONG") return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill();
  throw std::runtime_error("redis-server did not start on port " + std::to_string(port_) +
                           " (is the redis-server package installed?)");
}

void RedisServer::kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

std::string RedisServer::cli(const std::string& args) const {
  const std::string auth = password_.empty() ? "" : " --no-auth-warning -a " + password_;
  std::string out =
      runCommand("redis-cli -p " + std::to_string(port_) + auth + " " + args + " 2>/dev/null").out;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace coopmanip::test
