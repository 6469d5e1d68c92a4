#pragma once

// A Redis connection for the bridges (hiredis, synchronous, one thread): the address as users write it, a
// reconnect with backoff after the server goes away, pipelined commands, and the value format the reference
// framework's tools read (vectors as JSON array strings such as "[0.0,0.149,0.4]").

#include <chrono>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct redisContext;
struct redisReply;

namespace coopmanip::redis {

class RedisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Address {
  std::string host = "127.0.0.1";
  int port = 6379;
  std::string password;  // empty: no AUTH
  int db = 0;
  std::string text() const { return host + ":" + std::to_string(port); }
};

/// "HOST:PORT", "HOST" (port 6379) or "redis://[:password@]host[:port][/db]". Throws RedisError naming what
/// was expected.
Address parseAddress(const std::string& text);

/// One connection. Every call returns false (and the connection is dropped) when the server cannot be
/// reached; connect() again later (Backoff says when).
class Client {
 public:
  explicit Client(Address address) : address_(std::move(address)) {}
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Connects (with a 200 ms timeout), authenticates and selects the database. error() says why not.
  bool connect();
  bool connected() const { return context_ != nullptr; }
  void disconnect();
  const std::string& error() const { return error_; }
  const Address& address() const { return address_; }

  /// SETs pairs of (key, value) in one MSET. False when the connection failed.
  bool set(std::span<const std::pair<std::string, std::string>> pairs);
  /// GETs keys in one MGET; a missing key gives nullopt. False when the connection failed.
  bool get(std::span<const std::string> keys, std::vector<std::optional<std::string>>& values);

 private:
  bool fail(const std::string& what);
  redisReply* send();              // argv_/argl_ as one command; the reply, or nullptr after fail()
  bool finish(redisReply* reply);  // frees it; false (and disconnected) if it was an error
  Address address_;
  redisContext* context_ = nullptr;
  std::string error_;
  std::vector<const char*> argv_;
  std::vector<std::size_t> argl_;
};

/// Reconnect delays: 100 ms, doubling to 2 s; reset() after a success.
class Backoff {
 public:
  using Clock = std::chrono::steady_clock;
  bool due() const { return Clock::now() >= next_; }
  void failed() {
    next_ = Clock::now() + delay_;
    delay_ = std::min(delay_ * 2, std::chrono::milliseconds(2000));
  }
  void reset() { delay_ = std::chrono::milliseconds(100); }

 private:
  Clock::time_point next_{};
  std::chrono::milliseconds delay_{100};
};

// --- Values.
// ---------------------------------------------------------------------------------------------------
/// "[0.0,0.149,0.4]": shortest round-trip digits, no spaces.
std::string formatVector(std::span<const double> v);
/// A number alone, as a vector of one would read: "-15.0".
std::string formatNumber(double v);
/// Parses a JSON array of exactly `size` finite numbers (or, for size 0, a single finite number). Throws
/// RedisError saying what was wrong: not JSON, wrong length, not finite.
std::vector<double> parseVector(std::string_view text, std::size_t size);
double parseNumber(std::string_view text);

}  // namespace coopmanip::redis
