#include "redis/kept_connection.hpp"

#include <cstdarg>
#include <cstdio>

namespace coopmanip::redis {

void sayTo(const std::function<void(const std::string&)>& to, const char* format, ...) {
  if (!to) return;
  char text[512];
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  to(text);
}

bool KeptConnection::up() {
  if (client_.connected()) return true;
  if (!backoff_.due()) return false;
  if (!client_.connect()) {
    backoff_.failed();
    return false;
  }
  backoff_.reset();
  if (tell) tell("redis: connected to " + client_.address().text() + " again");
  lost_said_ = false;
  return true;
}

void KeptConnection::lost() {
  if (!lost_said_ && warn)
    warn("lost the connection to Redis at " + client_.address().text() + " (" + client_.error() +
         "); going on, reconnecting");
  lost_said_ = true;
  client_.disconnect();
  backoff_.failed();
}

}  // namespace coopmanip::redis
