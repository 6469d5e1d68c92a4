#pragma once

// Scenarios: the YAML description of one run of the closed loop, and `--set key=value` overrides by dotted
// path. Every settable value is one field of a table (scenario.cpp) with its type, range and unit; files, the
// command line and (later) the web page and Redis all go through the same checks.

#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::io {

struct Scenario {
  std::string name = "two_puma_box";  // the file's stem
  std::string source;                 // the file it came from
  sim::LoopConfig loop;               // world, arm model, initial state, gains, safety
  control::Setpoint<sim::kArms> setpoint;
  double duration = 10.0;  // s of sim time
};

/// One settable field: its dotted path, what it takes, and its unit.
struct ScenarioField {
  std::string path;
  std::string expected;  // "a number from 0 to 1e9 (1/s^2)", "one of: sine, hold, ..."
};

/// Every dotted path a scenario file or --set may use.
const std::vector<ScenarioField>& scenarioFields();

/// The homework's setup with every model file resolved against `models_dir`.
Scenario defaultScenario(const std::string& models_dir);

/// Reads a scenario file (values not given keep the defaults; paths in it are relative to the file), then
/// applies `overrides` ("path=value", value in YAML: 0.2, weld, [0, 0, 0.4]). Throws InputError naming the
/// file and line (or "--set"), the field and what it expected; an unknown path lists every allowed one.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& models_dir);

/// Applies one "path=value" to a scenario, with the same checks. `source` names where it came from in errors.
void applySetting(Scenario& scenario, const std::string& assignment, const std::string& source);

}  // namespace coopmanip::io
