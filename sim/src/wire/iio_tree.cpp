#include "dentibot/sim/wire/iio_tree.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::sim::wire {

namespace {

bool makeDir(const char* path) { return ::mkdir(path, 0755) == 0 || errno == EEXIST; }

// mkdir -p of a path of at most 255 characters.
bool makeDirs(const char* path) {
  char partial[256];
  const std::size_t n = std::strlen(path);
  if (n >= sizeof partial) return false;
  for (std::size_t i = 1; i <= n; ++i) {
    if (path[i] == '/' || path[i] == '\0') {
      std::memcpy(partial, path, i);
      partial[i] = '\0';
      if (!makeDir(partial)) return false;
    }
  }
  return true;
}

bool writeWhole(const char* path, const char* text) {
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const std::size_t n = std::strlen(text);
  const bool ok = ::write(fd, text, n) == static_cast<ssize_t>(n);
  return ::close(fd) == 0 && ok;
}

}  // namespace

IioTreeWriter::~IioTreeWriter() {
  for (int fd : raw_fd_) {
    if (fd >= 0) ::close(fd);
  }
  if (buffer_fd_ >= 0) {
    ::close(buffer_fd_);
    ::unlink(buffer_path_);
  }
}

bool IioTreeWriter::createBuffer(const char* dev_root, char* why, std::size_t why_size) {
  char path[320];
  bool ok = makeDirs(dev_root);
  std::snprintf(path, sizeof path, "%s/scan_elements", dir_);
  ok = ok && makeDir(path);
  std::snprintf(path, sizeof path, "%s/buffer", dir_);
  ok = ok && makeDir(path);
  for (std::size_t i = 0; ok && i < kChannels; ++i) {
    char text[16];
    std::snprintf(path, sizeof path, "%s/scan_elements/in_voltage%zu_en", dir_, i);
    ok = writeWhole(path, "0\n");
    std::snprintf(path, sizeof path, "%s/scan_elements/in_voltage%zu_index", dir_, i);
    std::snprintf(text, sizeof text, "%zu\n", i);
    ok = ok && writeWhole(path, text);
    std::snprintf(path, sizeof path, "%s/scan_elements/in_voltage%zu_type", dir_, i);
    ok = ok && writeWhole(path, "le:u12/16>>0\n");
  }
  std::snprintf(path, sizeof path, "%s/buffer/length", dir_);
  ok = ok && writeWhole(path, "16\n");
  std::snprintf(path, sizeof path, "%s/buffer/enable", dir_);
  ok = ok && writeWhole(path, "0\n");
  const char* base = std::strrchr(dir_, '/');
  const int w = std::snprintf(buffer_path_, sizeof buffer_path_, "%s/%s", dev_root, base != nullptr ? base + 1 : dir_);
  if (w < 0 || static_cast<std::size_t>(w) >= sizeof buffer_path_) {
    std::snprintf(why, why_size, "IIO buffer in %s: path too long", dev_root);
    return false;
  }
  (void)::unlink(buffer_path_);
  ok = ok && ::mkfifo(buffer_path_, 0600) == 0;
  if (ok) {
    buffer_fd_ = ::open(buffer_path_, O_RDWR | O_NONBLOCK | O_CLOEXEC);  // never an end of file for the reader
    ok = buffer_fd_ >= 0;
  }
  if (!ok) {
    std::snprintf(why, why_size, "IIO buffer %s: %s", buffer_path_, std::strerror(errno));
    return false;
  }
  return true;
}

bool IioTreeWriter::create(const char* root, const char* device_name, double millivolts_per_count, char* why,
                           std::size_t why_size) {
  const int n = std::snprintf(dir_, sizeof dir_, "%s/iio:device0", root);
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof dir_ - 32) {
    std::snprintf(why, why_size, "%s: path too long", root);
    return false;
  }
  char path[320];
  char text[64];
  bool ok = makeDirs(dir_);
  std::snprintf(path, sizeof path, "%s/name", dir_);
  std::snprintf(text, sizeof text, "%s\n", device_name);
  ok = ok && writeWhole(path, text);
  std::snprintf(path, sizeof path, "%s/in_voltage_scale", dir_);
  std::snprintf(text, sizeof text, "%.9f\n", millivolts_per_count);
  ok = ok && writeWhole(path, text);
  std::snprintf(path, sizeof path, "%s/in_voltage_offset", dir_);
  ok = ok && writeWhole(path, "0\n");
  for (std::size_t i = 0; ok && i < kChannels; ++i) {
    std::snprintf(path, sizeof path, "%s/in_voltage%zu_raw", dir_, i);
    raw_fd_[i] = ::open(path, O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ok = raw_fd_[i] >= 0;
  }
  if (!ok) {
    std::snprintf(why, why_size, "IIO tree %s: %s", dir_, std::strerror(errno));
    return false;
  }
  return write(std::array<std::int32_t, kChannels>{});
}

bool IioTreeWriter::write(const std::array<std::int32_t, kChannels>& counts) {
  if (frozen_) return true;
  if (buffer_fd_ >= 0) {
    std::uint8_t scan[2 * kChannels];
    for (std::size_t i = 0; i < kChannels; ++i) {
      const auto v = static_cast<std::uint16_t>(counts[i] < 0 ? 0 : counts[i] > 4095 ? 4095 : counts[i]);
      scan[2 * i] = static_cast<std::uint8_t>(v & 0xFF);
      scan[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
    }
    // The buffer holds buffer/length scans, as the kernel's does (the
    // reader sets it): a full buffer takes no more, the new scan is lost.
    if (writes_++ % 1000 == 0) {
      char path[320], text[32] = {};
      std::snprintf(path, sizeof path, "%s/buffer/length", dir_);
      const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
      if (fd >= 0) {
        if (::read(fd, text, sizeof text - 1) > 0) length_ = std::atoi(text);
        ::close(fd);
      }
    }
    int waiting = 0;
    if (length_ > 0 && ::ioctl(buffer_fd_, FIONREAD, &waiting) == 0 && waiting / static_cast<int>(sizeof scan) >= length_) {
      ++scans_dropped_;
    } else {
      const ssize_t n = ::write(buffer_fd_, scan, sizeof scan);
      if (n < 0 && errno != EAGAIN) return false;
      if (n < 0) ++scans_dropped_;
    }
  }
  for (std::size_t i = 0; i < kChannels; ++i) {
    char text[16];
    // Fixed width: the file's length never changes, so no reader sees a
    // shorter number with the tail of a longer one.
    const int n = std::snprintf(text, sizeof text, "%11d\n", static_cast<int>(counts[i]));
    if (n != 12 || ::pwrite(raw_fd_[i], text, 12, 0) != 12) return false;
  }
  return true;
}

}  // namespace dentibot::sim::wire
