// hal::OperatorInput on a Linux evdev device (/dev/input/eventN or a
// /dev/input/by-id path): the dentist's foot switch or keypad. Key presses
// (EV_KEY, value 1) of configured codes become procedure events; one code may
// be the dead-man (held = pressed). Reads struct input_event records without
// blocking; events wait in a small queue until poll() takes them, one per
// call. A device that vanishes (ENODEV) is reported as a transport error and
// re-opened at most every reopen_interval_ns. No heap; no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/hal/clock.h"
#include "dentibot/hal/operator_input.h"

namespace dentibot::drivers {

struct KeyBinding {
  std::uint16_t code = 0;  // KEY_* / BTN_* (linux/input-event-codes.h)
  hal::OperatorEvent event = hal::OperatorEvent::kNone;
};

struct EvdevInputConfig {
  std::array<char, 192> path{};
  std::array<KeyBinding, 12> keys{};
  std::size_t key_count = 0;
  std::uint16_t dead_man_code = 0;  // 0: none
  hal::TimeNs reopen_interval_ns = 500'000'000;
};

// "KEY_F1", "BTN_0", "KEY_SPACE", ... or a decimal code; false when unknown.
bool parseKeyName(const char* name, std::uint16_t& code);
const char* keyName(std::uint16_t code);  // "KEY_F1", or nullptr

class EvdevOperatorInput final : public hal::OperatorInput {
 public:
  explicit EvdevOperatorInput(const hal::Clock& clock) : clock_(clock) {}
  ~EvdevOperatorInput() override;
  EvdevOperatorInput(const EvdevOperatorInput&) = delete;
  EvdevOperatorInput& operator=(const EvdevOperatorInput&) = delete;

  bool open(const EvdevInputConfig& config, char* error, std::size_t capacity);
  void adopt(int fd, const EvdevInputConfig& config);  // any fd carrying input_event records
  bool poll(hal::OperatorInputSample& sample) override;
  bool isOpen() const { return fd_ >= 0; }
  std::uint32_t unboundPresses() const { return unbound_; }

 private:
  void drain();
  void closeFd();

  const hal::Clock& clock_;
  EvdevInputConfig cfg_;
  int fd_ = -1;
  bool reopenable_ = false;
  hal::TimeNs next_reopen_ns_ = 0;
  std::array<hal::OperatorEvent, 8> queue_{};
  std::size_t head_ = 0, count_ = 0;
  std::array<std::uint8_t, 64> partial_{};  // a record split across reads (pipes)
  std::size_t partial_len_ = 0;
  bool dead_man_ = false;
  hal::TimeNs last_event_ns_ = 0;
  std::uint32_t sequence_ = 0, errors_ = 0, dropped_ = 0, unbound_ = 0;
  hal::DeviceStatus status_ = hal::DeviceStatus::kNotStarted;
};

}  // namespace dentibot::drivers
