// The coopmanip command line: one thin subcommand per capability; the work is in the libraries.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "batch_command.hpp"
#include "check_command.hpp"
#include "grasp_command.hpp"
#include "plot_command.hpp"
#include "remote_commands.hpp"
#include "run_command.hpp"
#include "scene_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"coopmanip: cooperative manipulation with several arms"};
  app.set_version_flag("--version", COOPMANIP_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  coopmanip::app::addGraspCommand(app, exit_code);
  coopmanip::app::addRunCommand(app, exit_code);
  coopmanip::app::addBatchCommand(app, exit_code);
  coopmanip::app::addSceneCommand(app, exit_code);
  coopmanip::app::addCheckCommand(app, exit_code);
  coopmanip::app::addPlotCommand(app, exit_code);
  coopmanip::app::addRemoteCommands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other input error; --help says the rest.
    std::cerr << "coopmanip: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "coopmanip: internal error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
