// A run session: what its observers hear and when, what commands do between cycles, its pacing, and a
// record through it the same as a record stepped by hand.

#include "coopmanip/run/session.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/run_record.hpp"
#include "support/gantry_cell.hpp"
#include "support/scratch.hpp"

namespace {

using namespace coopmanip;
namespace fs = std::filesystem;

using test::squeeze;

// Writes down what it hears, one letter a hook: s(tarted), .(stepped), e(nded), r(estarted).
struct Diary : run::Observer {
  std::string heard;
  long steps = 0, seconds = 0;
  void started(run::Session&) override { heard += 's'; }
  void stepped(run::Session&, const control::SafetyEvent*) override { ++steps; }
  void second(run::Session&) override { ++seconds; }
  void ended(run::Session& session) override {
    heard += session.done() ? "E" : "e";
    heard += std::to_string(steps);
  }
  void restarted(run::Session& session) override { heard += "r" + std::to_string(session.segment()); }
};

// Commands as a page would send them: at given cycles of the first stretch, once each.
struct Script : run::Commander {
  std::function<void(run::Session&)> at_100, at_200;
  bool did_100 = false, did_200 = false;
  void apply(run::Session& session) override {
    const long k = session.current().cycles();
    if (k == 100 && !did_100 && at_100) {
      did_100 = true;
      at_100(session);
    }
    if (k == 200 && !did_200 && at_200) {
      did_200 = true;
      at_200(session);
    }
  }
};

TEST(Session, RunsToTheDurationTellingItsObserversInOrder) {
  const sim::LoopModel model(test::gantryCell(3));
  run::Session session(model, squeeze(-10.0), 0.3);
  Diary diary;
  session.observe(diary);
  session.run();
  EXPECT_EQ(diary.heard, "sE300");
  EXPECT_TRUE(session.done());
  EXPECT_EQ(session.current().cycles(), 300);

  run::Run by_hand(model, squeeze(-10.0), 0.3);
  while (!by_hand.done()) by_hand.step();
  EXPECT_EQ(by_hand.sample().object.p_WC, session.sample().object.p_WC) << "the session adds nothing to a run";
}

TEST(Session, AResetEndsTheStretchAndStartsOverAndAStopEndsIt) {
  const sim::LoopModel model(test::gantryCell(3));
  run::Session session(model, squeeze(-10.0), 0.3);
  Diary diary;
  Script script;
  script.at_100 = [](run::Session& s) { s.reset(squeeze(-10.0)); };
  session.observe(diary);
  session.takeCommandsFrom(script);
  session.run();
  // 100 cycles, the reset (ended early, restarted at segment 1), then the whole 300 of the new stretch.
  EXPECT_EQ(diary.heard, "se100r1E400");
  EXPECT_NEAR(session.earlier(), 0.1, 1e-9);
  EXPECT_EQ(session.segment(), 1);

  run::Session stopped(model, squeeze(-10.0), 0.3);
  Diary d2;
  Script s2;
  s2.at_200 = [](run::Session& s) { s.stop(); };
  stopped.observe(d2);
  stopped.takeCommandsFrom(s2);
  stopped.run();
  EXPECT_EQ(d2.heard, "se200");
  EXPECT_FALSE(stopped.done());
  EXPECT_TRUE(stopped.stopped());

  int asked = 0;
  run::Session interrupted(model, squeeze(-10.0), 0.3);
  interrupted.run([&asked] { return ++asked > 50; });
  EXPECT_FALSE(interrupted.done());
  EXPECT_LT(interrupted.current().cycles(), 50);
}

TEST(Session, PacedItKeepsToTheWallClockAndAPauseHoldsIt) {
  const sim::LoopModel model(test::gantryCell(3));
  // 0.05 s of sim time 4x slower than real time: at least 0.2 s of wall time.
  run::Session paced(model, squeeze(-10.0), 0.05, {4.0, false});
  const auto t0 = run::Session::Clock::now();
  paced.run();
  const double wall = std::chrono::duration<double>(run::Session::Clock::now() - t0).count();
  EXPECT_GE(wall, 0.2 - 1e-3);
  EXPECT_NEAR(std::chrono::duration<double>(paced.dueAt(0.05) - paced.dueAt(0.0)).count(), 0.2, 1e-9);

  // Paused at cycle 100 and resumed by the next commander call after 0.15 s of wall time: nothing is stepped
  // meanwhile; unpaced, the rest goes on at once.
  run::Session session(model, squeeze(-10.0), 0.2);
  Diary diary;
  Script script;
  run::Session::Clock::time_point paused_at;
  long steps_when_paused = -1;
  script.at_100 = [&](run::Session& s) {
    s.pause();
    paused_at = run::Session::Clock::now();
  };
  struct Resumer : run::Commander {
    run::Session::Clock::time_point* since;
    Diary* diary;
    long* steps_when_paused;
    void apply(run::Session& s) override {
      if (!s.paused()) return;
      if (*steps_when_paused < 0) *steps_when_paused = diary->steps;
      if (run::Session::Clock::now() - *since > std::chrono::milliseconds(150)) s.resume();
      EXPECT_EQ(diary->steps, *steps_when_paused) << "nothing steps while paused";
    }
  } resumer;
  resumer.since = &paused_at;
  resumer.diary = &diary;
  resumer.steps_when_paused = &steps_when_paused;
  session.observe(diary);
  session.takeCommandsFrom(script);
  session.takeCommandsFrom(resumer);
  session.run();
  EXPECT_EQ(steps_when_paused, 100);
  EXPECT_EQ(diary.heard, "sE200");
}

TEST(Session, StayingWhenDoneItTakesCommandsUntilStopped) {
  const sim::LoopModel model(test::gantryCell(3));
  run::Session session(model, squeeze(-10.0), 0.1, {0.0, true});
  Diary diary;
  struct AfterTheEnd : run::Commander {
    int calls_after_done = 0;
    void apply(run::Session& s) override {
      if (!s.done()) return;
      if (++calls_after_done == 1) s.reset(squeeze(-10.0));  // the page's Reset after the run
      else s.stop();
    }
  } after;
  session.observe(diary);
  session.takeCommandsFrom(after);
  session.run();
  EXPECT_EQ(diary.heard, "sE100r1E200");
  EXPECT_EQ(after.calls_after_done, 2);
}

// A torque source in the session is a cycle in halves: with the controller's own torques, the same run.
TEST(Session, TorquesFromASourceMakeTheSameRunAsTheLoopsOwn) {
  const sim::LoopModel model(test::gantryCell(3));
  struct OwnController : run::TorqueSource {
    void answer(run::Session& s) override {
      sim::LoopData& d = s.current().data();
      control::step(s.current().model().controller, d.controller, d.measurement, d.setpoint, d.output);
    }
  } own;
  run::Session remote(model, squeeze(-10.0), 0.2), local(model, squeeze(-10.0), 0.2);
  remote.takeTorquesFrom(own);
  remote.run();
  local.run();
  EXPECT_EQ(remote.sample().object.p_WC, local.sample().object.p_WC);
  EXPECT_EQ(remote.current().cycles(), 200);
}

TEST(Session, ARecordObservingItIsTheRecordSteppedByHandAndWithoutAFolderKeepsTheSummaryOnly) {
  const fs::path a = coopmanip::test::freshDir("session", "by_session", true);
  const fs::path b = coopmanip::test::freshDir("session", "by_hand", true);
  const sim::LoopModel model(test::gantryCell(3));
  run::Session session(model, squeeze(-10.0), 0.2);
  io::RunRecord observing(a.string(), session.current(), "gantries");
  session.observe(observing);
  session.run();
  EXPECT_TRUE(observing.finished()) << "the end of the run finishes the record";
  EXPECT_TRUE(observing.problems().empty());

  run::Run run(model, squeeze(-10.0), 0.2);
  io::RunRecord by_hand(b.string(), run, "gantries");
  while (!run.done()) by_hand.add(run.sample(), run.step());
  ASSERT_EQ(by_hand.finish(), "");
  const auto text = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(text(a / "log.csv"), text(b / "log.csv"));

  run::Session quiet(model, squeeze(-10.0), 0.2);
  io::RunRecord summary_only("", quiet.current(), "gantries");
  quiet.observe(summary_only);
  quiet.run();
  EXPECT_EQ(summary_only.summary().figures().duration_s, observing.summary().figures().duration_s);
  EXPECT_NE(summary_only.json().find("\"control_steps\": 200"), std::string::npos) << summary_only.json();
  fs::remove_all(a);
  fs::remove_all(b);
}

// A record that cannot start over after a reset stops the session and says so; the stretch before is kept.
TEST(Session, ARecordThatCannotStartOverStopsTheSession) {
  const fs::path folder = coopmanip::test::freshDir("session", "unwritable", true);
  const sim::LoopModel model(test::gantryCell(3));
  run::Session session(model, squeeze(-10.0), 0.3);
  io::RunRecord record(folder.string(), session.current(), "gantries");
  std::vector<std::string> told;
  record.on_problem = [&told](const std::string& p) { told.push_back(p); };
  Script script;
  script.at_100 = [&folder](run::Session& s) {
    fs::remove_all(folder);  // the folder gone (even root cannot write there): no summary, no new log
    s.reset(squeeze(-10.0));
  };
  session.observe(record);
  session.takeCommandsFrom(script);
  session.run();
  ASSERT_EQ(told.size(), 2u);
  EXPECT_NE(told[0].find("cannot write"), std::string::npos) << told[0];
  EXPECT_NE(told[0].find("\"control_steps\": 100"), std::string::npos) << "the summary shown, not lost";
  EXPECT_NE(told[1].find("cannot start a new log after the reset"), std::string::npos) << told[1];
  EXPECT_TRUE(session.stopped());
  EXPECT_FALSE(session.done());
  EXPECT_EQ(record.problems(), told);
}

}  // namespace
