#pragma once

// A connection to Redis kept up over a run: lost, it is said once and retried with backoff; back, it is said
// again. What `coopmanip sim` and `coopmanip control` talk through.

#include <functional>
#include <string>

#include "redis/redis_client.hpp"

namespace coopmanip::redis {

/// A printf-formatted line to `to` (a terminal's teller), if it is set.
void sayTo(const std::function<void(const std::string&)>& to, const char* format, ...)
    __attribute__((format(printf, 2, 3)));

class KeptConnection {
 public:
  explicit KeptConnection(Client& client) : client_(client) {}

  /// Lines for the terminal: `tell` (connected again), `warn` (lost). May be empty.
  std::function<void(const std::string&)> tell, warn;

  /// True when connected, reconnecting first when the backoff allows.
  bool up();
  /// The connection failed a call: said once, closed, retried later.
  void lost();
  Client& client() { return client_; }

 private:
  Client& client_;
  Backoff backoff_;
  bool lost_said_ = false;
};

}  // namespace coopmanip::redis
