#pragma once

// A live channel (the page's, the Redis bridge's) joined to a run session: frames out every so many cycles,
// the channel's status (sim time, mode, safety, real-time factor, finished, segment) kept current, and the
// channel's commands applied between two cycles. The front end on the channel's other side never touches the
// run.

#include <functional>
#include <memory>
#include <string>

#include "coopmanip/run/session.hpp"
#include "io/live_channel.hpp"
#include "io/scenario.hpp"

namespace coopmanip::io {

class LiveLink : public run::Observer, public run::Commander {
 public:
  /// Publishes a frame every `every` cycles (>= 1). The scenario is what live settings change (a reset
  /// starts over from it, settings included).
  LiveLink(LiveChannel& channel, Scenario& scenario, long every);

  /// Where the lines for the terminal go ("t = 1.234 s: set gripper.force=40", "paused", ...): `tell`
  /// for what happened, `warn` for a command that could not be applied. May be empty.
  std::function<void(const std::string&)> tell, warn;
  /// The channel that shows the settings in force (the page's, for a setting that came from Redis);
  /// default: this link's own.
  LiveChannel* shows_settings = nullptr;

  void stepped(run::Session& session, const control::SafetyEvent* event) override;
  void second(run::Session& session) override;
  void ended(run::Session& session) override;
  void restarted(run::Session& session) override;
  void apply(run::Session& session) override;

 private:
  void say(const std::function<void(const std::string&)>& to, double t, const std::string& what) const;

  LiveChannel& channel_;
  Scenario& scenario_;
  long every_;
  std::unique_ptr<LiveFrame> frame_;
};

}  // namespace coopmanip::io
