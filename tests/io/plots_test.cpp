// The marks every plot of a run carries: each change of the controller's mode and of a pick and place's phase,
// by name, and each safety event of the run's summary, by its kind.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/control/task.hpp"
#include "io/plots.hpp"

namespace {

using namespace coopmanip;

// A log of t, mode and phase: stabilising, then cooperative at 0.1 s (approach), lift at 0.2 s, safe at 0.3 s.
io::LogTable taskLog() {
  io::LogTable log;
  log.columns = {"t", "mode", "phase"};
  const auto row = [&](double t, control::Mode m, control::TaskPhase p) {
    log.values.insert(log.values.end(), {t, double(static_cast<int>(m)), double(static_cast<int>(p))});
  };
  row(0.0, control::Mode::kStabilising, control::TaskPhase::kApproach);
  row(0.1, control::Mode::kCooperative, control::TaskPhase::kApproach);
  row(0.2, control::Mode::kCooperative, control::TaskPhase::kLift);
  row(0.3, control::Mode::kSafe, control::TaskPhase::kLift);
  return log;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(PlotMarks, EachModeAndPhaseChangeAndSafetyEventIsMarkedByName) {
  const nlohmann::json summary = {
      {"safety_events", {{{"t", 0.3}, {"kind", "torque_limit"}, {"message", "arm 1 joint 2 over its limit"}}}}};
  const std::string marks = io::eventMarks(taskLog(), summary);
  EXPECT_EQ(count(marks, "set arrow "), 3u) << marks;
  EXPECT_NE(marks.find("set label 1 \"torque_limit\" at 0.3,"), std::string::npos) << marks;
  EXPECT_NE(marks.find("\"cooperative\" at 0.1,"), std::string::npos) << marks;
  EXPECT_NE(marks.find("\"" + std::string(control::taskPhaseName(control::TaskPhase::kLift)) + "\" at 0.2,"),
            std::string::npos)
      << marks;
  EXPECT_EQ(marks.find("\"safe\""), std::string::npos) << "the event names the switch to the safe controller";
  EXPECT_EQ(count(marks, "#c53030"), 2u) << "the safety event in red, line and label";
}

TEST(PlotMarks, ASwitchToTheSafeControllerWithoutASummaryIsMarkedSafe) {
  const std::string marks = io::eventMarks(taskLog(), nlohmann::json::parse("not json", nullptr, false));
  EXPECT_NE(marks.find("\"safe\" at 0.3,"), std::string::npos) << marks;
  EXPECT_EQ(count(marks, "set arrow "), 3u) << marks;
  io::LogTable no_time;
  no_time.columns = {"mode"};
  no_time.values = {0.0, 1.0};
  EXPECT_EQ(io::eventMarks(no_time, nlohmann::json::object()), "") << "nothing to place the marks by";
}

}  // namespace
