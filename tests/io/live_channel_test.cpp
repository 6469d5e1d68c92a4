// A live frame carries every body of the cell: eight Pandas round a disc (10 bodies each, their mounts, the disc
// and the world: 90, past the 64 frames once carried). A push sent through the channel (the page's, Redis')
// reaches the world of the real simulation, for as long as it was sent for.

#include "io/live_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "coopmanip/run/session.hpp"
#include "io/live_link.hpp"
#include "support/gantry_cell.hpp"
#include "support/reference_scene.hpp"

namespace {

using namespace coopmanip;

TEST(LiveChannel, AFrameCarriesEveryBodyOfTheCell) {
  const sim::LoopModel model(test::ringCell(8, test::sourcePath("models/panda.xml"), 9, "panda", {}));
  sim::LoopData data(model);
  sim::reset(model, data);
  sim::cycle(model, data);
  const int bodies = model.world.mj->nbody;
  ASSERT_GT(bodies, 64);
  // A channel holds its frame queue in itself (megabytes): on the heap, as the run keeps it.
  const auto channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(model), bodies);
  auto frame = std::make_unique<io::LiveFrame>();
  channel->fill(model, data, 0, *frame);
  EXPECT_EQ(frame->bodies, bodies);
  const int last = bodies - 1;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(frame->poses[7 * last + k], data.world.mj->xpos[3 * last + k]) << k;
  EXPECT_EQ(frame->poses[7 * last + 3], data.world.mj->xquat[4 * last]);

  try {
    std::make_unique<io::LiveChannel>(io::SignalSchema::of(model), io::kMaxBodies + 1);
    ADD_FAILURE() << "a cell of more bodies than a frame carries was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bodies; a live frame carries at most"), std::string::npos) << e.what();
  }
}

// The reference scene's held box, pushed 20 N along +x from t = 2 s through its channel for the page's hold:
// the world applies exactly that push (the log's object.push_force) until the hold ends, and the box gives way
// along it while the controller, which never measures the push, brings it back.
TEST(LiveChannel, APushSentThroughTheChannelPushesTheObjectForItsHold) {
  io::Scenario scenario = test::referenceScenario();
  const sim::LoopModel model(scenario.loop);
  run::Session session(model, scenario.setpoint, 3.0);
  auto channel = std::make_unique<io::LiveChannel>(io::SignalSchema::of(model), model.world.mj->nbody);
  io::LiveLink link(*channel, scenario, 10);
  struct Recorder : run::Observer {
    io::LiveChannel* channel = nullptr;
    bool sent = false;
    std::vector<sim::Sample> samples;
    void stepped(run::Session& session, const control::SafetyEvent*) override {
      samples.push_back(session.sample());
      if (!sent && session.sample().t >= 2.0) {
        io::LiveCommand push;
        push.kind = io::LiveCommand::Kind::kPush;
        push.force = {20.0, 0.0, 0.0};
        push.number = sim::kHandPushHold;
        sent = channel->send(push);
      }
    }
  } recorder;
  recorder.channel = channel.get();
  session.observe(recorder);
  session.observe(link);
  session.takeCommandsFrom(link);
  session.run();
  ASSERT_TRUE(recorder.sent);
  double pushed = -1.0, ended = -1.0, gave_way = 0.0;
  for (const sim::Sample& s : recorder.samples) {
    if (s.push_force.norm() > 0.0) {
      EXPECT_EQ(s.push_force, Eigen::Vector3d(20.0, 0.0, 0.0)) << "t = " << s.t;
      if (pushed < 0.0) pushed = s.t;
      ended = s.t;
      gave_way = std::max(gave_way, s.object.p_WC.x() - s.desired.p.x());
    }
  }
  ASSERT_GE(pushed, 2.0);
  EXPECT_LT(pushed, 2.0 + 3 * model.control_period) << "the push starts with the next cycles";
  EXPECT_NEAR(ended - pushed, sim::kHandPushHold, 3 * model.control_period) << "and lasts for its hold";
  EXPECT_GT(gave_way, 2e-4) << "the held box gives way along the push";
  EXPECT_EQ(recorder.samples.back().push_force, Eigen::Vector3d::Zero());
}

}  // namespace
