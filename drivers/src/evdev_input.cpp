#include "dentibot/drivers/evdev_input.h"

#include <fcntl.h>
#include <linux/input.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::drivers {

namespace {

struct NamedKey {
  const char* name;
  std::uint16_t code;
};
constexpr NamedKey kKeys[] = {
    {"KEY_ESC", KEY_ESC},     {"KEY_ENTER", KEY_ENTER}, {"KEY_SPACE", KEY_SPACE}, {"KEY_TAB", KEY_TAB},
    {"KEY_A", KEY_A},         {"KEY_B", KEY_B},         {"KEY_C", KEY_C},         {"KEY_D", KEY_D},
    {"KEY_E", KEY_E},         {"KEY_F", KEY_F},         {"KEY_R", KEY_R},         {"KEY_S", KEY_S},
    {"KEY_1", KEY_1},         {"KEY_2", KEY_2},         {"KEY_3", KEY_3},         {"KEY_4", KEY_4},
    {"KEY_5", KEY_5},         {"KEY_6", KEY_6},         {"KEY_F1", KEY_F1},       {"KEY_F2", KEY_F2},
    {"KEY_F3", KEY_F3},       {"KEY_F4", KEY_F4},       {"KEY_F5", KEY_F5},       {"KEY_F6", KEY_F6},
    {"KEY_F7", KEY_F7},       {"KEY_F8", KEY_F8},       {"KEY_F9", KEY_F9},       {"KEY_F10", KEY_F10},
    {"KEY_LEFT", KEY_LEFT},   {"KEY_RIGHT", KEY_RIGHT}, {"KEY_UP", KEY_UP},       {"KEY_DOWN", KEY_DOWN},
    {"BTN_0", BTN_0},         {"BTN_1", BTN_1},         {"BTN_2", BTN_2},         {"BTN_3", BTN_3},
    {"BTN_4", BTN_4},         {"BTN_5", BTN_5},         {"BTN_LEFT", BTN_LEFT},   {"BTN_RIGHT", BTN_RIGHT},
    {"BTN_MIDDLE", BTN_MIDDLE},
};

}  // namespace

bool parseKeyName(const char* name, std::uint16_t& code) {
  for (const NamedKey& k : kKeys) {
    if (std::strcmp(k.name, name) == 0) {
      code = k.code;
      return true;
    }
  }
  if (*name < '0' || *name > '9') return false;
  char* end = nullptr;
  const long v = std::strtol(name, &end, 10);
  if (*end != '\0' || v <= 0 || v > KEY_MAX) return false;
  code = static_cast<std::uint16_t>(v);
  return true;
}

const char* keyName(std::uint16_t code) {
  for (const NamedKey& k : kKeys)
    if (k.code == code) return k.name;
  return nullptr;
}

EvdevOperatorInput::~EvdevOperatorInput() { closeFd(); }

void EvdevOperatorInput::closeFd() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  partial_len_ = 0;
}

bool EvdevOperatorInput::open(const EvdevInputConfig& config, char* error, std::size_t capacity) {
  closeFd();
  cfg_ = config;
  cfg_.path.back() = '\0';
  reopenable_ = true;
  fd_ = ::open(cfg_.path.data(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    if (error != nullptr && capacity > 0)
      std::snprintf(error, capacity, "operator input %s: %s", cfg_.path.data(), std::strerror(errno));
    status_ = hal::DeviceStatus::kTransportError;
    return false;
  }
  status_ = hal::DeviceStatus::kOk;
  return true;
}

void EvdevOperatorInput::adopt(int fd, const EvdevInputConfig& config) {
  closeFd();
  cfg_ = config;
  reopenable_ = false;
  fd_ = fd;
  const int flags = fcntl(fd_, F_GETFL, 0);
  if (flags >= 0) (void)fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
  status_ = hal::DeviceStatus::kOk;
}

void EvdevOperatorInput::drain() {
  const hal::TimeNs now = clock_.now();
  if (fd_ < 0) {
    if (!reopenable_ || now < next_reopen_ns_) return;
    next_reopen_ns_ = now + cfg_.reopen_interval_ns;
    fd_ = ::open(cfg_.path.data(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return;
    status_ = hal::DeviceStatus::kOk;
  }
  constexpr std::size_t kRecord = sizeof(input_event);
  static_assert(kRecord <= 64);
  for (int reads = 0; reads < 16; ++reads) {
    std::uint8_t buf[kRecord * 8];
    std::memcpy(buf, partial_.data(), partial_len_);
    const ssize_t n = ::read(fd_, buf + partial_len_, sizeof buf - partial_len_);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) return;
      ++errors_;  // ENODEV: unplugged
      status_ = hal::DeviceStatus::kTransportError;
      closeFd();
      next_reopen_ns_ = now + cfg_.reopen_interval_ns;
      return;
    }
    if (n == 0) {  // the writer of a pipe closed: the device is gone
      ++errors_;
      status_ = hal::DeviceStatus::kTransportError;
      closeFd();
      next_reopen_ns_ = now + cfg_.reopen_interval_ns;
      return;
    }
    const std::size_t total = partial_len_ + static_cast<std::size_t>(n);
    std::size_t off = 0;
    for (; off + kRecord <= total; off += kRecord) {
      input_event ev{};
      std::memcpy(&ev, buf + off, kRecord);
      ++sequence_;
      last_event_ns_ = now;
      if (ev.type != EV_KEY) continue;
      if (cfg_.dead_man_code != 0 && ev.code == cfg_.dead_man_code) {
        if (ev.value == 0 || ev.value == 1) dead_man_ = ev.value == 1;
        continue;
      }
      if (ev.value != 1) continue;  // presses only; releases and auto-repeat ignored
      hal::OperatorEvent mapped = hal::OperatorEvent::kNone;
      for (std::size_t k = 0; k < cfg_.key_count && k < cfg_.keys.size(); ++k)
        if (cfg_.keys[k].code == ev.code) mapped = cfg_.keys[k].event;
      if (mapped == hal::OperatorEvent::kNone) {
        ++unbound_;
        continue;
      }
      if (count_ == queue_.size()) {
        ++dropped_;
        continue;
      }
      queue_[(head_ + count_) % queue_.size()] = mapped;
      ++count_;
    }
    partial_len_ = total - off;
    std::memcpy(partial_.data(), buf + off, partial_len_);
  }
}

bool EvdevOperatorInput::poll(hal::OperatorInputSample& s) {
  drain();
  s.event = hal::OperatorEvent::kNone;
  if (count_ > 0) {
    s.event = queue_[head_];
    head_ = (head_ + 1) % queue_.size();
    --count_;
  }
  s.dead_man_pressed = dead_man_ && fd_ >= 0;
  s.health.status = status_;
  s.health.stamp_ns = last_event_ns_;
  s.health.sequence = sequence_;
  s.health.error_count = errors_;
  s.health.dropped = dropped_;
  return status_ == hal::DeviceStatus::kOk;
}

}  // namespace dentibot::drivers
