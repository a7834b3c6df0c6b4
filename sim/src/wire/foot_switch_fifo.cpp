#include "dentibot/sim/wire/foot_switch_fifo.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/input.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace dentibot::sim::wire {

FootSwitchFifo::~FootSwitchFifo() { unplug(); }

bool FootSwitchFifo::open(const char* path, char* why, std::size_t why_size) {
  std::snprintf(path_, sizeof path_, "%s", path);
  struct stat st {};
  if (::stat(path, &st) == 0 && !S_ISFIFO(st.st_mode)) {
    std::snprintf(why, why_size, "foot switch %s: exists and is not a FIFO", path);
    return false;
  }
  if (::mkfifo(path, 0600) != 0 && errno != EEXIST) {
    std::snprintf(why, why_size, "foot switch %s: %s", path, std::strerror(errno));
    return false;
  }
  // Read-write: the open does not wait for a reader, and the FIFO stays
  // open when the reader comes and goes.
  fd_ = ::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    std::snprintf(why, why_size, "foot switch %s: %s", path, std::strerror(errno));
    return false;
  }
  return true;
}

bool FootSwitchFifo::press(std::uint16_t key_code) {
  if (fd_ < 0) return false;
  input_event ev[4] = {};
  timeval now{};
  ::gettimeofday(&now, nullptr);
  for (input_event& e : ev) {
    e.input_event_sec = now.tv_sec;
    e.input_event_usec = now.tv_usec;
  }
  ev[0].type = EV_KEY;
  ev[0].code = key_code;
  ev[0].value = 1;
  ev[1].type = EV_SYN;
  ev[1].code = SYN_REPORT;
  ev[2].type = EV_KEY;
  ev[2].code = key_code;
  ev[2].value = 0;
  ev[3].type = EV_SYN;
  ev[3].code = SYN_REPORT;
  const ssize_t n = ::write(fd_, ev, sizeof ev);
  if (n != static_cast<ssize_t>(sizeof ev)) return false;
  ++presses_;
  return true;
}

void FootSwitchFifo::unplug() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(path_);
  }
  fd_ = -1;
}

}  // namespace dentibot::sim::wire
