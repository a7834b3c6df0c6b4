// A classic CAN frame from an id and its data bytes, for the tests that
// write frames by hand from the protocol tables.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "dentibot/hal/can_bus.h"

namespace dentibot::test_support {

inline hal::CanFrame canFrame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

}  // namespace dentibot::test_support
