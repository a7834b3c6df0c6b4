// Single-producer single-consumer ring of fixed-size records: the control
// loop pushes (never blocks; a full ring drops and counts), the telemetry or
// black-box writer pops. Capacity N must be a power of two.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>

#include "dentibot/hal/telemetry_sink.h"

namespace dentibot::firmware {

template <typename Record, std::size_t N>
class SpscRing final : public hal::TelemetrySink {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  bool push(const void* record, std::size_t size) override {
    if (size != sizeof(Record)) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (N - 1)] = *static_cast<const Record*>(record);  // size checked above
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool pop(Record& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::uint64_t dropped() const override { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<Record, N> slots_{};
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace dentibot::firmware
