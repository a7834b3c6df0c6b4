// The string pots' ADC as the Linux IIO interface the robot's IIO transport
// reads: the sysfs tree ROOT/iio:device0/{name, in_voltage_scale,
// in_voltage_offset, in_voltageN_raw, scan_elements/, buffer/} and the
// buffered character device DEV/iio:device0, a FIFO here.
//   buffered (what the bench uses): every conversion is one 12-byte scan
//     (six le:u12/16>>0 elements, index order) written whole into the FIFO
//     (a write under PIPE_BUF is atomic); with buffer/length scans waiting
//     the new scan is dropped, as the kernel drops it into a full buffer;
//   polled: the raw files are rewritten in place at a fixed width. A
//     regular file cannot be rewritten atomically for a concurrent reader
//     (the kernel's sysfs files are produced per read), so a polled reader
//     may see a number torn between two conversions: served for bring-up
//     checks, not for a run.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace dentibot::sim::wire {

class IioTreeWriter {
 public:
  static constexpr std::size_t kChannels = 6;

  IioTreeWriter() = default;
  IioTreeWriter(const IioTreeWriter&) = delete;
  IioTreeWriter& operator=(const IioTreeWriter&) = delete;
  ~IioTreeWriter();

  // Creates ROOT/iio:device0 (and ROOT) with the device's name and its
  // scale in mV per count, as the kernel publishes them.
  bool create(const char* root, const char* device_name, double millivolts_per_count, char* why, std::size_t why_size);
  // The buffered device as well: DEV/iio:device0 (a FIFO) and the scan
  // element and buffer attributes the transport writes and reads.
  bool createBuffer(const char* dev_root, char* why, std::size_t why_size);
  // One conversion's counts; false (errno kept) when a file cannot be written.
  bool write(const std::array<std::int32_t, kChannels>& counts);
  // Fault seam: the files stop changing (a stalled ADC driver).
  void setFrozen(bool frozen) { frozen_ = frozen; }
  const char* deviceDir() const { return dir_; }
  std::uint64_t scansDropped() const { return scans_dropped_; }

 private:
  std::array<int, kChannels> raw_fd_{-1, -1, -1, -1, -1, -1};
  int buffer_fd_ = -1;
  char buffer_path_[256] = {};
  std::uint64_t scans_dropped_ = 0;
  std::uint64_t writes_ = 0;
  int length_ = 16;  // scans the buffer holds (buffer/length)
  char dir_[256] = {};
  bool frozen_ = false;
};

}  // namespace dentibot::sim::wire
