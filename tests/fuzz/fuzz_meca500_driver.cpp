// libFuzzer: the Meca500 driver's state machine fed messages (the input
// split at NUL bytes) by a channel that replays them, time advancing 10 ms
// per poll; every command it sends is accepted.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "dentibot/drivers/meca500_driver.h"

#include "manual_clock.h"

namespace {
using namespace dentibot;

using Clock = test_support::ManualClock;

struct ReplayChannel final : hal::MessageChannel {
  const char* data = nullptr;
  std::size_t size = 0, pos = 0;
  int per_poll = 0;
  hal::ChannelResult send(const char*, std::size_t) override { return hal::ChannelResult::kOk; }
  hal::ChannelResult receive(char* buffer, std::size_t capacity, std::size_t& length, hal::TimeNs) override {
    if (pos >= size || per_poll <= 0) return hal::ChannelResult::kTimeout;
    --per_poll;
    const char* end = static_cast<const char*>(std::memchr(data + pos, '\0', size - pos));
    const std::size_t n = (end != nullptr ? static_cast<std::size_t>(end - (data + pos)) : size - pos);
    const std::size_t start = pos;
    pos += n + 1;
    if (n + 1 > capacity) return hal::ChannelResult::kOverflow;
    std::memcpy(buffer, data + start, n);
    buffer[n] = '\0';
    length = n;
    return hal::ChannelResult::kOk;
  }
  bool connected() const override { return true; }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Clock clock;
  ReplayChannel ch;
  ch.data = reinterpret_cast<const char*>(data);
  ch.size = size;
  drivers::Meca500Driver driver(ch, clock);
  hal::JointSample s;
  for (int k = 0; k < 200 && ch.pos < size; ++k) {
    ch.per_poll = 3;
    clock.t += 10'000'000;
    (void)driver.readJoints(s);
    (void)driver.commandJointVelocity({0.1, 0, 0, 0, 0, 0});
    if (k % 17 == 0) (void)driver.resetError();
    if (k % 23 == 0) (void)driver.stop();
  }
  return 0;
}
