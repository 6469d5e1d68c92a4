// libFuzzer target: the values `coopmanip control` reads from Redis as the simulation's sensor message, and
// those `coopmanip sim` reads as the controller's command message (docs/redis.md), for the three-arm table
// (three PUMAs, nine internal moments). The input is one value per line in the keys' order; a line "-" is a
// key that is missing. The first byte picks the message. Bad values may only be refused with
// redis::RedisError; a message read must be what the loop can use (finite sizes that match the cell).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"
#include "io/signal_schema.hpp"
#include "redis/redis_client.hpp"
#include "redis/remote_link.hpp"

namespace {

struct Cell {
  Cell()
      : scenario(coopmanip::io::loadScenario(COOPMANIP_SOURCE_DIR "/scenarios/three_puma_table.yaml", {})),
        model(scenario.loop),
        link("coopmanip", coopmanip::io::SignalSchema::of(model)) {}
  coopmanip::io::Scenario scenario;
  coopmanip::sim::LoopModel model;
  coopmanip::redis::RemoteLink link;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Cell cell;
  if (size < 1 || size > 16384) return 0;
  const bool sensors = data[0] % 2 == 0;
  const std::size_t keys = sensors ? cell.link.sensorKeys().size() : cell.link.commandKeys().size();
  std::vector<std::optional<std::string>> values;
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::size_t at = 0;
  while (values.size() < keys && at <= text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    values.push_back(line == "-" ? std::nullopt : std::optional<std::string>(line));
    at = end + 1;
  }
  values.resize(keys);  // keys past the input's last line are missing
  try {
    if (sensors) {
      const auto m = cell.link.parseSensors(values);
      if (m)
        for (std::size_t i = 0; i < cell.model.world.arms.size(); ++i)
          if (m->measurement.arms[i].q.size() != cell.model.controller.arms[i].dof()) std::abort();
    } else {
      const auto m = cell.link.parseCommand(values);
      if (m)
        for (std::size_t i = 0; i < cell.model.world.arms.size(); ++i)
          if (m->torques[i].size() != cell.model.controller.arms[i].dof()) std::abort();
    }
  } catch (const coopmanip::redis::RedisError&) {
  }
  return 0;
}
