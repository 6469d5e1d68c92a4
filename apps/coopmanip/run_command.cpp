#include "run_command.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "coopmanip/model/robot_model.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "data_dir.hpp"
#include "io/input_error.hpp"
#include "io/plots.hpp"
#include "io/run_log.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "plot_command.hpp"
#include "video/video_recorder.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }

struct RunOptions {
  std::string scenario;
  bool headless = false;
  double duration = -1.0;
  double slowdown = 1.0;
  std::string out;
  std::vector<std::string> settings;
  std::string record;  // .mp4, empty: no video
  std::string camera = "front";
  std::string video_size = "1280x720";
  double fps = 30.0;
  bool plots = false;
  std::string plot_size = "1280x720";
};

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &tm);
  return buffer;
}

void progress(double fraction, double t, bool tty) {
  if (!tty) return;
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%  t = %.1f s", filled, "##############################",
               width - filled, "", static_cast<int>(fraction * 100.0), t);
  std::fflush(stderr);
}

int runScenario(const RunOptions& options) {
  const std::string data = dataDir();
  const std::string models = (fs::path(data) / "models").string();
  const std::string scenario_file = options.scenario.empty()
                                        ? (fs::path(data) / "scenarios" / "two_puma_box.yaml").string()
                                        : options.scenario;

  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  try {
    scenario = io::loadScenario(scenario_file, options.settings, models);
    if (options.duration > 0.0) scenario.duration = options.duration;
    model = std::make_unique<sim::LoopModel>(scenario.loop);
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip run: " << e.what() << "\n";
    return 2;
  } catch (const std::runtime_error& e) {  // SimError, ModelError: the models do not fit together
    std::cerr << "coopmanip run: " << scenario_file << ": " << e.what() << "\n";
    return 2;
  }

  const fs::path out =
      options.out.empty() ? fs::path("results") / (scenario.name + "-" + timestamp()) : fs::path(options.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "coopmanip run: --out: cannot create " << out.string() << ": " << ec.message() << "\n";
    return 2;
  }

  sim::LoopData data_(*model);
  data_.setpoint = scenario.setpoint;
  sim::reset(*model, data_);
  std::unique_ptr<io::CsvLog> log;
  try {
    log = std::make_unique<io::CsvLog>((out / "log.csv").string());
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip run: --out: " << e.what() << "\n";
    return 2;
  }
  io::RunSummary summary;

  // Video and plots are extras: if they cannot be made the run still runs and writes its results (exit 4).
  bool extras_failed = false;
  int plot_width = 0, plot_height = 0;
  if (options.plots && !parseSize(options.plot_size, plot_width, plot_height)) {
    std::cerr << "coopmanip run: --plot-size: expected WIDTHxHEIGHT such as 1280x720, got '"
              << options.plot_size << "'\n";
    return 2;
  }
  std::unique_ptr<video::VideoRecorder> recorder;
  if (!options.record.empty()) {
    video::VideoOptions video;
    video.path = options.record;
    video.camera = options.camera;
    video.fps = options.fps;
    if (!parseSize(options.video_size, video.width, video.height)) {
      std::cerr << "coopmanip run: --video-size: expected WIDTHxHEIGHT such as 1280x720, got '"
                << options.video_size << "'\n";
      return 2;
    }
    try {
      recorder = std::make_unique<video::VideoRecorder>(model->world.mj.get(), video);
    } catch (const video::RenderError& e) {
      std::cerr << "coopmanip run: --record: " << e.what() << "; running without video\n";
      extras_failed = true;
    }
  }
  char overlay[160];

  const long cycles = std::max(1L, std::lround(scenario.duration / model->control_period));
  const bool tty = isatty(STDERR_FILENO);
  std::printf("coopmanip run: %s, %s grasp, %.1f s of sim time%s\n", scenario.name.c_str(),
              std::string(sim::graspTypeName(model->world.grasp)).c_str(), scenario.duration,
              options.headless ? ", headless" : "");
  std::fflush(stdout);

  g_stop = false;
  auto previous_int = std::signal(SIGINT, onSignal);
  auto previous_term = std::signal(SIGTERM, onSignal);

  control::Mode mode = control::Mode::kStabilising;
  const auto start = Clock::now();
  auto next_status = start + std::chrono::seconds(1);
  int last_percent = -1;
  long k = 0;
  for (; k < cycles && !g_stop; ++k) {
    const control::SafetyEvent* event = sim::cycle(*model, data_);
    const sim::Sample& s = data_.sample;
    log->append(s);
    summary.add(s);
    if (recorder && recorder->due(s.t)) {
      std::snprintf(overlay, sizeof overlay, "t = %.2f s   %s   tension %.1f N", s.t,
                    std::string(control::modeName(s.mode)).c_str(), s.tension_meas);
      recorder->offer(data_.world.mj.get(), overlay);
    }
    if (event) {
      summary.addEvent(*event);
      if (tty && options.headless) std::fputc('\n', stderr);
      std::printf("t = %.3f s: safety: %s: %s; latched the safe controller\n", event->t,
                  std::string(control::safetyKindName(event->kind)).c_str(), event->message.c_str());
      std::fflush(stdout);
    }
    if (s.mode != mode) {
      mode = s.mode;
      if (tty && options.headless) std::fputc('\n', stderr);
      std::printf("t = %.3f s: mode %s\n", s.t, std::string(control::modeName(mode)).c_str());
      std::fflush(stdout);
    }
    if (options.headless) {
      const int percent = static_cast<int>(100 * (k + 1) / cycles);
      if (percent != last_percent) {
        last_percent = percent;
        progress(static_cast<double>(k + 1) / cycles, s.t, tty);
      }
    } else {
      const double t_next = (k + 1) * model->control_period * options.slowdown;
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_next)));
      if (Clock::now() >= next_status) {
        next_status += std::chrono::seconds(1);
        const double wall = std::chrono::duration<double>(Clock::now() - start).count();
        std::printf(
            "t = %6.2f s  %-11s  object (%.3f, %.3f, %.3f) m  error %.1f mm  tension %.2f N  %.2fx real "
            "time\n",
            s.t, std::string(control::modeName(s.mode)).c_str(), s.object.p_WC.x(), s.object.p_WC.y(),
            s.object.p_WC.z(), 1e3 * (s.desired.p - s.object.p_WC).norm(), s.tension_meas, s.t / wall);
        std::fflush(stdout);
      }
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::signal(SIGINT, previous_int);
  std::signal(SIGTERM, previous_term);
  if (tty && options.headless) std::fputc('\n', stderr);
  if (g_stop) std::printf("stopped at t = %.3f s; writing what was computed\n", k * model->control_period);

  log.reset();  // flush and close
  const std::string json =
      summary.json(wall, scenario.name, std::string(sim::graspTypeName(model->world.grasp)));
  {
    std::ofstream file(out / "summary.json");
    file << json;
    if (!file.flush()) {  // the log is already written; say so and show the summary instead of losing it
      std::cerr << "coopmanip run: cannot write " << (out / "summary.json").string() << "; the summary:\n"
                << json;
      return 2;
    }
  }

  if (recorder) {
    const std::string error = recorder->finish();
    if (error.empty()) {
      std::printf("video: %s (%ld frames, %.0f fps)\n", options.record.c_str(), recorder->frames(),
                  options.fps);
    } else {
      std::cerr << "coopmanip run: --record: " << error << "\n";
      extras_failed = true;
    }
  }
  if (options.plots) {
    try {
      const auto files = io::writePlots(out.string(), scenario.name, plot_width, plot_height);
      std::printf("plots: %zu images in %s\n", files.size(), out.string().c_str());
    } catch (const io::PlotError& e) {
      std::cerr << "coopmanip run: --plots: " << e.what() << "\n";
      extras_failed = true;
    }
  }

  const io::RunSummary::Figures f = summary.figures();
  std::printf(
      "tracking %.2f mm RMS, %.2f mm max; orientation %.3f deg max; tension %.2f +- %.2f N (asked %.1f); "
      "friction use %.2f max\n",
      1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.orientation_max_deg, f.tension_meas_mean_N,
      f.tension_meas_std_N, f.tension_cmd_N, f.friction_use_max);
  std::printf("%.1f s of sim time in %.2f s (%.1fx real time)\n", f.duration_s, wall,
              wall > 0 ? f.duration_s / wall : 0.0);
  std::printf("results: %s (log.csv, summary.json)\n", out.string().c_str());
  if (!summary.events().empty()) return 3;
  return extras_failed ? 4 : 0;
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Simulate a scenario: the arms grasp the object, carry it along the trajectory and squeeze it");
  cmd->add_option("scenario", options->scenario, "Scenario (YAML); default: scenarios/two_puma_box.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--headless", options->headless, "Run as fast as possible, with a progress bar");
  cmd->add_option("--duration", options->duration,
                  "Sim time to run (s); default: the scenario's sim.duration")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--slowdown", options->slowdown,
                  "Without --headless: run this many times slower than real time")
      ->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--out", options->out, "Output folder; default: results/<scenario>-<timestamp>");
  cmd->add_option("--record", options->record,
                  "Render the run to this MP4 file (H.264; needs EGL and ffmpeg)");
  cmd->add_option("--camera", options->camera,
                  "Camera of the scene for --record: front, top or any camera name");
  cmd->add_option("--video-size", options->video_size, "Video size WIDTHxHEIGHT; default 1280x720");
  cmd->add_option("--fps", options->fps, "Video frames per second of sim time; default 30")
      ->check(CLI::Range(1.0, 240.0));
  cmd->add_flag("--plots", options->plots,
                "Write PNG plots of the run into the output folder (needs gnuplot)");
  cmd->add_option("--plot-size", options->plot_size, "Plot size WIDTHxHEIGHT; default 1280x720");
  cmd->add_option("--set", options->settings,
                  "Override a scenario value by its dotted path (key=value); repeatable")
      ->allow_extra_args(false);
  std::string settings = "Settings for --set (and scenario files):\n";
  for (const io::ScenarioField& f : io::scenarioFields())
    settings.append("  ").append(f.path).append(": ").append(f.expected).append("\n");
  cmd->footer(settings);
  cmd->callback([options, &exit_code] { exit_code = runScenario(*options); });
}

}  // namespace coopmanip::app
