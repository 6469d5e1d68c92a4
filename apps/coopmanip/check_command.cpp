#include "check_command.hpp"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "io/feasibility_report.hpp"
#include "run_command.hpp"

namespace coopmanip::app {

namespace {

struct CheckOptions {
  std::string scenario;
  std::vector<std::string> settings;
  bool json = false;
};

int check(const CheckOptions& options) {
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  if (!loadScenarioAndModel("coopmanip check", options.scenario, options.settings, -1.0, scenario, model))
    return 2;
  const sim::FeasibilityReport report = io::checkScenario(scenario, *model);
  if (options.json) {
    std::fputs(io::reportJson(report, *model).c_str(), stdout);
  } else {
    for (const sim::FeasibilityFailure& f : report.failures) std::printf("%s\n", f.message.c_str());
    std::printf("%s: %s\n", scenario.name.c_str(), io::verdictLine(report, *model, scenario.duration).c_str());
  }
  return report.feasible() ? 0 : 2;
}

}  // namespace

void addCheckCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Check a scenario's task before any physics: every arm kept on its grasp along the trajectory (reach, "
      "joint-limit margins, manipulability, predicted torques, collisions); exit 0 feasible, 2 not");
  cmd->add_option("scenario", options->scenario, "Scenario (YAML); default: scenarios/two_puma_box.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", options->settings, "Override a scenario value by its dotted path (key=value)")
      ->allow_extra_args(false);
  cmd->add_flag("--json", options->json, "Print the report as JSON (per arm figures and the failures)");
  cmd->callback([options, &exit_code] { exit_code = check(*options); });
}

bool checkBeforeRun(const io::Scenario& scenario, const sim::LoopModel& model) {
  if (scenario.check == io::TaskCheck::kOff) return true;
  const sim::FeasibilityReport report = io::checkScenario(scenario, model);
  std::printf("check: %s\n", io::verdictLine(report, model, scenario.duration).c_str());
  if (report.feasible() || scenario.check != io::TaskCheck::kStrict) return true;
  for (const sim::FeasibilityFailure& f : report.failures) std::fprintf(stderr, "coopmanip run: %s\n", f.message.c_str());
  std::fprintf(stderr, "coopmanip run: run.check: strict: the task is not feasible; not run\n");
  return false;
}

}  // namespace coopmanip::app
