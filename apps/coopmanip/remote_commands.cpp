// coopmanip sim and coopmanip control: the simulation and the controller as two processes joined by Redis.

#include "remote_commands.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "coopmanip/run/run.hpp"
#include "coopmanip/sim/closed_loop.hpp"
#include "io/input_error.hpp"
#include "io/run_record.hpp"
#include "redis/remote_link.hpp"
#include "run_command.hpp"
#include "stop_signal.hpp"

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RemoteOptions {
  std::string scenario;
  std::string redis;
  std::string prefix = "coopmanip";
  double duration = -1.0;
  double slowdown = 1.0;
  std::vector<std::string> settings;
  std::string out;
  double watchdog = 0.02;  // s: sim time (sim) or wall time (control)
};

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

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

// Keeps a connection: warns once when it is lost, reconnects with backoff, says when it is back.
struct Link {
  const char* who;
  redis::Client& client;
  redis::Backoff backoff;
  bool lost_said = false;
  bool up() {
    if (client.connected()) return true;
    if (!backoff.due()) return false;
    if (!client.connect()) {
      backoff.failed();
      return false;
    }
    backoff.reset();
    std::printf("%s: redis: connected to %s again\n", who, client.address().text().c_str());
    std::fflush(stdout);
    lost_said = false;
    return true;
  }
  void lost() {
    if (!lost_said)
      std::fprintf(stderr, "%s: warning: lost the connection to Redis at %s (%s); going on, reconnecting\n",
                   who, client.address().text().c_str(), client.error().c_str());
    lost_said = true;
    client.disconnect();
    backoff.failed();
  }
};

int simulate(const RemoteOptions& o) {
  const char* who = "coopmanip sim";
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  if (!loadScenarioAndModel(who, o.scenario, o.settings, o.duration, scenario, model)) return 2;
  std::unique_ptr<redis::Client> client;
  if (!connectOrSay(who, o.redis, client)) return 2;
  const fs::path out =
      o.out.empty() ? fs::path("results") / (scenario.name + "-sim-" + timestamp()) : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  run::Run run(*model, scenario.setpoint, scenario.duration);
  sim::LoopData& data = run.data();
  std::unique_ptr<io::RunRecord> record;
  try {
    record = std::make_unique<io::RunRecord>(out.string(), run, scenario.name);
  } catch (const io::InputError& e) {
    std::cerr << who << ": --out: " << e.what() << "\n";
    return 2;
  }
  redis::RemoteLink remote(o.prefix, record->schema());
  Link link{who, *client, {}};
  const std::pair<std::string, std::string> running[] = {{remote.keys().sim_running, "1"}};
  client->set(running);

  control::ControllerData<sim::kN> hold(model->controller);  // the safe controller, while commands are stale
  control::ControlOutput<sim::kN> held;
  redis::SensorMessage sensors;
  std::optional<redis::CommandMessage> command;
  std::vector<std::optional<std::string>> values;
  bool holding = false;
  std::uint64_t rejected = 0, late = 0;
  std::string last_rejected;

  std::printf(
      "%s: %s, %s grasp, %.1f s of sim time in real time; sensors to and torques from %s under %s::\n", who,
      scenario.name.c_str(), std::string(sim::graspTypeName(model->world.grasp)).c_str(), scenario.duration,
      client->address().text().c_str(), o.prefix.c_str());
  std::fflush(stdout);
  StopOnSignal stop;
  const auto start = Clock::now();
  record->startClock();
  while (!run.done() && !stop.requested()) {
    run.sense();
    const control::Measurement<sim::kN>& in = data.measurement;
    sensors.t = in.t;
    sensors.measurement = in;
    for (std::size_t i = 0; i < model->world.arms.size(); ++i) sensors.wrenches[i] = data.sample.grasp[i];
    if (link.up() && !client->set(remote.sensorPairs(sensors))) link.lost();

    // The controller's answer to this message: until this cycle's time is up, and while the controller is
    // answering, up to 3 ms more (a busy machine; the absolute pacing below catches up). Then the newest
    // answer.
    const auto deadline = start + seconds((in.t + 0.8 * model->control_period) * o.slowdown) +
                          (holding ? Clock::duration::zero() : seconds(0.003));
    while (client->connected()) {
      if (!client->get(remote.commandKeys(), values)) {
        link.lost();
        break;
      }
      try {
        if (auto c = remote.parseCommand(values); c && (!command || c->t > command->t)) command = c;
      } catch (const redis::RedisError& e) {
        if (e.what() != last_rejected) {  // one line per distinct problem, not one per cycle
          ++rejected;
          last_rejected = e.what();
          std::fprintf(stderr, "%s: warning: rejected a torque command: %s; not applied\n", who, e.what());
        }
        break;
      }
      if ((command && command->t >= in.t) || Clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }

    if (!command || command->t < in.t) ++late;  // this cycle runs on an older answer (or none)
    const bool fresh = command && in.t - command->t <= o.watchdog + 1e-9;
    control::ControlOutput<sim::kN>& out = data.output;
    if (fresh) {
      if (holding) std::printf("t = %.3f s: watchdog: fresh torque commands again; applying them\n", in.t);
      holding = false;
      out.torques = command->torques;
      out.mode = command->mode;
      out.desired = control::sample(scenario.setpoint.trajectory, 0.0);
      out.desired.p = command->desired;
      data.setpoint.internal_tensions = command->tensions;
      data.setpoint.internal_moments = command->moments;
    } else {
      if (!holding) {
        if (command)
          std::printf(
              "t = %.3f s: watchdog: the last torque command answers t = %.3f s (%.1f ms old, limit %.1f "
              "ms); holding the arms with the safe controller\n",
              in.t, command->t, 1e3 * (in.t - command->t), 1e3 * o.watchdog);
        else
          std::printf(
              "t = %.3f s: watchdog: no torque command yet; holding the arms with the safe controller\n",
              in.t);
        std::fflush(stdout);
      }
      holding = true;
      if (hold.mode == control::Mode::kSafe)
        control::step(model->controller, hold, in, data.setpoint, held);
      else
        control::latchSafe(model->controller, hold, in, held);
      out.torques = held.torques;
      out.mode = control::Mode::kSafe;
      out.desired = control::sample(scenario.setpoint.trajectory, 0.0);
      if (command) out.desired.p = command->desired;
    }
    run.actuate();
    if (!data.pending_warning.empty()) {
      std::fprintf(stderr, "%s: warning: t = %.3f s: MuJoCo: %s\n", who, in.t,
                   std::string(data.pending_warning).c_str());
      data.pending_warning = {};
    }
    record->add(data.sample);
    std::this_thread::sleep_until(start + seconds(data.world.mj->time * o.slowdown));
  }
  const std::pair<std::string, std::string> done[] = {{remote.keys().sim_running, "0"}};
  if (link.up()) client->set(done);
  const double wall = record->wallSeconds();
  if (stop.requested()) std::printf("stopped at t = %.3f s; writing what was computed\n", run.time());
  if (const std::string problem = record->finish(); !problem.empty()) {  // show the summary, not lose it
    std::cerr << who << ": " << problem;
    return 2;
  }
  const long k = run.cycles();
  const io::RunSummary::Figures f = record->summary().figures();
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
      "results: %s (log.csv, summary.json)\n",
      f.duration_s, wall, k, static_cast<unsigned long long>(late), static_cast<unsigned long long>(rejected),
      out.string().c_str());
  return 0;
}

int controlRemote(const RemoteOptions& o) {
  const char* who = "coopmanip control";
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel>
      model;  // the controller's arm models (and the scene, for the arms' base poses)
  if (!loadScenarioAndModel(who, o.scenario, o.settings, -1.0, scenario, model)) return 2;
  std::unique_ptr<redis::Client> client;
  if (!connectOrSay(who, o.redis, client)) return 2;
  redis::RemoteLink remote(o.prefix, io::SignalSchema::of(*model));
  Link link{who, *client, {}};
  auto controller = std::make_unique<control::ControllerData<sim::kN>>(model->controller);
  auto safety = std::make_unique<control::SafetyMonitor>(model->safety);
  control::Setpoint<sim::kN> setpoint = scenario.setpoint;
  control::ControlOutput<sim::kN> out;
  redis::CommandMessage command;
  std::vector<std::optional<std::string>> values, running(1);
  const std::vector<std::string> running_key = {remote.keys().sim_running};
  double last_t = -1.0;
  auto last_fresh = Clock::now();
  bool stale = false, seen_running = false;
  std::uint64_t rejected = 0, commanded = 0;
  std::string last_rejected;
  control::Mode mode = control::Mode::kStabilising;
  int events = 0;

  std::printf("%s: %s; reading sensors from %s under %s::, answering with torques\n", who,
              scenario.name.c_str(), client->address().text().c_str(), o.prefix.c_str());
  std::fflush(stdout);
  StopOnSignal stop;
  auto next_check = Clock::now();
  while (!stop.requested()) {
    if (!link.up()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    if (Clock::now() >= next_check) {  // the simulation says when it is done
      next_check = Clock::now() + std::chrono::milliseconds(50);
      if (!client->get(running_key, running)) {
        link.lost();
        continue;
      }
      if (running[0] == "1") seen_running = true;
      if (seen_running && running[0] == "0") {
        std::printf("%s: the simulation has finished\n", who);
        break;
      }
    }
    if (!client->get(remote.sensorKeys(), values)) {
      link.lost();
      continue;
    }
    std::optional<redis::SensorMessage> sensors;
    try {
      sensors = remote.parseSensors(values);
    } catch (const redis::RedisError& e) {
      if (values[0] != last_rejected) {  // once per sensor message
        ++rejected;
        last_rejected = values[0].value_or("");
        std::fprintf(stderr, "%s: warning: rejected the sensor message of %s = %s: %s; not acting on it\n",
                     who, remote.keys().sim_time.c_str(), last_rejected.c_str(), e.what());
      }
    }
    const auto now = Clock::now();
    if (!sensors || sensors->t == last_t) {
      if (!stale && last_t >= 0.0 && now - last_fresh > seconds(o.watchdog)) {
        stale = true;
        std::printf(
            "%s: the sensor data is stale (sim time stuck at %.3f s for more than %.0f ms); not commanding "
            "until it moves\n",
            who, last_t, 1e3 * o.watchdog);
        std::fflush(stdout);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(20));
      continue;
    }
    if (sensors->t < last_t) {  // a new simulation run
      std::printf("%s: sim time went back to %.3f s: a new run; the controller starts over\n", who,
                  sensors->t);
      controller = std::make_unique<control::ControllerData<sim::kN>>(model->controller);
      safety = std::make_unique<control::SafetyMonitor>(model->safety);
      mode = control::Mode::kStabilising;
    }
    if (stale) std::printf("%s: fresh sensor data again at t = %.3f s\n", who, sensors->t);
    stale = false;
    last_t = sensors->t;
    last_fresh = now;

    control::step(model->controller, *controller, sensors->measurement, setpoint, out);
    if (auto tripped = safety->check(model->controller, sensors->measurement, out, {})) {
      control::latchSafe(model->controller, *controller, sensors->measurement, out);
      ++events;
      std::printf("t = %.3f s: safety: %s: %s; latched the safe controller\n", tripped->t,
                  std::string(control::safetyKindName(tripped->kind)).c_str(), tripped->message.c_str());
    }
    if (out.mode != mode) {
      mode = out.mode;
      std::printf("t = %.3f s: mode %s\n", sensors->t, std::string(control::modeName(mode)).c_str());
      std::fflush(stdout);
    }
    command.t = sensors->t;
    command.torques = out.torques;
    command.mode = out.mode;
    command.desired = out.desired.p;
    command.tensions = setpoint.internal_tensions;
    command.moments = setpoint.internal_moments;
    if (!client->set(remote.commandPairs(command))) link.lost();
    ++commanded;
  }
  std::printf("%s: %llu commands sent, %llu sensor messages rejected\n", who,
              static_cast<unsigned long long>(commanded), static_cast<unsigned long long>(rejected));
  return events ? 3 : 0;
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
  sim->add_option(
         "--watchdog", sim_options->watchdog,
         "Hold the arms with the safe controller when the newest torque command is older than this (s "
         "of sim time); default 0.02")
      ->check(CLI::Range(0.001, 10.0));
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
