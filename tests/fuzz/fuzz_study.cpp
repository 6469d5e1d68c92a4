// libFuzzer target: a study file, loaded as `coopmanip batch` loads it (the cases expanded and every value
// they can take checked against the base scenario), then its first and last case's scenario loaded as a
// case's run loads it. Bad input may only be refused with io::InputError (what batch reports with exit 2),
// never crash, hang or exit. Inputs name their base scenario as the shipped studies do
// (../scenarios/two_puma_box.yaml).

#include <cstddef>
#include <cstdint>
#include <string>

#include "input_file.hpp"
#include "io/input_error.hpp"
#include "io/scenario.hpp"
#include "io/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;  // study files are small; long inputs only slow the search down
  static const coopmanip::fuzz::InputFile input("studies", {"scenarios", "models"});
  input.write(data, size);
  try {
    const coopmanip::io::Study study = coopmanip::io::loadStudy(input.path());
    // A case's scenario, as runCase loads it: the first and the last case (the others take the same paths).
    if (!study.cases.empty()) {
      coopmanip::io::loadScenario(study.scenario, study.overrides(study.cases.front()));
      coopmanip::io::loadScenario(study.scenario, study.overrides(study.cases.back()));
    }
  } catch (const coopmanip::io::InputError&) {
  }
  return 0;
}
