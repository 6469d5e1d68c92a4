#include "plot_command.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "io/plots.hpp"

namespace coopmanip::app {

bool parseSize(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) return false;
  try {
    std::size_t used_w = 0, used_h = 0;
    width = std::stoi(text.substr(0, x), &used_w);
    height = std::stoi(text.substr(x + 1), &used_h);
    return used_w == x && used_h == text.size() - x - 1 && width > 0 && height > 0;
  } catch (const std::exception&) {
    return false;
  }
}

std::string runTitle(const std::string& run_dir) {
  std::ifstream in(std::filesystem::path(run_dir) / "summary.json");
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.contains("scenario") && j["scenario"].is_string()) return j["scenario"].get<std::string>();
  } catch (const std::exception&) {
  }
  return std::filesystem::path(run_dir).filename().string();
}

namespace {

struct PlotOptions {
  std::string dir;
  std::string size = "1280x720";
};

int runPlot(const PlotOptions& options) {
  int width = 0, height = 0;
  if (!parseSize(options.size, width, height)) {
    std::cerr << "coopmanip plot: --size: expected WIDTHxHEIGHT such as 1280x720, got '" << options.size
              << "'\n";
    return 2;
  }
  try {
    for (const std::string& file : io::writePlots(options.dir, runTitle(options.dir), width, height))
      std::cout << file << "\n";
  } catch (const io::PlotError& e) {
    std::cerr << "coopmanip plot: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

void addPlotCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* cmd =
      app.add_subcommand("plot", "PNG plots of a finished run, drawn by gnuplot from its log.csv");
  cmd->add_option("run_dir", options->dir, "A folder written by coopmanip run")->required();
  cmd->add_option("--size", options->size, "Image size WIDTHxHEIGHT (pixels); default 1280x720");
  cmd->callback([options, &exit_code] { exit_code = runPlot(*options); });
}

}  // namespace coopmanip::app
