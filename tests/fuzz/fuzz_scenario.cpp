// libFuzzer target: a scenario file, loaded as `coopmanip run` loads it (the cell checked against its arms'
// models, the world composed) and its loop's models and data made. Bad input may only be refused the way run
// refuses it (io::InputError; std::runtime_error from the world or an arm model), never crash, hang or exit.
//
// The input is written to <tmp>/scenarios/input.yaml beside a link <tmp>/models to the source's models/, so
// that inputs name arm models as the shipped scenarios do (../models/puma560_gripper.xml).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/input_error.hpp"
#include "io/scenario.hpp"

namespace {

namespace fs = std::filesystem;

// The input's folder, removed when the fuzzer exits.
struct InputFolder {
  InputFolder() : dir(fs::temp_directory_path() / ("coopmanip_fuzz_scenario_" + std::to_string(getpid()))) {
    fs::create_directories(dir / "scenarios");
    std::error_code ec;
    fs::create_directory_symlink(fs::path(COOPMANIP_SOURCE_DIR) / "models", dir / "models", ec);
  }
  ~InputFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);  // the link, not what it points to
  }
  fs::path dir;
};

const std::string& inputPath() {
  static const InputFolder folder;
  static const std::string path = (folder.dir / "scenarios" / "input.yaml").string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16384) return 0;  // scenario files are small; long inputs only slow the search down
  {
    std::ofstream out(inputPath(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const coopmanip::io::Scenario scenario = coopmanip::io::loadScenario(inputPath(), {});
    const coopmanip::sim::LoopModel model(scenario.loop);
    coopmanip::sim::LoopData loop(model);
    loop.setpoint = scenario.setpoint;
    coopmanip::sim::reset(model, loop);
  } catch (const coopmanip::io::InputError&) {
  } catch (const std::runtime_error&) {  // SimError, ModelError: run says "file: why" and exits 2
  }
  return 0;
}
