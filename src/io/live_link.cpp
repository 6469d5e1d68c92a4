#include "io/live_link.hpp"

#include <algorithm>
#include <cstdio>

#include "io/input_error.hpp"
#include "io/live_setting.hpp"

namespace coopmanip::io {

LiveLink::LiveLink(LiveChannel& channel, Scenario& scenario, long every)
    : channel_(channel), scenario_(scenario), every_(std::max(1L, every)), frame_(std::make_unique<LiveFrame>()) {}

void LiveLink::say(const std::function<void(const std::string&)>& to, double t, const std::string& what) const {
  if (!to) return;
  char prefix[48];
  std::snprintf(prefix, sizeof prefix, "t = %.3f s: ", t);
  to(prefix + what);
}

void LiveLink::stepped(run::Session& session, const control::SafetyEvent* event) {
  const run::Run& run = session.current();
  if (run.cycles() % every_ == 0) {
    channel_.fill(run.model(), run.data(), static_cast<std::uint32_t>(session.segment()), *frame_);
    channel_.publish(*frame_);
  }
  channel_.sim_time.store(session.sample().t, std::memory_order_relaxed);
  channel_.mode.store(static_cast<int>(session.sample().mode), std::memory_order_relaxed);
  if (event)
    channel_.setSafety(std::string(control::safetyKindName(event->kind)) + ": " + event->message);
}

void LiveLink::second(run::Session& session) { channel_.realtime_factor = session.realtimeFactor(); }

void LiveLink::ended(run::Session& session) { channel_.finished = session.done(); }

void LiveLink::restarted(run::Session& session) {
  channel_.setSafety("");
  channel_.finished = false;
  channel_.segment = static_cast<std::uint32_t>(session.segment());
}

void LiveLink::apply(run::Session& session) {
  LiveCommand command;
  while (!session.stopped() && channel_.poll(command)) {
    const double t = session.current().time();
    switch (command.kind) {
      case LiveCommand::Kind::kSet:
        try {
          applyLiveSetting(scenario_, session.current().data(), command.assignment.data(), t);
          (shows_settings ? *shows_settings : channel_).noteApplied(command.assignment.data());
          say(tell, t, std::string("set ") + command.assignment.data());
        } catch (const InputError& e) {  // checked already; whatever it is, it must not stop the run
          if (warn) warn(e.what());
        }
        break;
      case LiveCommand::Kind::kSlowdown:
        session.setSlowdown(command.number);
        channel_.slowdown = command.number;
        break;
      case LiveCommand::Kind::kPush:
        sim::pushObject(session.current().data().world,
                        Eigen::Vector3d(command.force[0], command.force[1], command.force[2]), t + command.number);
        break;
      case LiveCommand::Kind::kPause:
        if (!session.paused()) say(tell, t, "paused");
        session.pause();
        break;
      case LiveCommand::Kind::kResume:
        if (session.paused()) say(tell, t, "resumed");
        session.resume();
        break;
      case LiveCommand::Kind::kReset:
        session.reset(scenario_.setpoint);
        break;
    }
  }
  channel_.paused = session.paused();
}

}  // namespace coopmanip::io
