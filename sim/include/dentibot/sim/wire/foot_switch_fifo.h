// The foot switch of the wire-level bench: Linux `struct input_event`
// records (EV_KEY press and release, each followed by EV_SYN) written into a
// FIFO that the robot's evdev transport reads as it reads
// /dev/input/eventN. The plant keeps the FIFO open for writing so that the
// reader never sees an end of file while the switch is "plugged in".
#pragma once

#include <cstddef>
#include <cstdint>

namespace dentibot::sim::wire {

class FootSwitchFifo {
 public:
  FootSwitchFifo() = default;
  FootSwitchFifo(const FootSwitchFifo&) = delete;
  FootSwitchFifo& operator=(const FootSwitchFifo&) = delete;
  ~FootSwitchFifo();

  bool open(const char* path, char* why, std::size_t why_size);
  // One press and release of the key (a Linux key code, KEY_A = 30, ...).
  bool press(std::uint16_t key_code);
  // The device goes away (fault seam): the FIFO is closed and removed.
  void unplug();
  std::uint32_t presses() const { return presses_; }

 private:
  int fd_ = -1;
  char path_[256] = {};
  std::uint32_t presses_ = 0;
};

}  // namespace dentibot::sim::wire
