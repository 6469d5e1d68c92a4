#include "redis/redis_client.hpp"

#include <hiredis/hiredis.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace coopmanip::redis {

Address parseAddress(const std::string& text) {
  Address a;
  std::string rest = text;
  const auto bad = [&](const std::string& why) {
    return RedisError("--redis: expected HOST:PORT or redis://[:password@]host:port/db, got '" + text +
                      "' (" + why + ")");
  };
  if (rest.rfind("redis://", 0) == 0) {
    rest = rest.substr(8);
    if (const auto at = rest.rfind('@'); at != std::string::npos) {
      std::string user = rest.substr(0, at);
      rest = rest.substr(at + 1);
      if (const auto colon = user.find(':'); colon != std::string::npos) a.password = user.substr(colon + 1);
    }
    if (const auto slash = rest.find('/'); slash != std::string::npos) {
      const std::string db = rest.substr(slash + 1);
      rest = rest.substr(0, slash);
      if (!db.empty()) {
        const auto r = std::from_chars(db.data(), db.data() + db.size(), a.db);
        if (r.ec != std::errc() || r.ptr != db.data() + db.size() || a.db < 0)
          throw bad("the database is not a number");
      }
    }
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    rest = rest.substr(0, colon);
    const auto r = std::from_chars(port.data(), port.data() + port.size(), a.port);
    if (r.ec != std::errc() || r.ptr != port.data() + port.size() || a.port < 1 || a.port > 65535)
      throw bad("the port is not a number from 1 to 65535");
  }
  if (rest.empty()) throw bad("no host");
  a.host = rest;
  return a;
}

Client::~Client() { disconnect(); }

void Client::disconnect() {
  if (context_) redisFree(context_);
  context_ = nullptr;
}

bool Client::fail(const std::string& what) {
  error_ = what;
  disconnect();
  return false;
}

redisReply* Client::send() {
  auto* reply = static_cast<redisReply*>(
      redisCommandArgv(context_, static_cast<int>(argv_.size()), argv_.data(), argl_.data()));
  if (!reply) fail(context_->errstr);
  return reply;
}

bool Client::finish(redisReply* reply) {
  const bool ok = reply->type != REDIS_REPLY_ERROR;
  if (!ok) error_ = reply->str;
  freeReplyObject(reply);
  return ok || fail(error_);
}

bool Client::connect() {
  disconnect();
  const timeval timeout{0, 200000};
  context_ = redisConnectWithTimeout(address_.host.c_str(), address_.port, timeout);
  if (!context_) return fail("out of memory");
  if (context_->err) return fail(context_->errstr);
  redisSetTimeout(context_, timeval{1, 0});  // a server that stops answering is a lost connection
  const auto command = [&](std::vector<std::string> args) {
    argv_.clear();
    argl_.clear();
    for (const std::string& a : args) {
      argv_.push_back(a.data());
      argl_.push_back(a.size());
    }
    redisReply* reply = send();
    return reply && finish(reply);
  };
  if (!address_.password.empty() && !command({"AUTH", address_.password})) return false;
  if (address_.db != 0 && !command({"SELECT", std::to_string(address_.db)})) return false;
  return command({"PING"});
}

bool Client::set(std::span<const std::pair<std::string, std::string>> pairs) {
  if (!context_) return false;
  if (pairs.empty()) return true;
  argv_.assign(1, "MSET");
  argl_.assign(1, 4);
  for (const auto& [k, v] : pairs) {
    argv_.push_back(k.data());
    argl_.push_back(k.size());
    argv_.push_back(v.data());
    argl_.push_back(v.size());
  }
  redisReply* reply = send();
  return reply && finish(reply);
}

bool Client::get(std::span<const std::string> keys, std::vector<std::optional<std::string>>& values) {
  values.assign(keys.size(), std::nullopt);
  if (!context_) return false;
  if (keys.empty()) return true;
  argv_.assign(1, "MGET");
  argl_.assign(1, 4);
  for (const std::string& k : keys) {
    argv_.push_back(k.data());
    argl_.push_back(k.size());
  }
  redisReply* reply = send();
  if (!reply) return false;
  if (reply->type == REDIS_REPLY_ARRAY && reply->elements == keys.size()) {
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (reply->element[i]->type == REDIS_REPLY_STRING)
        values[i] = std::string(reply->element[i]->str, reply->element[i]->len);
  }
  const bool ok = reply->type == REDIS_REPLY_ARRAY;
  if (!ok) error_ = reply->type == REDIS_REPLY_ERROR ? reply->str : "unexpected reply to MGET";
  freeReplyObject(reply);
  return ok || fail(error_);
}

std::string formatNumber(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  std::string s(buffer, r.ptr);
  if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string formatVector(std::span<const double> v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s.append(i ? "," : "").append(formatNumber(v[i]));
  return s + "]";
}

std::vector<double> parseVector(std::string_view text, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw RedisError("not JSON");
  if (!j.is_array()) throw RedisError("expected a JSON array of " + std::to_string(size) + " numbers");
  if (j.size() != size)
    throw RedisError("expected " + std::to_string(size) + " numbers, got " + std::to_string(j.size()));
  std::vector<double> v;
  for (const auto& x : j) {
    if (!x.is_number()) throw RedisError("expected numbers, got " + x.dump());
    v.push_back(x.get<double>());
    if (!std::isfinite(v.back())) throw RedisError("not finite");
  }
  return v;
}

double parseNumber(std::string_view text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_number()) throw RedisError("expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw RedisError("not finite");
  return v;
}

}  // namespace coopmanip::redis
