#pragma once

// The reference scene for tests: the default scenario file, loaded as `coopmanip run` loads it.

#include <string>
#include <vector>

#include "io/scenario.hpp"
#include "support/cell_yaml.hpp"

namespace coopmanip::test {

inline io::Scenario referenceScenario(const std::vector<std::string>& overrides = {}) {
  return io::loadScenario(sourcePath("scenarios/two_puma_box.yaml"), overrides);
}

}  // namespace coopmanip::test
