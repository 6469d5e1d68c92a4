// libFuzzer target: a scenario file, loaded as `coopmanip run` loads it (the cell checked against its arms'
// models, the world composed) and its loop's models and data made. Bad input may only be refused the way run
// refuses it (io::InputError; std::runtime_error from the world or an arm model), never crash, hang or exit.
// Inputs name arm models as the shipped scenarios do (../models/puma560_gripper.xml).

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "coopmanip/sim/closed_loop.hpp"
#include "input_file.hpp"
#include "io/input_error.hpp"
#include "io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16384) return 0;  // scenario files are small; long inputs only slow the search down
  static const coopmanip::fuzz::InputFile input("scenarios", {"models"});
  input.write(data, size);
  try {
    const coopmanip::io::Scenario scenario = coopmanip::io::loadScenario(input.path(), {});
    const coopmanip::sim::LoopModel model(scenario.loop);
    coopmanip::sim::LoopData loop(model);
    loop.setpoint = scenario.setpoint;
    coopmanip::sim::reset(model, loop);
  } catch (const coopmanip::io::InputError&) {
  } catch (const std::runtime_error&) {  // SimError, ModelError: run says "file: why" and exits 2
  }
  return 0;
}
