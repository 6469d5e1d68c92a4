// libFuzzer target: a study file, loaded as `coopmanip batch` loads it (the cases expanded and every value they
// can take checked against the base scenario), then each case's settings applied to that scenario as a case's
// run applies them. Bad input may only be refused with io::InputError (what batch reports with exit 2), never
// crash, hang or exit.
//
// The input is written to <tmp>/studies/input.yaml beside links <tmp>/scenarios and <tmp>/models to the
// source's, so that inputs name base scenarios as the shipped studies do (../scenarios/two_puma_box.yaml).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/input_error.hpp"
#include "io/scenario.hpp"
#include "io/study.hpp"

namespace {

namespace fs = std::filesystem;

// The input's folder, removed when the fuzzer exits.
struct InputFolder {
  InputFolder() : dir(fs::temp_directory_path() / ("coopmanip_fuzz_study_" + std::to_string(getpid()))) {
    fs::create_directories(dir / "studies");
    std::error_code ec;
    for (const char* linked : {"scenarios", "models"})
      fs::create_directory_symlink(fs::path(COOPMANIP_SOURCE_DIR) / linked, dir / linked, ec);
  }
  ~InputFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);  // the links, not what they point to
  }
  fs::path dir;
};

const std::string& inputPath() {
  static const InputFolder folder;
  static const std::string path = (folder.dir / "studies" / "input.yaml").string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;  // study files are small; long inputs only slow the search down
  {
    std::ofstream out(inputPath(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const coopmanip::io::Study study = coopmanip::io::loadStudy(inputPath());
    // A case's scenario, as runCase loads it: the first and the last case (the others take the same paths).
    if (!study.cases.empty()) {
      coopmanip::io::loadScenario(study.scenario, study.overrides(study.cases.front()));
      coopmanip::io::loadScenario(study.scenario, study.overrides(study.cases.back()));
    }
  } catch (const coopmanip::io::InputError&) {
  }
  return 0;
}
