// libFuzzer target: a value written to one of the Redis input keys (docs/redis.md: tension, trajectory type,
// amplitude, period, pause, push), read as the bridge reads it. The first byte picks the key, the rest is the value.
// Bad input may only be refused with redis::RedisError or io::InputError (the bridge's warning line).

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/input_error.hpp"
#include "io/scenario.hpp"
#include "redis/redis_bridge.hpp"
#include "redis/redis_client.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coopmanip::io::Scenario reference =
      coopmanip::io::loadScenario(COOPMANIP_SOURCE_DIR "/scenarios/two_puma_box.yaml", {});
  static const coopmanip::redis::Keys keys("coopmanip", {"robot1", "robot2"});
  if (size < 1 || size > 4096) return 0;
  const std::size_t input = data[0] % keys.inputs.size();
  const std::string value(reinterpret_cast<const char*>(data + 1), size - 1);
  coopmanip::io::Scenario scenario = reference;
  try {
    coopmanip::redis::inputCommand(input, value, scenario, keys.inputs[input]);
  } catch (const coopmanip::redis::RedisError&) {
  } catch (const coopmanip::io::InputError&) {
  }
  return 0;
}
