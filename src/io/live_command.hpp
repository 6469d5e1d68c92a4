#pragma once

// The live page's command messages (docs/live_page.md): one JSON object per WebSocket message, read and
// checked here, away from the server, so the checks can be tested and fuzzed on their own.
//
//   {"type": "pause" | "resume" | "reset", "id": ...}
//   {"type": "set", "path": "controller.internal_tension", "value": -20, "id": ...}   (any live path)
//   {"type": "set", "path": "run.slowdown", "value": 2}
//   {"type": "push", "force": [fx, fy, fz], "id": ...}   (N, world, at the object's COM, for sim::kHandPushHold)

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/live_channel.hpp"
#include "io/scenario.hpp"

namespace coopmanip::io {

struct PageCommand {
  nlohmann::json id;            // the message's "id" (number or string) to answer with; null when none
  std::string error;            // empty when the command is good: then `command` is what to send
  LiveCommand command;
  std::optional<Scenario> next;  // a good "set": the scenario as it will be once the loop has applied it
};

/// A push's force from JSON: [x, y, z], finite numbers (N) whose norm is at most sim::kMaxHandPush.
bool readPush(const nlohmann::json& value, std::array<double, 3>& force);
/// What readPush expects, for an error line: "[x, y, z] (N, world) of at most 50 N".
std::string pushExpected();

/// Reads one message against the run's current `scenario` (for a "set": the same checks as --set and the
/// live paths only). Never throws for bad input: the problem is in `error`, one line.
PageCommand readPageCommand(const std::string& message, const Scenario& scenario);

}  // namespace coopmanip::io
