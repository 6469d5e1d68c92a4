// coopmanip sim and coopmanip control: the simulation and the controller as two processes joined by Redis.

#include "remote_commands.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include "coopmanip/run/session.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/input_error.hpp"
#include "io/run_record.hpp"
#include "redis/kept_connection.hpp"
#include "redis/remote_controller.hpp"
#include "redis/remote_link.hpp"
#include "redis/remote_torques.hpp"
#include "run_command.hpp"
#include "stop_signal.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;

struct RemoteOptions {
  std::string scenario;
  std::string redis;
  std::string prefix = "coopmanip";
  double duration = -1.0;
  double slowdown = 1.0;
  std::vector<std::string> settings;
  std::string out;
  std::string log_format;  // sim: --log-format
  double watchdog = 0.02;  // s: sim time (sim) or wall time (control)
  bool lockstep = false;   // sim: every cycle waits for its own answer
};

// Connects or says why not (these commands need the server: exit 2).
bool connectOrSay(const char* who, const std::string& text, std::unique_ptr<redis::Client>& client) {
  try {
    client = std::make_unique<redis::Client>(redis::parseAddress(text));
  } catch (const redis::RedisError& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return false;
  }
  if (client->connect()) return true;
  std::cerr << who << ": cannot reach Redis at " << client->address().text() << " (" << client->error()
            << "); " << who << " needs it: start redis-server or check --redis\n";
  return false;
}

// Lines to the terminal for `who`: what happened to stdout, warnings to stderr.
std::function<void(const std::string&)> teller(const char* who) {
  return [who](const std::string& text) {
    std::printf("%s: %s\n", who, text.c_str());
    std::fflush(stdout);
  };
}
std::function<void(const std::string&)> warner(const char* who) {
  return [who](const std::string& text) { std::fprintf(stderr, "%s: warning: %s\n", who, text.c_str()); };
}

// The simulator's warnings, said as they come (the safety monitor sees them only in the loop's own cycle).
struct SimulatorWarnings : run::Observer {
  const char* who;
  explicit SimulatorWarnings(const char* w) : who(w) {}
  void stepped(run::Session& session, const control::SafetyEvent*) override {
    sim::LoopData& data = session.current().data();
    if (data.pending_warning.empty()) return;
    std::fprintf(stderr, "%s: warning: t = %.3f s: MuJoCo: %s\n", who, data.measurement.t,
                 std::string(data.pending_warning).c_str());
    data.pending_warning = {};
  }
};

void printSimFigures(const io::RunRecord& record, const redis::RemoteTorques& torques, long cycles,
                     const fs::path& out) {
  const io::RunSummary::Figures f = record.summary().figures();
  if (f.window_steps > 0)
    std::printf("after the cooperative phase's first second: tracking %.2f mm RMS, %.2f mm max; tension %.2f +- "
                "%.2f N (asked %.1f)\n",
                1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.tension_meas_mean_N, f.tension_meas_std_N,
                f.tension_cmd_N);
  else
    std::printf("the run ended before the window after the cooperative phase's first second: no window figures\n");
  std::printf(
      "%.1f s in %.2f s\n"
      "%ld cycles, %llu on an older command than their own (or none), %llu commands rejected\n"
      "results: %s (%s, summary.json)\n",
      f.duration_s, record.wallSeconds(), cycles, static_cast<unsigned long long>(torques.late()),
      static_cast<unsigned long long>(torques.rejected()), out.string().c_str(),
      std::filesystem::path(record.logPath()).filename().string().c_str());
}

int simulate(const RemoteOptions& o) {
  const char* who = "coopmanip sim";
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  std::unique_ptr<redis::Client> client;
  if (!loadScenarioAndModel(who, o.scenario, withLogFormat(o.settings, o.log_format), o.duration, scenario, model) ||
      !connectOrSay(who, o.redis, client))
    return 2;
  const fs::path out =
      o.out.empty() ? fs::path("results") / (scenario.name + "-sim-" + timestamp()) : fs::path(o.out);
  if (std::error_code ec; !fs::create_directories(out, ec) && ec) {
    std::cerr << who << ": --out: cannot create " << out.string() << ": " << ec.message() << "\n";
    return 2;
  }
  run::Session session(*model, scenario.setpoint, scenario.duration, {o.slowdown, false});
  std::unique_ptr<io::RunRecord> record;
  try {
    record = std::make_unique<io::RunRecord>(out.string(), session.current(), scenario.name, scenario.log,
                                             io::logContext(scenario));
  } catch (const io::InputError& e) {
    std::cerr << who << ": " << (e.field().empty() ? "--out: " : "") << e.what() << "\n";
    return 2;
  }
  redis::RemoteLink keys(o.prefix, record->schema());
  redis::KeptConnection connection(*client);
  connection.tell = teller(who);
  connection.warn = warner(who);
  redis::RemoteTorques torques(connection, keys, scenario, *model, o.watchdog, o.lockstep);
  torques.tell = [](const std::string& text) {
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };
  torques.warn = warner(who);
  SimulatorWarnings warnings(who);
  session.takeTorquesFrom(torques);
  session.observe(*record);
  session.observe(warnings);
  const std::pair<std::string, std::string> running[] = {{keys.keys().sim_running, "1"}};
  client->set(running);
  std::printf(
      "%s: %s, %s grasp, %.1f s of sim time in real time; sensors to and torques from %s under %s::\n", who,
      scenario.name.c_str(), std::string(sim::graspTypeName(model->world.grasp)).c_str(), scenario.duration,
      client->address().text().c_str(), o.prefix.c_str());
  std::fflush(stdout);

  StopOnSignal stop;
  session.run([&stop] { return stop.requested(); });
  const std::pair<std::string, std::string> done[] = {{keys.keys().sim_running, "0"}};
  if (connection.up()) client->set(done);
  if (!session.done()) std::printf("stopped at t = %.3f s; writing what was computed\n", session.current().time());
  if (!record->problems().empty()) {  // show the summary, not lose it
    std::cerr << who << ": " << record->problems().front();
    return 2;
  }
  printSimFigures(*record, torques, session.current().cycles(), out);
  return 0;
}

int controlRemote(const RemoteOptions& o) {
  const char* who = "coopmanip control";
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;  // the controller's arm models (and the scene, for the arms' base poses)
  std::unique_ptr<redis::Client> client;
  if (!loadScenarioAndModel(who, o.scenario, o.settings, -1.0, scenario, model) ||
      !connectOrSay(who, o.redis, client))
    return 2;
  redis::RemoteLink keys(o.prefix, io::SignalSchema::of(*model));
  redis::KeptConnection connection(*client);
  connection.tell = teller(who);
  connection.warn = warner(who);
  redis::RemoteController controller(connection, keys, scenario, *model, o.watchdog);
  controller.tell = teller(who);
  controller.warn = warner(who);
  std::printf("%s: %s; reading sensors from %s under %s::, answering with torques\n", who, scenario.name.c_str(),
              client->address().text().c_str(), o.prefix.c_str());
  std::fflush(stdout);
  StopOnSignal stop;
  while (!stop.requested())
    if (!controller.poll()) {
      std::printf("%s: the simulation has finished\n", who);
      break;
    }
  std::printf("%s: %llu commands sent, %llu sensor messages rejected\n", who,
              static_cast<unsigned long long>(controller.commanded()),
              static_cast<unsigned long long>(controller.rejected()));
  return controller.events() ? 3 : 0;
}

void addCommon(CLI::App* cmd, RemoteOptions& o) {
  cmd->add_option("scenario", o.scenario, "Scenario (YAML); default: scenarios/two_puma_box.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--redis", o.redis, "Redis server: HOST:PORT or redis://[:password@]host:port/db")
      ->required();
  cmd->add_option("--redis-prefix", o.prefix, "Key prefix; default coopmanip");
  cmd->add_option("--set", o.settings, "Override a scenario value by its dotted path (key=value); repeatable")
      ->allow_extra_args(false);
}

}  // namespace

void addRemoteCommands(CLI::App& app, int& exit_code) {
  auto sim_options = std::make_shared<RemoteOptions>();
  CLI::App* sim = app.add_subcommand(
      "sim", "Only the simulation, in real time: sensor keys to Redis, torques from its command keys");
  addCommon(sim, *sim_options);
  sim->add_option("--duration", sim_options->duration, "Sim time to run (s); default: the scenario's")
      ->check(CLI::PositiveNumber);
  sim->add_option("--slowdown", sim_options->slowdown, "Run this many times slower than real time")
      ->check(CLI::Range(0.01, 1000.0));
  sim->add_option("--out", sim_options->out, "Output folder; default: results/<scenario>-sim-<timestamp>");
  addLogFormatOption(sim, sim_options->log_format);
  sim->add_option(
         "--watchdog", sim_options->watchdog,
         "Hold the arms with the safe controller when the newest torque command is older than this (s "
         "of sim time); default 0.02")
      ->check(CLI::Range(0.001, 10.0));
  sim->add_flag("--lockstep", sim_options->lockstep,
                "Every cycle waits for the controller's answer to its own sensors (up to 1 s), however busy the "
                "machine: the run is the single process's, paced to real time only as far as both keep up");
  sim->callback([sim_options, &exit_code] { exit_code = simulate(*sim_options); });

  auto control_options = std::make_shared<RemoteOptions>();
  CLI::App* ctl = app.add_subcommand(
      "control", "Only the controller, against Redis keys as against real robots: sensors in, torques out");
  addCommon(ctl, *control_options);
  ctl->add_option("--stale", control_options->watchdog,
                  "Stop commanding when the sensor data has not moved for this long (s); default 0.02")
      ->check(CLI::Range(0.001, 10.0));
  ctl->callback([control_options, &exit_code] { exit_code = controlRemote(*control_options); });
}

}  // namespace coopmanip::app
