// libFuzzer target: a grasp problem file (`coopmanip grasp FILE.yaml`), parsed, analysed and reported. Bad
// input may only be refused (io::InputError, grasp::GraspError: what the command turns into one line and exit
// 2).

#include <cstddef>
#include <cstdint>
#include <string>

#include "coopmanip/grasp/grasp_error.hpp"
#include "io/grasp_problem.hpp"
#include "io/grasp_report.hpp"
#include "io/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const coopmanip::io::GraspProblem problem = coopmanip::io::parseGraspProblem(text, "fuzz.yaml");
    const coopmanip::io::GraspAnalysis analysis = coopmanip::io::analyse(problem);
    (void)coopmanip::io::textReport(analysis);
    (void)coopmanip::io::jsonReport(analysis).dump();
  } catch (const coopmanip::io::InputError&) {
  } catch (const coopmanip::grasp::GraspError&) {
  }
  return 0;
}
