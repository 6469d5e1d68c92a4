#include "redis/kept_connection.hpp"

namespace coopmanip::redis {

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
