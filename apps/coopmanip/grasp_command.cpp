#include "grasp_command.hpp"

#include <iostream>
#include <memory>
#include <string>

#include "coopmanip/grasp/grasp_error.hpp"
#include "io/grasp_report.hpp"
#include "io/input_error.hpp"

namespace coopmanip::app {

namespace {

struct GraspOptions {
  std::string file;
  bool json = false;
};

int runGrasp(const GraspOptions& options) {
  io::GraspProblem problem;
  try {
    problem = io::loadGraspProblem(options.file);
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip grasp: " << e.what() << "\n";
    return 2;
  }
  try {
    const io::GraspAnalysis analysis = io::analyse(problem);
    if (options.json)
      std::cout << io::jsonReport(analysis).dump(2) << "\n";
    else
      std::cout << io::textReport(analysis);
  } catch (const grasp::GraspError& e) {
    std::string who;
    for (int g : e.grasps()) who += (who.empty() ? "" : ", ") + problem.names.at(g - 1);
    const std::string message = e.what();
    const bool about_members = message.rfind("members:", 0) == 0;
    std::cerr << "coopmanip grasp: " << options.file << ": " << (about_members ? "" : "grasps: ") << message
              << (who.empty() ? "" : " [" + who + "]") << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

void addGraspCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<GraspOptions>();
  CLI::App* cmd = app.add_subcommand(
      "grasp",
      "Virtual linkage analysis of a multi-grasp layout: G and its blocks, the grasp wrenches for a "
      "wanted resultant and internal forces, and the mobility count");
  cmd->add_option("file", options->file, "Grasp problem (YAML; schema in README.md)")->required();
  cmd->add_flag("--json", options->json, "Print one JSON object instead of the text report");
  cmd->callback([options, &exit_code] { exit_code = runGrasp(*options); });
}

}  // namespace coopmanip::app
