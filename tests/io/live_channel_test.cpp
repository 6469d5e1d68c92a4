// A live frame carries every body of the cell: eight Pandas round a disc (10 bodies each, their mounts, the disc
// and the world: 90, past the 64 frames once carried).

#include "io/live_channel.hpp"

#include <gtest/gtest.h>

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

}  // namespace
