#include "dentibot/drivers/iio_adc.h"

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::drivers {

namespace {

// snprintf into a path buffer; false when it did not fit.
__attribute__((format(printf, 3, 4))) bool pathf(char* out, std::size_t cap, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(out, cap, fmt, ap);
  va_end(ap);
  return n >= 0 && static_cast<std::size_t>(n) < cap;
}

constexpr const char* kDefaultSysfs = "/sys/bus/iio/devices";
constexpr const char* kDefaultDev = "/dev";

// Reads a small attribute file; trailing whitespace removed.
bool readAttr(const char* path, char* out, std::size_t cap, int& err) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    err = errno;
    return false;
  }
  const ssize_t n = ::read(fd, out, cap - 1);
  err = errno;
  ::close(fd);
  if (n < 0) return false;
  std::size_t len = static_cast<std::size_t>(n);
  while (len > 0 && (out[len - 1] == '\n' || out[len - 1] == ' ' || out[len - 1] == '\t')) --len;
  out[len] = '\0';
  return true;
}

bool writeAttr(const char* path, const char* value, int& err) {
  const int fd = ::open(path, O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    err = errno;
    return false;
  }
  const std::size_t n = std::strlen(value);
  const ssize_t w = ::write(fd, value, n);
  err = errno;
  const bool closed = ::close(fd) == 0;
  if (!closed && w >= 0) err = errno;
  return w == static_cast<ssize_t>(n) && closed;
}

bool parseLong(const char* s, long& v) {
  if (*s == '\0') return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtol(s, &end, 10);
  return errno == 0 && end != s && *end == '\0';
}

bool parseFinite(const char* s, double& v) {
  if (*s == '\0') return false;
  char* end = nullptr;
  v = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(v);
}

bool allDigits(const char* s) {
  if (*s == '\0') return false;
  for (; *s != '\0'; ++s)
    if (*s < '0' || *s > '9') return false;
  return true;
}

void say(char* error, std::size_t cap, const char* fmt, const char* a, const char* b, int err) {
  if (error == nullptr || cap == 0) return;
  if (err != 0) {
    std::snprintf(error, cap, "IIO ADC: %s%s: %s", a, b, std::strerror(err));
  } else {
    std::snprintf(error, cap, "IIO ADC: %s%s%s", a, b, fmt);
  }
}

}  // namespace

bool setIioText(std::array<char, 192>& field, const char* text) {
  const std::size_t n = std::strlen(text);
  if (n >= field.size()) return false;
  std::memcpy(field.data(), text, n + 1);
  return true;
}

bool parseIioScanType(const char* t, IioScanType& type) {
  IioScanType r;
  if (std::strncmp(t, "le:", 3) == 0) {
    r.big_endian = false;
  } else if (std::strncmp(t, "be:", 3) == 0) {
    r.big_endian = true;
  } else {
    return false;
  }
  t += 3;
  if (*t == 's' || *t == 'S') {
    r.is_signed = true;
  } else if (*t == 'u' || *t == 'U') {
    r.is_signed = false;
  } else {
    return false;
  }
  ++t;
  char* end = nullptr;
  const long bits = std::strtol(t, &end, 10);
  if (end == t || *end != '/') return false;
  t = end + 1;
  const long storage = std::strtol(t, &end, 10);
  if (end == t) return false;
  t = end;
  long repeat = 1;
  if (*t == 'X') {
    repeat = std::strtol(t + 1, &end, 10);
    if (end == t + 1) return false;
    t = end;
  }
  if (std::strncmp(t, ">>", 2) != 0) return false;
  t += 2;
  const long shift = std::strtol(t, &end, 10);
  if (end == t || (*end != '\0' && *end != '\n')) return false;
  if (storage != 8 && storage != 16 && storage != 32 && storage != 64) return false;
  if (bits <= 0 || bits > storage || shift < 0 || shift + bits > storage || repeat < 1 || repeat > 8) return false;
  r.bits = static_cast<int>(bits);
  r.storage_bits = static_cast<int>(storage);
  r.shift = static_cast<int>(shift);
  r.repeat = static_cast<int>(repeat);
  type = r;
  return true;
}

std::int64_t decodeIioElement(const IioScanType& type, const std::uint8_t* p) {
  const int bytes = type.storage_bits / 8;
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    const std::uint8_t b = type.big_endian ? p[i] : p[bytes - 1 - i];
    v = (v << 8) | b;
  }
  v >>= type.shift;
  const std::uint64_t mask = type.bits >= 64 ? ~0ULL : ((1ULL << type.bits) - 1);
  v &= mask;
  if (type.is_signed && type.bits < 64 && (v & (1ULL << (type.bits - 1))) != 0) v |= ~mask;
  return static_cast<std::int64_t>(v);
}

IioAdc::~IioAdc() { close(); }

void IioAdc::close() {
  for (int& fd : raw_fd_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  if (buffer_fd_ >= 0) {
    ::close(buffer_fd_);
    buffer_fd_ = -1;
    char path[320];
    int err = 0;
    (void)pathf(path, sizeof path, "%s/buffer/enable", device_dir_.data());
    (void)writeAttr(path, "0", err);  // best effort: the device may be gone
  }
}

bool IioAdc::open(const IioAdcConfig& config, char* error, std::size_t capacity) {
  close();
  cfg_ = config;
  have_scan_ = false;
  have_scan_delivered_ = false;
  full_buffers_ = 0;
  const char* root = cfg_.sysfs_root[0] != '\0' ? cfg_.sysfs_root.data() : kDefaultSysfs;
  const char* dev = cfg_.device.data();
  char attr[320], text[128];
  int err = 0;
  // Resolve the device directory.
  if (allDigits(dev)) {
    (void)pathf(device_dir_.data(), device_dir_.size(), "%s/iio:device%s", root, dev);
  } else if (std::strncmp(dev, "iio:device", 10) == 0) {
    (void)pathf(device_dir_.data(), device_dir_.size(), "%s/%s", root, dev);
  } else {
    DIR* d = ::opendir(root);
    if (d == nullptr) {
      say(error, capacity, "", root, "", errno);
      return false;
    }
    bool found = false;
    while (const dirent* e = ::readdir(d)) {
      if (std::strncmp(e->d_name, "iio:device", 10) != 0) continue;
      (void)pathf(attr, sizeof attr, "%s/%s/name", root, e->d_name);
      if (readAttr(attr, text, sizeof text, err) && std::strcmp(text, dev) == 0) {
        (void)pathf(device_dir_.data(), device_dir_.size(), "%s/%s", root, e->d_name);
        found = true;
        break;
      }
    }
    ::closedir(d);
    if (!found) {
      say(error, capacity, "", "no device named ", dev, ENODEV);
      return false;
    }
  }
  // Scale (mV per count) and offset: shared, or per channel and equal.
  double scale_mv = -1.0;
  long offset = 0;
  for (std::size_t i = 0; i < cfg_.channels.size(); ++i) {
    const int ch = cfg_.channels[i];
    double s = 0;
    (void)pathf(attr, sizeof attr, "%s/in_voltage%d_scale", device_dir_.data(), ch);
    if (!readAttr(attr, text, sizeof text, err)) {
      (void)pathf(attr, sizeof attr, "%s/in_voltage_scale", device_dir_.data());
      if (!readAttr(attr, text, sizeof text, err)) {
        say(error, capacity, "", attr, "", err);
        return false;
      }
    }
    if (!parseFinite(text, s) || s <= 0) {
      say(error, capacity, ": not a positive number", attr, "", 0);
      return false;
    }
    if (scale_mv >= 0 && std::fabs(s - scale_mv) > 1e-12 * scale_mv) {
      say(error, capacity, ": channels have different scales", device_dir_.data(), "", 0);
      return false;
    }
    scale_mv = s;
    (void)pathf(attr, sizeof attr, "%s/in_voltage%d_offset", device_dir_.data(), ch);
    if (!readAttr(attr, text, sizeof text, err)) {
      (void)pathf(attr, sizeof attr, "%s/in_voltage_offset", device_dir_.data());
      if (!readAttr(attr, text, sizeof text, err)) std::snprintf(text, sizeof text, "0");
    }
    long o = 0;
    if (!parseLong(text, o) || o < -1000000 || o > 1000000) {
      say(error, capacity, ": not an integer offset", attr, "", 0);
      return false;
    }
    if (i > 0 && o != offset) {
      say(error, capacity, ": channels have different offsets", device_dir_.data(), "", 0);
      return false;
    }
    offset = o;
  }
  volts_per_count_ = scale_mv * 1e-3;
  offset_ = static_cast<std::int32_t>(offset);

  if (!cfg_.buffered) {
    for (std::size_t i = 0; i < cfg_.channels.size(); ++i) {
      (void)pathf(attr, sizeof attr, "%s/in_voltage%d_raw", device_dir_.data(), cfg_.channels[i]);
      raw_fd_[i] = ::open(attr, O_RDONLY | O_CLOEXEC);
      if (raw_fd_[i] < 0) {
        say(error, capacity, "", attr, "", errno);
        close();
        return false;
      }
    }
    return true;
  }
  // Buffered: enable exactly our channels, lay out the scan, switch on.
  struct Element {
    int index;
    int slot;  // which of our channels, -1: another enabled element
    IioScanType type;
  };
  std::array<Element, hal::kAdcChannels> el{};
  for (std::size_t i = 0; i < cfg_.channels.size(); ++i) {
    const int ch = cfg_.channels[i];
    (void)pathf(attr, sizeof attr, "%s/scan_elements/in_voltage%d_en", device_dir_.data(), ch);
    if (!writeAttr(attr, "1", err)) {
      say(error, capacity, "", attr, "", err);
      return false;
    }
    (void)pathf(attr, sizeof attr, "%s/scan_elements/in_voltage%d_index", device_dir_.data(), ch);
    long idx = 0;
    if (!readAttr(attr, text, sizeof text, err) || !parseLong(text, idx) || idx < 0) {
      say(error, capacity, err != 0 ? "" : ": not an index", attr, "", err);
      return false;
    }
    (void)pathf(attr, sizeof attr, "%s/scan_elements/in_voltage%d_type", device_dir_.data(), ch);
    IioScanType t;
    if (!readAttr(attr, text, sizeof text, err) || !parseIioScanType(text, t) || t.repeat != 1) {
      say(error, capacity, err != 0 ? "" : ": unreadable scan type", attr, "", err);
      return false;
    }
    el[i] = Element{static_cast<int>(idx), static_cast<int>(i), t};
  }
  // Elements in index order, each aligned to its own storage size.
  for (std::size_t a = 0; a < el.size(); ++a)
    for (std::size_t b = a + 1; b < el.size(); ++b)
      if (el[b].index < el[a].index) {
        const Element tmp = el[a];
        el[a] = el[b];
        el[b] = tmp;
      }
  std::size_t off = 0, max_align = 1;
  for (const Element& e : el) {
    const std::size_t bytes = static_cast<std::size_t>(e.type.storage_bits / 8);
    off = (off + bytes - 1) / bytes * bytes;
    byte_offset_[static_cast<std::size_t>(e.slot)] = off;
    type_[static_cast<std::size_t>(e.slot)] = e.type;
    off += bytes;
    if (bytes > max_align) max_align = bytes;
  }
  scan_bytes_ = (off + max_align - 1) / max_align * max_align;
  if (scan_bytes_ > scan_buf_.size() / 2) {
    say(error, capacity, ": scan too large", device_dir_.data(), "", 0);
    return false;
  }
  char value[24];
  (void)pathf(value, sizeof value, "%d", cfg_.buffer_length);
  (void)pathf(attr, sizeof attr, "%s/buffer/length", device_dir_.data());
  if (!writeAttr(attr, value, err)) {
    say(error, capacity, "", attr, "", err);
    return false;
  }
  const char* dev_root = cfg_.dev_root[0] != '\0' ? cfg_.dev_root.data() : kDefaultDev;
  const char* base = std::strrchr(device_dir_.data(), '/');
  (void)pathf(attr, sizeof attr, "%s/%s", dev_root, base != nullptr ? base + 1 : device_dir_.data());
  buffer_fd_ = ::open(attr, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (buffer_fd_ < 0) {
    say(error, capacity, "", attr, "", errno);
    return false;
  }
  (void)pathf(attr, sizeof attr, "%s/buffer/enable", device_dir_.data());
  if (!writeAttr(attr, "1", err)) {
    say(error, capacity, "", attr, "", err);
    ::close(buffer_fd_);
    buffer_fd_ = -1;
    return false;
  }
  return true;
}

bool IioAdc::read(hal::AdcSample& s) {
  s.volts_per_count = volts_per_count_;
  s.offset = offset_;
  return cfg_.buffered ? readBuffered(s) : readPolled(s);
}

bool IioAdc::readPolled(hal::AdcSample& s) {
  char text[32];
  for (std::size_t i = 0; i < raw_fd_.size(); ++i) {
    long v = 0;
    const ssize_t n = raw_fd_[i] >= 0 ? ::pread(raw_fd_[i], text, sizeof text - 1, 0) : -1;
    bool ok = n > 0;
    if (ok) {
      std::size_t len = static_cast<std::size_t>(n);
      while (len > 0 && (text[len - 1] == '\n' || text[len - 1] == ' ')) --len;
      text[len] = '\0';
      ok = parseLong(text, v) && v >= INT32_MIN && v <= INT32_MAX;
    }
    if (!ok) {
      ++errors_;
      s.health.status = n < 0 ? hal::DeviceStatus::kTransportError : hal::DeviceStatus::kInvalid;
      s.health.error_count = errors_;
      return false;
    }
    s.counts[i] = static_cast<std::int32_t>(v);
  }
  s.health.status = hal::DeviceStatus::kOk;
  s.health.stamp_ns = clock_.now();
  s.health.sequence = ++sequence_;
  s.health.error_count = errors_;
  return true;
}

bool IioAdc::readBuffered(hal::AdcSample& s) {
  bool fresh = false;
  std::size_t scans = 0;  // whole scans taken by this read
  for (;;) {
    const ssize_t n = ::read(buffer_fd_, scan_buf_.data() + scan_fill_, scan_buf_.size() - scan_fill_);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) {
        ++errors_;
        s.health.status = hal::DeviceStatus::kTransportError;
        s.health.error_count = errors_;
        return false;
      }
      break;
    }
    if (n == 0) break;  // a FIFO with no writer (tests): nothing more
    scan_fill_ += static_cast<std::size_t>(n);
    std::size_t whole = scan_fill_ / scan_bytes_;
    scans += whole;
    if (whole > 0) {
      const std::uint8_t* last = scan_buf_.data() + (whole - 1) * scan_bytes_;
      for (std::size_t i = 0; i < last_counts_.size(); ++i) {
        last_counts_[i] = static_cast<std::int32_t>(decodeIioElement(type_[i], last + byte_offset_[i]));
      }
      const std::size_t rest = scan_fill_ - whole * scan_bytes_;
      std::memmove(scan_buf_.data(), scan_buf_.data() + whole * scan_bytes_, rest);
      scan_fill_ = rest;
      fresh = true;
      have_scan_ = true;
    }
  }
  if (fresh && cfg_.buffer_length > 0 && scans >= static_cast<std::size_t>(cfg_.buffer_length)) {
    // A full buffer: new scans were dropped while nobody read, so what is
    // left is of unknown age. Discarded; the next read has fresh scans.
    ++full_buffers_;
    fresh = false;
    if (!have_scan_delivered_) have_scan_ = false;
  }
  if (fresh) {
    last_stamp_ = clock_.now();
    ++sequence_;
    have_scan_delivered_ = true;
  }
  s.counts = last_counts_;
  s.health.stamp_ns = last_stamp_;
  s.health.sequence = sequence_;
  s.health.error_count = errors_;
  s.health.status = !have_scan_ ? hal::DeviceStatus::kNotStarted : fresh ? hal::DeviceStatus::kOk : hal::DeviceStatus::kNoData;
  return fresh;
}

}  // namespace dentibot::drivers
