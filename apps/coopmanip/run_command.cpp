#include "run_command.hpp"


#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/model/robot_model.hpp"
#include "coopmanip/run/session.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "check_command.hpp"
#include "data_dir.hpp"
#include "io/input_error.hpp"
#include "io/live_channel.hpp"
#include "io/live_link.hpp"
#include "io/plots.hpp"
#include "io/run_record.hpp"
#include "io/scenario.hpp"
#include "plot_command.hpp"
#include "run_report.hpp"
#include "redis/redis_bridge.hpp"
#include "stop_signal.hpp"
#include "video/video_recorder.hpp"
#include "web/scene_description.hpp"
#include "web/web_server.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string scenario;
  bool headless = false;
  double duration = -1.0;
  double slowdown = 1.0;
  std::string out;
  std::vector<std::string> settings;
  std::string log_format;  // --log-format: run.log_format's value, after the --set ones
  std::string record;  // .mp4, empty: no video
  std::string camera = "three_quarter";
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


}  // namespace

void addLogFormatOption(CLI::App* cmd, std::string& format) {
  cmd->add_option("--log-format", format, "The log's format: csv (log.csv) or hdf5 (log.h5); default: run.log_format")
      ->check(CLI::IsMember({"csv", "hdf5"}));
}

std::vector<std::string> withLogFormat(std::vector<std::string> settings, const std::string& format) {
  if (!format.empty()) settings.push_back("run.log_format=" + format);
  return settings;
}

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

// The live page: its channel, its server and the channel's link to the session.
struct Page {
  std::unique_ptr<io::LiveChannel> channel;
  std::unique_ptr<web::WebServer> server;
  std::unique_ptr<io::LiveLink> link;
  std::string url;  // with its token
};

// Redis: publishing and input keys on the bridge's thread.
struct RedisFront {
  std::unique_ptr<io::LiveChannel> channel;
  std::unique_ptr<redis::RedisBridge> bridge;
  std::unique_ptr<io::LiveLink> link;
};

void tellLine(const std::string& text) {
  std::printf("%s\n", text.c_str());
  std::fflush(stdout);
}
void warnLine(const std::string& text) { std::fprintf(stderr, "coopmanip run: %s\n", text.c_str()); }

// Serves the page unless headless (or --no-web); --host/--port serve a headless run too. False after saying
// why it cannot listen.
bool openPage(const RunOptions& options, io::Scenario& scenario, const sim::LoopModel& model, Page& page) {
  if (!options.serve || (options.headless && !options.web_asked)) return true;
  try {
    page.channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(model), model.world.mj->nbody);
  } catch (const std::invalid_argument& e) {
    std::cerr << "coopmanip run: the live page: " << e.what() << " (--no-web runs without it)\n";
    return false;
  }
  page.channel->slowdown = options.slowdown;
  const std::string token = options.no_token ? "" : options.token.empty() ? web::newToken() : options.token;
  try {
    web::ServerOptions so;
    so.host = options.host;
    so.port = options.port;
    so.root = webDir();
    so.token = token;
    page.server = std::make_unique<web::WebServer>(so, *page.channel, scenario,
                                                   web::sceneDescription(model));
  } catch (const web::ServerError& e) {
    std::cerr << "coopmanip run: " << e.what()
              << (e.cannotListen() && options.port != 0
                      ? " (--port 0 picks a free port; --no-web runs without the page)"
                      : "")
              << "\n";
    return false;
  }
  page.url = "http://" + options.host + ":" + std::to_string(page.server->port()) + "/" +
             (token.empty() ? "" : "?token=" + token);
  if (!page.server->loopback())
    std::cerr << "coopmanip run: warning: --host " << options.host
              << " is not a loopback address: anyone who can reach this machine and has the token can watch and "
                 "command the run (HTTP, not encrypted)\n";
  const long every = std::max(1L, std::lround(0.01 / model.control_period));  // 100 Hz of sim time
  page.link = std::make_unique<io::LiveLink>(*page.channel, scenario, every);
  page.link->tell = tellLine;
  page.link->warn = warnLine;
  return true;
}

// Connects the bridge when --redis is given (a server that is not there is a warning). False after saying
// what is wrong with the address.
bool openRedis(const RunOptions& options, io::Scenario& scenario, const sim::LoopModel& model, Page& page,
               RedisFront& redis) {
  if (options.redis.empty()) return true;
  redis::BridgeOptions bo;
  try {
    bo.address = redis::parseAddress(options.redis);
  } catch (const redis::RedisError& e) {
    std::cerr << "coopmanip run: " << e.what() << "\n";
    return false;
  }
  bo.prefix = options.redis_prefix;
  long every = 1;
  if (options.redis_rate > 0) every = std::max(1L, std::lround(1.0 / (options.redis_rate * model.control_period)));
  try {
    redis.channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(model), model.world.mj->nbody);
  } catch (const std::invalid_argument& e) {
    std::cerr << "coopmanip run: --redis: " << e.what() << "\n";
    return false;
  }
  redis.bridge = std::make_unique<redis::RedisBridge>(bo, *redis.channel, scenario);
  redis.link = std::make_unique<io::LiveLink>(*redis.channel, scenario, every);
  redis.link->tell = tellLine;
  redis.link->warn = warnLine;
  redis.link->shows_settings = page.channel.get();  // the page shows what Redis set
  if (redis.bridge->connectedAtStart())
    std::printf("redis: publishing to %s under %s:: (every %ld control cycles)\n", bo.address.text().c_str(),
                bo.prefix.c_str(), every);
  return true;
}

// The recorder, or none (after saying why: the run goes on without video).
std::unique_ptr<video::VideoRecorder> openVideo(const RunOptions& options, const video::VideoOptions& video,
                                                const sim::LoopModel& model) {
  if (options.record.empty()) return nullptr;
  try {
    return std::make_unique<video::VideoRecorder>(model.world.mj.get(), video);
  } catch (const video::RenderError& e) {
    std::cerr << "coopmanip run: --record: " << e.what() << "; running without video\n";
    return nullptr;
  }
}

// --plot-size and --video-size; false after saying which is not WIDTHxHEIGHT.
bool parseSizes(const RunOptions& options, int& plot_width, int& plot_height, video::VideoOptions& video) {
  if (options.plots && !parseSize(options.plot_size, plot_width, plot_height)) {
    std::cerr << "coopmanip run: --plot-size: expected WIDTHxHEIGHT such as 1280x720, got '" << options.plot_size
              << "'\n";
    return false;
  }
  video.path = options.record;
  video.camera = options.camera;
  video.fps = options.fps;
  if (!options.record.empty() && !parseSize(options.video_size, video.width, video.height)) {
    std::cerr << "coopmanip run: --video-size: expected WIDTHxHEIGHT such as 1280x720, got '"
              << options.video_size << "'\n";
    return false;
  }
  return true;
}

void printStart(const RunOptions& options, const io::Scenario& scenario, const sim::LoopModel& model,
                const io::RunRecord& record, const Page& page) {
  std::printf("coopmanip run: %s, %s grasp, %.1f s of sim time%s\n", scenario.name.c_str(),
              std::string(sim::graspTypeName(model.world.grasp)).c_str(), scenario.duration,
              options.headless ? ", headless" : "");
  if (const auto& mob = record.summary().mobility())
    std::printf("mobility: %d DOF = %d object + %d internal + %d redundant\n", mob->total, mob->object,
                mob->internal, mob->redundant);
  else
    std::printf("mobility: an arm of fewer than 6 joints cannot hold a rigid grasp\n");
  if (page.server) std::printf("Serving on %s\n", page.url.c_str());
  std::fflush(stdout);
}

// The extras after the run: the video closed, the plots drawn. False when one could not be made.
bool finishExtras(const RunOptions& options, video::VideoRecorder* recorder, const fs::path& out,
                  const std::string& name, int plot_width, int plot_height) {
  bool made = true;
  if (recorder) {
    if (const std::string error = recorder->finish(); error.empty()) {
      std::printf("video: %s (%ld frames, %.0f fps)\n", options.record.c_str(), recorder->frames(), options.fps);
    } else {
      std::cerr << "coopmanip run: --record: " << error << "\n";
      made = false;
    }
  }
  if (options.plots) {
    try {
      const auto files = io::writePlots(out.string(), name, plot_width, plot_height);
      std::printf("plots: %zu images in %s\n", files.size(), out.string().c_str());
    } catch (const io::PlotError& e) {
      std::cerr << "coopmanip run: --plots: " << e.what() << "\n";
      made = false;
    }
  }
  return made;
}

// The output folder (--out or results/<scenario>-<timestamp>), made; empty after saying why it cannot be.
fs::path makeOutputFolder(const std::string& asked, const std::string& name) {
  const fs::path out = asked.empty() ? fs::path("results") / (name + "-" + timestamp()) : fs::path(asked);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!ec) return out;
  std::cerr << "coopmanip run: --out: cannot create " << out.string() << ": " << ec.message() << "\n";
  return {};
}

std::unique_ptr<io::RunRecord> openRecord(const fs::path& out, const run::Session& session,
                                          const io::Scenario& scenario) {
  try {
    auto record = std::make_unique<io::RunRecord>(out.string(), session.current(), scenario.name, scenario.log,
                                                  io::logContext(scenario));
    record->on_problem = [](const std::string& problem) { std::cerr << "coopmanip run: " << problem; };
    return record;
  } catch (const io::InputError& e) {  // a log setting that does not fit the cell, or a file not made
    std::cerr << "coopmanip run: " << (e.field().empty() ? "--out: " : "") << e.what() << "\n";
    return nullptr;
  }
}

int runScenario(const RunOptions& options) {
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  if (!loadScenarioAndModel("coopmanip run", options.scenario, withLogFormat(options.settings, options.log_format),
                            options.duration, scenario, model) ||
      !checkBeforeRun(scenario, *model))
    return 2;
  const fs::path out = makeOutputFolder(options.out, scenario.name);
  int plot_width = 0, plot_height = 0;
  video::VideoOptions video;
  Page page;
  RedisFront redis;
  if (out.empty() || !parseSizes(options, plot_width, plot_height, video) ||
      !openPage(options, scenario, *model, page) || !openRedis(options, scenario, *model, page, redis))
    return 2;

  const bool staying = page.link && !options.headless;  // the page stays up after the run
  run::Session session(*model, scenario.setpoint, scenario.duration,
                       {options.headless ? 0.0 : options.slowdown, staying});
  const std::unique_ptr<io::RunRecord> record = openRecord(out, session, scenario);
  if (!record) return 2;
  if (page.channel) page.channel->setLogPath(record->logPath());
  const std::unique_ptr<video::VideoRecorder> recorder = openVideo(options, video, *model);
  std::optional<video::SessionVideo> filming;
  RunReport report(*record, out, options.headless, staying);
  session.observe(*record);  // first: the others read a finished record
  for (io::LiveLink* link : {page.link.get(), redis.link.get()})
    if (link) {
      session.observe(*link);
      session.takeCommandsFrom(*link);
    }
  if (recorder) session.observe(filming.emplace(*recorder));
  session.observe(report);
  printStart(options, scenario, *model, *record, page);

  StopOnSignal stop;
  session.run([&stop] { return stop.requested(); });
  const bool interrupted = !session.done();
  if (interrupted) std::printf("stopped at t = %.3f s; writing what was computed\n", session.current().time());
  if (page.server) page.server->stop();   // the pages see the run end
  if (redis.bridge) redis.bridge->stop();  // the last state published
  if (!record->problems().empty()) return 2;
  const bool extras = finishExtras(options, recorder.get(), out, scenario.name, plot_width, plot_height) &&
                      (options.record.empty() || recorder);
  if (!staying || interrupted) printFigures(*record, out);
  if (report.latched()) return 3;
  return extras ? 0 : 4;
}

}  // namespace

namespace {

// --out, --record, --camera, --video-size, --fps, --plots, --plot-size.
void addOutputOptions(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--out", o.out, "Output folder; default: results/<scenario>-<timestamp>");
  cmd->add_option("--record", o.record, "Render the run to this MP4 file (H.264; needs EGL and ffmpeg)");
  cmd->add_option("--camera", o.camera,
                  "Camera for --record: three_quarter (default), front or top, framed on the cell; or any camera of "
                  "the arms' model files");
  cmd->add_option("--video-size", o.video_size, "Video size WIDTHxHEIGHT; default 1280x720");
  cmd->add_option("--fps", o.fps, "Video frames per second of sim time; default 30")->check(CLI::Range(1.0, 240.0));
  cmd->add_flag("--plots", o.plots, "Write PNG plots of the run into the output folder (needs gnuplot)");
  cmd->add_option("--plot-size", o.plot_size, "Plot size WIDTHxHEIGHT; default 1280x720");
}

// --redis, --redis-rate, --redis-prefix.
void addRedisOptions(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--redis", o.redis,
                  "Publish the run to Redis and take setpoints from its input keys: HOST:PORT or "
                  "redis://[:password@]host:port/db");
  cmd->add_option("--redis-rate", o.redis_rate, "Publish at this rate (Hz); default: every control cycle")
      ->check(CLI::Range(0.1, 100000.0));
  cmd->add_option("--redis-prefix", o.redis_prefix, "Key prefix; default coopmanip (coopmanip::object::position)");
}

// --host, --port, --token, --no-token, --no-web; returns whether --host or --port was given.
std::function<bool()> addPageOptions(CLI::App* cmd, const std::shared_ptr<RunOptions>& options) {
  auto* host = cmd->add_option("--host", options->host,
                               "Without --headless: address the live page is served on; default 127.0.0.1 "
                               "(anything else is reachable from other machines: a warning says so)");
  auto* port = cmd->add_option("--port", options->port, "Port of the live page; default 8000, 0: a free one")
                   ->check(CLI::Range(0, 65535));
  auto* token = cmd->add_option("--token", options->token,
                                "Access token of the live page (16-128 letters, digits, - . _ ~); default: a new "
                                "random one, printed in the page's address");
  cmd->add_flag("--no-token", options->no_token,
                "Serve the page without a token (loopback --host only): any program on this machine may command "
                "the run")
      ->excludes(token);
  cmd->add_flag(
      "--no-web", [options](std::int64_t) { options->serve = false; },
      "Without --headless: run in real time without serving the page");
  return [host, port] { return host->count() > 0 || port->count() > 0; };
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Simulate a scenario: the arms grasp the object, carry it along the trajectory and squeeze it");
  cmd->add_option("scenario", options->scenario, "Scenario (YAML); default: scenarios/two_puma_box.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--headless", options->headless, "Run as fast as possible, with a progress bar");
  cmd->add_option("--duration", options->duration, "Sim time to run (s); default: the scenario's sim.duration")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--slowdown", options->slowdown, "Without --headless: run this many times slower than real time")
      ->check(CLI::Range(0.01, 1000.0));
  const std::function<bool()> web_asked = addPageOptions(cmd, options);
  addRedisOptions(cmd, *options);
  addOutputOptions(cmd, *options);
  cmd->add_option("--set", options->settings, "Override a scenario value by its dotted path (key=value); repeatable")
      ->allow_extra_args(false);
  addLogFormatOption(cmd, options->log_format);
  std::string settings = "Settings for --set (and scenario files):\n";
  for (const io::ScenarioField& f : io::scenarioFields())
    settings.append("  ").append(f.path).append(": ").append(f.expected).append("\n");
  cmd->footer(settings);
  cmd->callback([options, web_asked, &exit_code] {
    options->web_asked = web_asked();
    exit_code = runScenario(*options);
  });
}

}  // namespace coopmanip::app
