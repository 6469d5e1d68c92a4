#include "redis/redis_bridge.hpp"

#include <chrono>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string_view>

#include "io/input_error.hpp"
#include "io/live_command.hpp"
#include "io/live_setting.hpp"

namespace coopmanip::redis {

Keys::Keys(const std::string& prefix, const std::vector<std::string>& arm_names) {
  const std::string p = prefix + "::";
  sim_time = p + "sim::time";
  mode = p + "controller::mode";
  phase = p + "task::phase";
  position = p + "object::position";
  orientation = p + "object::orientation";
  desired_position = p + "object::desired_position";
  tension_cmd = p + "tension::commanded";
  tension_meas = p + "tension::measured";
  moments_cmd = p + "internal_moments::commanded";
  moments_meas = p + "internal_moments::measured";
  for (const std::string& name : arm_names) {
    const std::string robot = p + name + "::";
    q.push_back(robot + "q");
    dq.push_back(robot + "dq");
    torque.push_back(robot + "torque");
    grasp_wrench.push_back(robot + "grasp_wrench");
    wrist_wrench.push_back(robot + "wrist_wrench");
    torque_command.push_back(robot + "torque_command");
  }
  linear_velocity = p + "object::linear_velocity";
  angular_velocity = p + "object::angular_velocity";
  sim_running = p + "sim::running";
  command_time = p + "control::time";
  command_mode = p + "control::mode";
  command_desired = p + "control::desired_position";
  command_tension = p + "control::tension_commanded";
  command_moments = p + "control::internal_moments_commanded";
  inputs = {p + "input::tension", p + "input::trajectory_type", p + "input::amplitude", p + "input::period",
            p + "input::pause", p + "input::push"};
}

RedisBridge::RedisBridge(const BridgeOptions& options, io::LiveChannel& channel, const io::Scenario& scenario)
    : options_(options),
      keys_(options.prefix, channel.schema().armNames()),
      channel_(channel),
      scenario_(scenario),
      client_(options.address) {
  connected_at_start_ = client_.connect();
  if (!connected_at_start_) {
    std::fprintf(stderr,
                 "%s: warning: cannot reach Redis at %s (%s); running locally, retrying in the background\n",
                 options_.who.c_str(), options_.address.text().c_str(), client_.error().c_str());
    backoff_.failed();
    was_lost_ = true;
  }
  last_inputs_.assign(keys_.inputs.size(), std::nullopt);
  time_ = span("time");
  mode_ = span("mode");
  position_ = span("object.position");
  desired_ = span("object.desired_position");
  tension_cmd_ = span("member.tension_commanded");
  tension_meas_ = span("member.tension_measured");
  moments_cmd_ = span("internal_moments.commanded");
  moments_meas_ = span("internal_moments.measured");
  for (int i = 0; i < channel.arms(); ++i) torque_.push_back(span("arm.torque", i));
  if (channel.schema().find("task.phase")) phase_ = span("task.phase");
  thread_ = std::thread([this] { run(); });
}

RedisBridge::~RedisBridge() { stop(); }

void RedisBridge::stop() {
  if (stop_.exchange(true)) return;
  if (thread_.joinable()) thread_.join();
}

void RedisBridge::lost() {
  std::fprintf(stderr,
               "%s: warning: lost the connection to Redis at %s (%s); the run goes on, reconnecting\n",
               options_.who.c_str(), options_.address.text().c_str(), client_.error().c_str());
  client_.disconnect();
  was_lost_ = true;
  backoff_.failed();
}

// A signal of the run's (a member's tension: every member's, in order, as one value).
RedisBridge::Span RedisBridge::span(const char* signal, int index) const {
  const io::SignalSchema& schema = channel_.schema();
  const bool per_member = std::string_view(signal).rfind("member.", 0) == 0;
  const io::Signal* first = schema.find(signal, per_member ? 0 : index);
  if (!first) throw std::logic_error(std::string("the live schema has no ") + signal);
  Span out{first->offset, first->columns.size()};
  if (per_member) out.size = static_cast<std::size_t>(schema.members());  // consecutive columns
  return out;
}

bool RedisBridge::publish(const io::LiveFrame& f) {
  const auto v = [&](const Span& s) {
    return formatVector(std::span<const double>(f.sample.data() + s.offset, s.size));
  };
  // One member (two arms): a number, as the reference framework has it; more: one per member, in order.
  const auto tension = [&](const Span& s) { return s.size == 1 ? formatNumber(f.sample[s.offset]) : v(s); };
  pairs_.clear();
  pairs_.emplace_back(keys_.sim_time, formatNumber(f.sample[time_.offset]));
  const int mode = static_cast<int>(f.sample[mode_.offset]);
  pairs_.emplace_back(keys_.mode, std::string(control::modeName(static_cast<control::Mode>(mode))));
  if (phase_) {
    const int phase = static_cast<int>(f.sample[phase_->offset]);
    pairs_.emplace_back(keys_.phase, std::string(control::taskPhaseName(static_cast<control::TaskPhase>(phase))));
  }
  pairs_.emplace_back(keys_.position, v(position_));
  pairs_.emplace_back(keys_.orientation, formatVector(f.q_WO));
  pairs_.emplace_back(keys_.desired_position, v(desired_));
  pairs_.emplace_back(keys_.tension_cmd, tension(tension_cmd_));
  pairs_.emplace_back(keys_.tension_meas, tension(tension_meas_));
  pairs_.emplace_back(keys_.moments_cmd, v(moments_cmd_));
  pairs_.emplace_back(keys_.moments_meas, v(moments_meas_));
  for (std::size_t i = 0; i < torque_.size(); ++i) {
    const double* joints = f.joints.data() + io::LiveFrame::kJointStride * i;
    const std::size_t n = torque_[i].size;  // the arm's joints, gripper included
    pairs_.emplace_back(keys_.q[i], formatVector(std::span<const double>(joints, n)));
    pairs_.emplace_back(keys_.dq[i], formatVector(std::span<const double>(joints + n, n)));
    pairs_.emplace_back(keys_.torque[i], v(torque_[i]));
  }
  if (!client_.set(pairs_)) return false;
  ++published_;
  return true;
}

// An input value as the --set assignment it stands for; throws RedisError for a value of the wrong kind.
namespace {

std::string assignmentFor(std::size_t input, const std::string& value) {
  static const char* paths[] = {"controller.internal_tension", "trajectory.type", "trajectory.amplitude",
                                "trajectory.period"};
  if (input == 1) {  // a name, bare or as a JSON string
    std::string name = value;
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    return std::string(paths[1]) + "=" + name;
  }
  return std::string(paths[input]) + "=" + formatNumber(parseNumber(value));
}

}  // namespace

io::LiveCommand inputCommand(std::size_t input, const std::string& value, io::Scenario& scenario,
                             const std::string& key) {
  io::LiveCommand cmd;
  if (input == 4) {  // pause
    if (value == "1" || value == "true")
      cmd.kind = io::LiveCommand::Kind::kPause;
    else if (value == "0" || value == "false")
      cmd.kind = io::LiveCommand::Kind::kResume;
    else
      throw RedisError("expected 1 or true (pause), 0 or false (resume)");
    return cmd;
  }
  if (input == 5) {  // push: [x, y, z] N, held until the key changes ([0, 0, 0] ends it)
    cmd.kind = io::LiveCommand::Kind::kPush;
    cmd.number = std::numeric_limits<double>::infinity();
    if (!io::readPush(nlohmann::json::parse(value, nullptr, false), cmd.force))
      throw RedisError("expected " + io::pushExpected());
    return cmd;
  }
  if (input > 5) throw RedisError("no input key " + std::to_string(input));
  const std::string assignment = assignmentFor(input, value);
  if (assignment.size() >= cmd.assignment.size()) throw RedisError("too long");
  io::checkLiveSetting(scenario, assignment, key);
  cmd.kind = io::LiveCommand::Kind::kSet;
  std::copy(assignment.begin(), assignment.end(), cmd.assignment.begin());
  cmd.assignment[assignment.size()] = '\0';
  return cmd;
}

void RedisBridge::pollInputs() {
  if (!client_.get(keys_.inputs, inputs_)) return lost();
  for (std::size_t i = 0; i < keys_.inputs.size(); ++i) {
    if (!inputs_[i] || inputs_[i] == last_inputs_[i]) continue;  // absent, or already seen
    last_inputs_[i] = inputs_[i];
    const std::string& value = *inputs_[i];
    io::LiveCommand cmd;
    try {
      cmd = inputCommand(i, value, scenario_, keys_.inputs[i]);
    } catch (const std::exception& e) {  // RedisError or io::InputError (which names the key and the field)
      ++rejected_;
      const std::string why = e.what();
      std::fprintf(
          stderr, "%s: warning: redis: rejected %s = '%.80s': %s; the setpoint stays as it was\n",
          options_.who.c_str(), keys_.inputs[i].c_str(), value.c_str(),
          why.rfind(keys_.inputs[i], 0) == 0 ? why.substr(keys_.inputs[i].size() + 2).c_str() : why.c_str());
      continue;
    }
    if (!channel_.send(cmd)) {
      ++rejected_;
      std::fprintf(stderr, "%s: warning: redis: %s: the loop has not taken the last commands; dropped\n",
                   options_.who.c_str(), keys_.inputs[i].c_str());
    }
  }
}

void RedisBridge::run() {
  using Clock = std::chrono::steady_clock;
  auto frame = std::make_unique<io::LiveFrame>();
  auto latest = std::make_unique<io::LiveFrame>();
  auto next_poll = Clock::now();
  for (;;) {
    const bool stopping = stop_.load();
    if (!client_.connected() && backoff_.due()) {
      if (client_.connect()) {
        backoff_.reset();
        if (was_lost_) {
          ++reconnects_;
          std::fprintf(stderr, "%s: redis: connected to %s\n", options_.who.c_str(),
                       options_.address.text().c_str());
        }
        was_lost_ = false;
      } else {
        backoff_.failed();
      }
    }
    bool have = false;
    while (channel_.take(*frame)) {
      std::swap(frame, latest);
      have = true;
    }
    if (have && client_.connected() && !publish(*latest)) lost();
    if (stopping) break;
    if (client_.connected() && Clock::now() >= next_poll) {
      next_poll = Clock::now() + std::chrono::milliseconds(20);
      pollInputs();
    }
    if (!have) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

}  // namespace coopmanip::redis
