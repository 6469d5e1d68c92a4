#pragma once

// What `coopmanip run` prints while a run goes: safety events, mode changes, a grasp short of grip, resets,
// and either a progress bar (headless) or a status line a second (paced); and its figures at the end.

#include <filesystem>
#include <string>
#include <vector>

#include "coopmanip/run/session.hpp"
#include "io/run_record.hpp"

namespace coopmanip::app {

/// The headline figures of a finished record and where its files are.
void printFigures(const io::RunRecord& record, const std::filesystem::path& out);

class RunReport : public run::Observer {
 public:
  /// `staying`: the page stays up after the run (its figures are printed then, not at exit).
  RunReport(const io::RunRecord& record, std::filesystem::path out, bool headless, bool staying);

  void stepped(run::Session& session, const control::SafetyEvent* event) override;
  void second(run::Session& session) override;
  void ended(run::Session& session) override;
  void restarted(run::Session& session) override;

  bool latched() const { return latched_; }  // in any stretch: exit status 3 even after a reset

 private:
  void line(const char* format, ...) const __attribute__((format(printf, 2, 3)));

  const io::RunRecord& record_;
  std::filesystem::path out_;
  bool headless_, staying_, tty_;
  control::Mode mode_ = control::Mode::kStabilising;
  control::TaskPhase phase_ = control::TaskPhase::kApproach;
  int last_percent_ = -1;
  bool latched_ = false, told_infeasible_ = false, bar_open_ = false;
  double ended_at_ = 0.0;
  std::vector<std::string> member_names_;  // the status line's names of the members (sim::memberNames)
};

}  // namespace coopmanip::app
