// libFuzzer target: one `--set path=value` (also what the live page and the Redis input keys send), applied
// to the reference scenario with the checks of --set. Bad input may only be refused with io::InputError.

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/input_error.hpp"
#include "io/live_setting.hpp"
#include "io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coopmanip::io::Scenario reference =
      coopmanip::io::loadScenario(COOPMANIP_SOURCE_DIR "/scenarios/two_puma_box.yaml", {});
  if (size > 4096) return 0;  // the page's limit for a command
  const std::string assignment(reinterpret_cast<const char*>(data), size);
  coopmanip::io::Scenario scenario = reference;
  try {
    coopmanip::io::applySetting(scenario, assignment, "--set");
  } catch (const coopmanip::io::InputError&) {
  }
  coopmanip::io::Scenario live = reference;
  try {
    coopmanip::io::checkLiveSetting(live, assignment, "web");
  } catch (const coopmanip::io::InputError&) {
  }
  return 0;
}
