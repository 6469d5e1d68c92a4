#include "io/live_command.hpp"

#include <algorithm>
#include <cmath>

#include "io/input_error.hpp"
#include "io/live_setting.hpp"

namespace coopmanip::io {

using nlohmann::json;

bool readPush(const nlohmann::json& value, std::array<double, 3>& force) {
  if (!value.is_array() || value.size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!value[k].is_number()) return false;
    force[k] = value[k].get<double>();
    if (!std::isfinite(force[k])) return false;
  }
  return std::hypot(force[0], force[1], force[2]) <= sim::kMaxHandPush;
}

std::string pushExpected() {
  return "[x, y, z] (N, world) of at most " + std::to_string(static_cast<int>(sim::kMaxHandPush)) + " N";
}

PageCommand readPageCommand(const std::string& message, const Scenario& scenario) {
  PageCommand out;
  const json in = json::parse(message, nullptr, false);
  if (in.is_object() && in.contains("id") && (in["id"].is_number() || in["id"].is_string())) out.id = in["id"];
  const auto fail = [&](const std::string& why) {
    out.error = why;
    return out;
  };
  if (in.is_discarded()) return fail("not JSON: expected an object such as {\"type\": \"pause\"}");
  if (!in.is_object() || !in.contains("type") || !in["type"].is_string())
    return fail("expected an object with a \"type\": set, push, pause, resume or reset");
  const std::string type = in["type"];
  LiveCommand& cmd = out.command;
  if (type == "pause" || type == "resume" || type == "reset") {
    cmd.kind = type == "pause"    ? LiveCommand::Kind::kPause
               : type == "resume" ? LiveCommand::Kind::kResume
                                  : LiveCommand::Kind::kReset;
    return out;
  }
  if (type == "push") {
    cmd.kind = LiveCommand::Kind::kPush;
    cmd.number = sim::kHandPushHold;
    if (!in.contains("force") || !readPush(in["force"], cmd.force))
      return fail("push: expected \"force\": " + pushExpected());
    return out;
  }
  if (type != "set") return fail("unknown type '" + type + "': expected set, push, pause, resume or reset");
  if (!in.contains("path") || !in["path"].is_string()) return fail("set: expected a \"path\" string");
  if (!in.contains("value")) return fail("set: expected a \"value\"");
  const std::string path = in["path"];
  const json& value = in["value"];
  if (path == "run.slowdown") {
    if (!value.is_number() || !(value.get<double>() >= 0.01 && value.get<double>() <= 1000.0))
      return fail("run.slowdown: expected a number from 0.01 to 1000, got " + value.dump());
    cmd.kind = LiveCommand::Kind::kSlowdown;
    cmd.number = value.get<double>();
    return out;
  }
  // The value as --set would read it: strings as they are, numbers and arrays in JSON (which is YAML).
  const std::string assignment = path + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  if (assignment.size() >= cmd.assignment.size()) return fail(path + ": value too long");
  Scenario next = scenario;
  try {
    checkLiveSetting(next, assignment, "web");
  } catch (const InputError& e) {
    return fail(e.what());
  }
  cmd.kind = LiveCommand::Kind::kSet;
  std::copy(assignment.begin(), assignment.end(), cmd.assignment.begin());
  cmd.assignment[assignment.size()] = '\0';
  out.next = std::move(next);
  return out;
}

}  // namespace coopmanip::io
