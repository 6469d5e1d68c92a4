// libFuzzer target: one message of the live page's WebSocket (docs/live_page.md), read and checked against the
// reference scenario as the server does. Bad input may only be answered with an error: never a throw, a crash
// or a hang; a good "set" holds a scenario that takes the same setting again.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/live_command.hpp"
#include "io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coopmanip::io::Scenario reference =
      coopmanip::io::loadScenario(COOPMANIP_SOURCE_DIR "/scenarios/two_puma_box.yaml", {});
  if (size > 4096) return 0;  // the server answers longer commands with an error before reading them
  const std::string message(reinterpret_cast<const char*>(data), size);
  const coopmanip::io::PageCommand read = coopmanip::io::readPageCommand(message, reference);
  if (read.error.empty() && read.command.kind == coopmanip::io::LiveCommand::Kind::kSet) {
    if (!read.next) std::abort();  // a good set must carry the scenario it makes
    const coopmanip::io::PageCommand again = coopmanip::io::readPageCommand(message, *read.next);
    if (!again.error.empty()) std::abort();  // what was good once stays good
  }
  return 0;
}
