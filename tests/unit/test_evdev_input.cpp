// The foot switch over evdev: recorded struct input_event records fed
// through a pipe, mapped to procedure events by the configured key map.
#include <gtest/gtest.h>
#include <linux/input.h>
#include <unistd.h>

#include <cstring>

#include "dentibot/drivers/evdev_input.h"
#include "manual_clock.h"

using namespace dentibot;
using drivers::EvdevInputConfig;
using drivers::EvdevOperatorInput;

namespace {

input_event ev(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  input_event e{};
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}

EvdevInputConfig footSwitch() {
  EvdevInputConfig c;
  std::uint16_t code = 0;
  EXPECT_TRUE(drivers::parseKeyName("KEY_A", code));
  c.keys[0] = {code, hal::OperatorEvent::kStart};
  EXPECT_TRUE(drivers::parseKeyName("KEY_B", code));
  c.keys[1] = {code, hal::OperatorEvent::kApexReached};
  EXPECT_TRUE(drivers::parseKeyName("BTN_2", code));
  c.keys[2] = {code, hal::OperatorEvent::kStop};
  c.key_count = 3;
  c.dead_man_code = KEY_SPACE;
  return c;
}

}  // namespace

TEST(EvdevInput, KeyNamesAndCodes) {
  std::uint16_t code = 0;
  ASSERT_TRUE(drivers::parseKeyName("KEY_F1", code));
  EXPECT_EQ(code, KEY_F1);
  ASSERT_TRUE(drivers::parseKeyName("30", code));
  EXPECT_EQ(code, 30);
  EXPECT_STREQ(drivers::keyName(KEY_ENTER), "KEY_ENTER");
  EXPECT_FALSE(drivers::parseKeyName("KEY_NOPE", code));
  EXPECT_FALSE(drivers::parseKeyName("30x", code));
  EXPECT_FALSE(drivers::parseKeyName("0", code));
}

TEST(EvdevInput, PressesOfMappedKeysBecomeEventsInOrder) {
  test_support::ManualClock clock;
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  EvdevOperatorInput in(clock);
  in.adopt(p[0], footSwitch());
  const input_event seq[] = {
      ev(EV_KEY, KEY_A, 1),   ev(EV_SYN, SYN_REPORT, 0), ev(EV_KEY, KEY_A, 2),  // auto-repeat: ignored
      ev(EV_KEY, KEY_A, 0),   ev(EV_KEY, KEY_Z, 1),                                // unbound
      ev(EV_KEY, KEY_B, 1),   ev(EV_KEY, BTN_2, 1),      ev(EV_KEY, KEY_SPACE, 1),
  };
  ASSERT_EQ(write(p[1], seq, sizeof seq), static_cast<ssize_t>(sizeof seq));
  hal::OperatorInputSample s;
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kStart);
  EXPECT_TRUE(s.dead_man_pressed);
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kApexReached);
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kStop);
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kNone);
  EXPECT_EQ(in.unboundPresses(), 1U);
  const input_event release = ev(EV_KEY, KEY_SPACE, 0);
  ASSERT_EQ(write(p[1], &release, sizeof release), static_cast<ssize_t>(sizeof release));
  ASSERT_TRUE(in.poll(s));
  EXPECT_FALSE(s.dead_man_pressed);
  close(p[1]);
}

TEST(EvdevInput, ARecordSplitAcrossReadsIsKeptWhole) {
  test_support::ManualClock clock;
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  EvdevOperatorInput in(clock);
  in.adopt(p[0], footSwitch());
  const input_event e = ev(EV_KEY, KEY_B, 1);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(&e);
  ASSERT_EQ(write(p[1], bytes, 5), 5);
  hal::OperatorInputSample s;
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kNone);
  ASSERT_EQ(write(p[1], bytes + 5, sizeof e - 5), static_cast<ssize_t>(sizeof e - 5));
  ASSERT_TRUE(in.poll(s));
  EXPECT_EQ(s.event, hal::OperatorEvent::kApexReached);
  close(p[1]);
}

TEST(EvdevInput, AVanishedDeviceIsATransportErrorAndReleasesTheDeadMan) {
  test_support::ManualClock clock;
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  EvdevOperatorInput in(clock);
  in.adopt(p[0], footSwitch());
  const input_event held = ev(EV_KEY, KEY_SPACE, 1);
  ASSERT_EQ(write(p[1], &held, sizeof held), static_cast<ssize_t>(sizeof held));
  hal::OperatorInputSample s;
  ASSERT_TRUE(in.poll(s));
  EXPECT_TRUE(s.dead_man_pressed);
  close(p[1]);
  EXPECT_FALSE(in.poll(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kTransportError);
  EXPECT_FALSE(s.dead_man_pressed);
  EXPECT_FALSE(in.isOpen());
}

TEST(EvdevInput, AnAbsentDeviceFailsNamingIt) {
  test_support::ManualClock clock;
  EvdevOperatorInput in(clock);
  EvdevInputConfig c = footSwitch();
  std::strcpy(c.path.data(), "/dev/input/by-id/no-such-foot-switch");
  char err[256] = {};
  EXPECT_FALSE(in.open(c, err, sizeof err));
  EXPECT_NE(std::strstr(err, "operator input /dev/input/by-id/no-such-foot-switch: No such file"), nullptr) << err;
}
