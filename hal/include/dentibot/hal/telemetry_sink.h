// Where the executive publishes its fixed-size per-tick record. push() must
// never block the loop: a full ring drops the record and counts it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dentibot::hal {

class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  // Copies size bytes; returns false (and counts a drop) when full.
  virtual bool push(const void* record, std::size_t size) = 0;
  virtual std::uint64_t dropped() const = 0;
};

}  // namespace dentibot::hal
