#pragma once

// The reference scene for tests: the default scenario file, loaded as `coopmanip run` loads it.

#include <string>
#include <vector>

#include "io/scenario.hpp"

namespace coopmanip::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(COOPMANIP_SOURCE_DIR) + "/" + relative;
}

inline io::Scenario referenceScenario(const std::vector<std::string>& overrides = {}) {
  return io::loadScenario(sourcePath("scenarios/two_puma_box.yaml"), overrides, sourcePath("models"));
}

}  // namespace coopmanip::test
