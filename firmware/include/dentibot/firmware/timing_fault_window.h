// How many of the last N ticks had a timing fault: the count the safety
// supervisor compares with what it tolerates (fsm::SupervisorConfig,
// docs/timing-faults.md). A fixed ring, no heap; N is at most kMaxTicks.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace dentibot::firmware {

class TimingFaultWindow {
 public:
  static constexpr int kMaxTicks = 1000;

  // The window of window_s seconds in ticks of period_s (before clamping):
  // the configuration refuses more than kMaxTicks, the controller builds it.
  static long ticksFor(double window_s, double period_s) { return std::lround(window_s / period_s); }

  // ticks outside [1, kMaxTicks] are clamped into it (the configuration
  // refuses them before this is built).
  explicit TimingFaultWindow(long ticks = 100)
      : size_(ticks < 1 ? 1 : (ticks > kMaxTicks ? kMaxTicks : static_cast<int>(ticks))) {}

  // One tick: whether it had a fault. Returns the faulted ticks among the
  // last size() ticks, this one included.
  int add(bool faulted) {
    const std::uint8_t old = ring_[static_cast<std::size_t>(next_)];
    ring_[static_cast<std::size_t>(next_)] = faulted ? 1 : 0;
    count_ += (faulted ? 1 : 0) - old;
    next_ = next_ + 1 == size_ ? 0 : next_ + 1;
    return count_;
  }
  int count() const { return count_; }
  int size() const { return size_; }

 private:
  int size_;
  int next_ = 0;
  int count_ = 0;
  std::array<std::uint8_t, kMaxTicks> ring_{};
};

}  // namespace dentibot::firmware
