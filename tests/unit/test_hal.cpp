// HAL data types: CiA 402 statusword decoding against the standard's table
// of the power state machine (bits 0-3, 5, 6), including "don't care" bits.
#include <gtest/gtest.h>

#include "dentibot/hal/handpiece_motor.h"
#include "dentibot/hal/sample_health.h"

using namespace dentibot::hal;

TEST(Cia402, DecodesEveryPowerState) {
  struct Row {
    std::uint16_t sw;
    Cia402State state;
  };
  // Patterns from CiA 402 (x = don't care); each also tried with the
  // don't-care bits 4 (voltage enabled), 7 (warning), 8-15 set.
  const Row rows[] = {
      {0b0000'0000, Cia402State::kNotReadyToSwitchOn},  // x0xx 0000
      {0b0100'0000, Cia402State::kSwitchOnDisabled},    // x1xx 0000
      {0b0010'0001, Cia402State::kReadyToSwitchOn},     // x01x 0001
      {0b0010'0011, Cia402State::kSwitchedOn},          // x01x 0011
      {0b0010'0111, Cia402State::kOperationEnabled},    // x01x 0111
      {0b0000'0111, Cia402State::kQuickStopActive},     // x00x 0111
      {0b0000'1111, Cia402State::kFaultReactionActive}, // x0xx 1111
      {0b0000'1000, Cia402State::kFault},               // x0xx 1000
  };
  for (const Row& r : rows) {
    EXPECT_EQ(decodeCia402State(r.sw), r.state) << std::hex << r.sw;
    EXPECT_EQ(decodeCia402State(static_cast<std::uint16_t>(r.sw | 0xFF90)), r.state) << std::hex << r.sw;
  }
  // Switch on disabled with the fault bit set is not a valid pattern.
  EXPECT_EQ(decodeCia402State(0b0100'1000), Cia402State::kUnknown);
  EXPECT_STREQ(toString(Cia402State::kOperationEnabled), "operation-enabled");
}

TEST(SampleHealth, AgeFromStamp) {
  SampleHealth h;
  h.stamp_ns = 1'000'000;
  EXPECT_EQ(h.ageNs(21'000'000), 20'000'000);
  EXPECT_FALSE(h.ok());
  h.status = DeviceStatus::kOk;
  EXPECT_TRUE(h.ok());
}
