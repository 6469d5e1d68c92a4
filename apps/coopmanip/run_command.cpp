#include "run_command.hpp"


#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "coopmanip/model/robot_model.hpp"
#include "coopmanip/run/run.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "check_command.hpp"
#include "data_dir.hpp"
#include "io/input_error.hpp"
#include "io/live_channel.hpp"
#include "io/live_setting.hpp"
#include "io/plots.hpp"
#include "io/run_record.hpp"
#include "io/scenario.hpp"
#include "plot_command.hpp"
#include "redis/redis_bridge.hpp"
#include "stop_signal.hpp"
#include "video/video_recorder.hpp"
#include "web/scene_description.hpp"
#include "web/web_server.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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
  bool serve = true;  // false: --no-web
  std::string host = "127.0.0.1";
  int port = 8000;
  bool web_asked = false;  // --host or --port given
  std::string token;       // empty: a new one (unless --no-token)
  bool no_token = false;
  std::string redis;        // empty: no Redis
  double redis_rate = 0.0;  // Hz; 0: every control cycle
  std::string redis_prefix = "coopmanip";
};

void progress(double fraction, double t, bool tty) {
  if (!tty) return;
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%  t = %.1f s", filled, "##############################",
               width - filled, "", static_cast<int>(fraction * 100.0), t);
  std::fflush(stderr);
}

}  // namespace

bool loadScenarioAndModel(const char* who, const std::string& file, const std::vector<std::string>& settings,
                          double duration, io::Scenario& scenario, std::unique_ptr<sim::LoopModel>& model) {
  const std::string scenario_file =
      file.empty() ? (fs::path(dataDir()) / "scenarios" / "two_puma_box.yaml").string() : file;
  try {
    scenario = io::loadScenario(scenario_file, settings);
    if (duration > 0.0) scenario.duration = duration;
    model = std::make_unique<sim::LoopModel>(scenario.loop);
  } catch (const io::InputError& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return false;
  } catch (const std::runtime_error& e) {  // SimError, ModelError: the models do not fit together
    std::cerr << who << ": " << scenario_file << ": " << e.what() << "\n";
    return false;
  }
  return true;
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &tm);
  return buffer;
}

namespace {

// Writes the summary; false (after saying so and showing it) when it cannot.
bool finishRecord(io::RunRecord& record) {
  const std::string problem = record.finish();
  if (problem.empty()) return true;
  std::cerr << "coopmanip run: " << problem;
  return false;
}

void printFigures(const io::RunRecord& record, const fs::path& out) {
  const io::RunSummary::Figures f = record.summary().figures();
  const double wall = record.wallSeconds();
  const io::RunSummary::PhaseFigures& w = f.whole;
  if (w.steps == 0)
    std::printf("the run ended before the cooperative phase: no tracking or force figures\n");
  else
    std::printf(
        "whole cooperative phase (from t = %.3f s): tracking %.2f mm max; tension error %.2f N RMS; "
        "friction use %.2f max, over %.2f in %ld cycles; slip %.2f mm\n",
        w.start_s, 1e3 * w.tracking_max_m, w.tension_error_rms_N, w.friction_use_max, f.friction_margin,
        w.friction_over_margin_steps, 1e3 * w.grasp_slip_max_m);
  if (f.window_steps == 0 && w.steps > 0)
    std::printf("the run ended before the window after the cooperative phase's first second: no window figures\n");
  else if (f.window_steps > 0)
    std::printf(
        "after its first second: tracking %.2f mm RMS, %.2f mm max; orientation %.3f deg max; tension %.2f +- "
        "%.2f N (asked %.1f); friction use %.2f max\n",
        1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.orientation_max_deg, f.tension_meas_mean_N,
        f.tension_meas_std_N, f.tension_cmd_N, f.friction_use_max);
  std::printf("%.1f s of sim time in %.2f s (%.1fx real time)\n", f.duration_s, wall,
              wall > 0 ? f.duration_s / wall : 0.0);
  std::printf("results: %s (log.csv, summary.json)\n", out.string().c_str());
  std::fflush(stdout);
}

int runScenario(const RunOptions& options) {
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  if (!loadScenarioAndModel("coopmanip run", options.scenario, options.settings, options.duration, scenario,
                            model))
    return 2;
  if (!checkBeforeRun(scenario, *model)) return 2;
  const io::SignalSchema schema = io::SignalSchema::of(*model);

  const fs::path out =
      options.out.empty() ? fs::path("results") / (scenario.name + "-" + timestamp()) : fs::path(options.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "coopmanip run: --out: cannot create " << out.string() << ": " << ec.message() << "\n";
    return 2;
  }

  // Video and plots are extras: if they cannot be made the run still runs and writes its results (exit 4).
  bool extras_failed = false;
  int plot_width = 0, plot_height = 0;
  if (options.plots && !parseSize(options.plot_size, plot_width, plot_height)) {
    std::cerr << "coopmanip run: --plot-size: expected WIDTHxHEIGHT such as 1280x720, got '"
              << options.plot_size << "'\n";
    return 2;
  }
  video::VideoOptions video;
  if (!options.record.empty()) {
    video.path = options.record;
    video.camera = options.camera;
    video.fps = options.fps;
    if (!parseSize(options.video_size, video.width, video.height)) {
      std::cerr << "coopmanip run: --video-size: expected WIDTHxHEIGHT such as 1280x720, got '"
                << options.video_size << "'\n";
      return 2;
    }
  }

  // The live page: served unless headless (or --no-web); --host/--port serve a headless run too.
  const bool live = options.serve && (!options.headless || options.web_asked);
  std::unique_ptr<io::LiveChannel> channel;
  std::unique_ptr<web::WebServer> server;
  std::string page_url;  // with its token
  if (live) {
    channel = std::make_unique<io::LiveChannel>(schema);
    channel->slowdown = options.slowdown;
    const std::string token = options.no_token ? "" : options.token.empty() ? web::newToken() : options.token;
    try {
      web::ServerOptions so;
      so.host = options.host;
      so.port = options.port;
      so.root = webDir();
      so.token = token;
      server = std::make_unique<web::WebServer>(so, *channel, scenario,
                                                web::sceneDescription(model->world.mj.get()));
    } catch (const web::ServerError& e) {
      std::cerr << "coopmanip run: " << e.what()
                << (e.cannotListen() && options.port != 0
                        ? " (--port 0 picks a free port; --no-web runs without the page)"
                        : "")
                << "\n";
      return 2;
    }
    page_url = "http://" + options.host + ":" + std::to_string(server->port()) + "/" +
               (token.empty() ? "" : "?token=" + token);
    if (!server->loopback())
      std::cerr
          << "coopmanip run: warning: --host " << options.host
          << " is not a loopback address: anyone who can reach this machine and has the token can watch and "
             "command the run (HTTP, not encrypted)\n";
  }

  // Redis: publishing and input keys on the bridge's thread. A server that is not there is a warning.
  std::unique_ptr<io::LiveChannel> redis_channel;
  std::unique_ptr<redis::RedisBridge> bridge;
  long redis_every = 1;
  if (!options.redis.empty()) {
    redis::BridgeOptions bo;
    try {
      bo.address = redis::parseAddress(options.redis);
    } catch (const redis::RedisError& e) {
      std::cerr << "coopmanip run: " << e.what() << "\n";
      return 2;
    }
    bo.prefix = options.redis_prefix;
    if (options.redis_rate > 0)
      redis_every = std::max(1L, std::lround(1.0 / (options.redis_rate * model->control_period)));
    redis_channel = std::make_unique<io::LiveChannel>(schema);
    bridge = std::make_unique<redis::RedisBridge>(bo, *redis_channel, scenario);
    if (bridge->connectedAtStart())
      std::printf("redis: publishing to %s under %s:: (every %ld control cycles)\n",
                  bo.address.text().c_str(), bo.prefix.c_str(), redis_every);
  }

  run::Run run(*model, scenario.setpoint, scenario.duration);
  sim::LoopData& data_ = run.data();
  std::unique_ptr<io::RunRecord> record;
  try {
    record = std::make_unique<io::RunRecord>(out.string(), run, scenario.name);
  } catch (const io::InputError& e) {
    std::cerr << "coopmanip run: --out: " << e.what() << "\n";
    return 2;
  }
  if (channel) channel->setLogPath((out / "log.csv").string());

  std::unique_ptr<video::VideoRecorder> recorder;
  if (!options.record.empty()) {
    try {
      recorder = std::make_unique<video::VideoRecorder>(model->world.mj.get(), video);
    } catch (const video::RenderError& e) {
      std::cerr << "coopmanip run: --record: " << e.what() << "; running without video\n";
      extras_failed = true;
    }
  }
  char overlay[160];

  const long cycles = run.totalCycles();
  const bool tty = isatty(STDERR_FILENO);
  std::printf("coopmanip run: %s, %s grasp, %.1f s of sim time%s\n", scenario.name.c_str(),
              std::string(sim::graspTypeName(model->world.grasp)).c_str(), scenario.duration,
              options.headless ? ", headless" : "");
  if (const auto& mob = record->summary().mobility())
    std::printf("mobility: %d DOF = %d object + %d internal + %d redundant\n", mob->total, mob->object,
                mob->internal, mob->redundant);
  else
    std::printf("mobility: an arm of fewer than 6 joints cannot hold a rigid grasp\n");
  if (server) std::printf("Serving on %s\n", page_url.c_str());
  std::fflush(stdout);

  StopOnSignal stop;

  // Pacing (without --headless): sim time t is due at base_wall + (t - base_sim) * slowdown. Rebased whenever
  // the slowdown changes or the run resumes.
  double slowdown = options.slowdown;
  Clock::time_point base_wall = Clock::now();
  double base_sim = 0.0;
  record->startClock();
  auto next_status = base_wall + std::chrono::seconds(1);
  Clock::time_point rt_wall = base_wall;
  double rt_sim = 0.0;
  const long publish_every = std::max(1L, std::lround(0.01 / model->control_period));  // 100 Hz of sim time
  auto frame = std::make_unique<io::LiveFrame>();
  std::uint32_t segment = 0;
  double video_offset = 0.0;  // sim time of earlier segments, so the video's clock keeps going after a reset
  bool paused = false;
  control::Mode mode = control::Mode::kStabilising;
  int last_percent = -1;
  bool write_failed = false;
  bool latched = false;  // in any segment: exit status 3 even after a reset
  bool told_infeasible = false;  // the optimal internal forces ran out of grip: said once
  // After a pause, a slowdown change or a reset: pacing and the real-time factor start from now.
  const auto rebase = [&] {
    base_wall = Clock::now();
    base_sim = data_.world.mj->time;
    rt_wall = base_wall;
    rt_sim = base_sim;
    next_status = base_wall + std::chrono::seconds(1);
  };

  while (!stop.requested()) {
    // Commands from the page and from Redis input keys, already checked by the server or the bridge, applied
    // here between two cycles.
    io::LiveCommand command;
    while (!stop.requested() &&
           ((channel && channel->poll(command)) || (redis_channel && redis_channel->poll(command)))) {
      switch (command.kind) {
        case io::LiveCommand::Kind::kSet:
          try {
            io::applyLiveSetting(scenario, data_, command.assignment.data(), data_.world.mj->time);
            if (channel) channel->noteApplied(command.assignment.data());
            std::printf("t = %.3f s: set %s\n", data_.world.mj->time, command.assignment.data());
          } catch (const io::InputError& e) {  // checked already; whatever it is, it must not stop the run
            std::fprintf(stderr, "coopmanip run: %s\n", e.what());
          }
          break;
        case io::LiveCommand::Kind::kSlowdown:
          slowdown = command.number;
          if (channel) channel->slowdown = slowdown;
          rebase();
          break;
        case io::LiveCommand::Kind::kPause:
          if (!paused) std::printf("t = %.3f s: paused\n", data_.world.mj->time);
          paused = true;
          break;
        case io::LiveCommand::Kind::kResume:
          if (paused) {
            rebase();
            std::printf("t = %.3f s: resumed\n", data_.world.mj->time);
          }
          paused = false;
          break;
        case io::LiveCommand::Kind::kReset: {
          ++segment;
          const std::string n = std::to_string(segment);
          const double t_reset = run.time();
          video_offset += t_reset;
          run.reset(scenario.setpoint);
          if (const std::string problem = record->finish(); !problem.empty()) {
            std::cerr << "coopmanip run: " << problem;
            write_failed = true;
          }
          try {
            record->startOver(segment, run);
          } catch (const io::InputError& e) {  // the run so far is safe in log.N.csv: stop, do not crash
            std::cerr << "coopmanip run: cannot start a new log after the reset (" << e.what()
                      << "); stopping, the run so far is in log." << n << ".csv\n";
            write_failed = true;
            stop.stop();
            break;
          }
          std::printf("reset at t = %.3f s; the run so far is in log.%s.csv, summary.%s.json\n", t_reset,
                      n.c_str(), n.c_str());
          mode = control::Mode::kStabilising;
          if (channel) {
            channel->setSafety("");
            channel->finished = false;
            channel->segment = segment;
          }
          rebase();
          break;
        }
      }
    }
    if (channel) channel->paused = paused;
    if (paused || record->finished()) {
      if (record->finished() && (!live || options.headless))
        break;  // a headless run that serves ends when done
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }

    const control::SafetyEvent* event = run.step();
    const sim::Sample& s = run.sample();
    record->add(s, event);
    if (recorder && recorder->due(video_offset + s.t)) {
      std::snprintf(overlay, sizeof overlay, "t = %.2f s   %s   tension %.1f N", s.t,
                    std::string(control::modeName(s.mode)).c_str(), s.tension_meas[0]);
      recorder->offer(data_.world.mj.get(), overlay);
    }
    const bool to_redis = redis_channel && run.cycles() % redis_every == 0;
    const bool to_page = channel && run.cycles() % publish_every == 0;
    if (to_redis || to_page) (channel ? *channel : *redis_channel).fill(*model, data_, segment, *frame);
    if (to_redis) redis_channel->publish(*frame);
    if (to_page) channel->publish(*frame);
    if (channel) {
      channel->sim_time.store(s.t, std::memory_order_relaxed);
      channel->mode.store(static_cast<int>(s.mode), std::memory_order_relaxed);
    }
    if (event) {
      latched = true;
      if (tty && options.headless) std::fputc('\n', stderr);
      std::printf("t = %.3f s: safety: %s: %s; latched the safe controller\n", event->t,
                  std::string(control::safetyKindName(event->kind)).c_str(), event->message.c_str());
      std::fflush(stdout);
      if (channel)
        channel->setSafety(std::string(control::safetyKindName(event->kind)) + ": " + event->message);
    }
    if (!s.internal_feasible && !told_infeasible) {
      told_infeasible = true;
      if (tty && options.headless) std::fputc('\n', stderr);
      std::printf("t = %.3f s: internal forces: a grasp needs more grip than its gripper has; it gets all it has\n",
                  s.t);
      std::fflush(stdout);
    }
    if (s.mode != mode) {
      mode = s.mode;
      if (tty && options.headless) std::fputc('\n', stderr);
      std::printf("t = %.3f s: mode %s\n", s.t, std::string(control::modeName(mode)).c_str());
      std::fflush(stdout);
    }
    if (options.headless) {
      const int percent = static_cast<int>(100 * run.cycles() / cycles);
      if (percent != last_percent) {
        last_percent = percent;
        progress(static_cast<double>(run.cycles()) / cycles, s.t, tty);
      }
    } else {
      const double t_next = data_.world.mj->time;
      std::this_thread::sleep_until(base_wall +
                                    std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>((t_next - base_sim) * slowdown)));
    }
    if (const auto now = Clock::now(); now >= next_status) {
      next_status = now + std::chrono::seconds(1);
      const double rt =
          (data_.world.mj->time - rt_sim) / std::chrono::duration<double>(now - rt_wall).count();
      rt_wall = now;
      rt_sim = data_.world.mj->time;
      if (channel) channel->realtime_factor = rt;
      if (!options.headless) {
        std::printf(
            "t = %6.2f s  %-11s  object (%.3f, %.3f, %.3f) m  error %.1f mm  tension %.2f N  %.2fx real "
            "time\n",
            s.t, std::string(control::modeName(s.mode)).c_str(), s.object.p_WC.x(), s.object.p_WC.y(),
            s.object.p_WC.z(), 1e3 * (s.desired.p - s.object.p_WC).norm(), s.tension_meas[0], rt);
        std::fflush(stdout);
      }
    }
    if (run.done()) {
      if (tty && options.headless) std::fputc('\n', stderr);
      if (!finishRecord(*record)) write_failed = true;
      if (live && !options.headless) {
        channel->finished = true;
        printFigures(*record, out);
        std::printf("finished; the page stays up (Reset runs again), Ctrl-C quits\n");
        std::fflush(stdout);
      }
    }
  }
  if (tty && options.headless && !record->finished()) std::fputc('\n', stderr);
  const bool interrupted = !record->finished();
  if (interrupted) std::printf("stopped at t = %.3f s; writing what was computed\n", data_.world.mj->time);
  if (server) server->stop();  // the pages see the run end
  if (bridge) bridge->stop();  // the last state published
  if (!finishRecord(*record)) write_failed = true;
  if (write_failed) return 2;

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
  if (!live || options.headless || interrupted) printFigures(*record, out);
  if (latched) return 3;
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
  auto* host = cmd->add_option("--host", options->host,
                               "Without --headless: address the live page is served on; default 127.0.0.1 "
                               "(anything else is reachable from other machines: a warning says so)");
  auto* port = cmd->add_option("--port", options->port, "Port of the live page; default 8000, 0: a free one")
                   ->check(CLI::Range(0, 65535));
  auto* token =
      cmd->add_option("--token", options->token,
                      "Access token of the live page (16-128 letters, digits, - . _ ~); default: a new "
                      "random one, printed in the page's address");
  cmd->add_flag(
         "--no-token", options->no_token,
         "Serve the page without a token (loopback --host only): any program on this machine may command "
         "the run")
      ->excludes(token);
  cmd->add_flag(
      "--no-web", [options](std::int64_t) { options->serve = false; },
      "Without --headless: run in real time without serving the page");
  cmd->add_option("--redis", options->redis,
                  "Publish the run to Redis and take setpoints from its input keys: HOST:PORT or "
                  "redis://[:password@]host:port/db");
  cmd->add_option("--redis-rate", options->redis_rate,
                  "Publish at this rate (Hz); default: every control cycle")
      ->check(CLI::Range(0.1, 100000.0));
  cmd->add_option("--redis-prefix", options->redis_prefix,
                  "Key prefix; default coopmanip (coopmanip::object::position)");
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
  cmd->callback([options, host, port, &exit_code] {
    options->web_asked = host->count() > 0 || port->count() > 0;
    exit_code = runScenario(*options);
  });
}

}  // namespace coopmanip::app
