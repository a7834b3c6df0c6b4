// hal::AdcChannels on a Linux IIO ADC (the PTM's six string pots).
// The device is found under a sysfs root (normally /sys/bus/iio/devices)
// by index ("3", "iio:device3") or by its name file ("ads1015"); channels
// are the configured in_voltageN. Scale (mV per count, in_voltage_scale or
// in_voltageN_scale, which must agree across the channels) and offset are
// read at open().
//   polled    each read() reads in_voltageN_raw of every channel (one
//             conversion each on most drivers: simple, slow on I2C parts);
//   buffered  the scan elements are enabled, the buffer switched on, and
//             read() takes the latest whole scan from /dev/iio:deviceN
//             (non-blocking), laid out by scan_elements/*_index and _type.
//             A read that finds the buffer full (buffer_length scans or
//             more waiting) delivers nothing: the kernel drops new scans
//             into a full buffer, so the newest one waiting may be as old
//             as the last read (seconds, after a pause); the scans are
//             discarded, counted, and the next read takes fresh ones. Size
//             buffer_length above the scans one controller tick brings.
// Every sample is stamped on the executive's clock when read. No heap after
// open(); no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/hal/adc_channels.h"
#include "dentibot/hal/clock.h"

namespace dentibot::drivers {

// One scan element's type, e.g. "le:s12/16>>4" (IIO sysfs ABI).
struct IioScanType {
  bool big_endian = false;
  bool is_signed = false;
  int bits = 0;          // real bits
  int storage_bits = 0;  // 8, 16, 32 or 64
  int shift = 0;
  int repeat = 1;
};
bool parseIioScanType(const char* text, IioScanType& type);
// The value of one element stored at p (storage_bits / 8 bytes).
std::int64_t decodeIioElement(const IioScanType& type, const std::uint8_t* p);

struct IioAdcConfig {
  std::array<char, 192> sysfs_root{};  // empty: /sys/bus/iio/devices
  std::array<char, 192> dev_root{};    // empty: /dev (the buffered char device)
  std::array<char, 64> device{};       // index or name
  std::array<int, hal::kAdcChannels> channels{0, 1, 2, 3, 4, 5};
  bool buffered = false;
  int buffer_length = 16;              // scans
};
bool setIioText(std::array<char, 192>& field, const char* text);

class IioAdc final : public hal::AdcChannels {
 public:
  explicit IioAdc(const hal::Clock& clock) : clock_(clock) {}
  ~IioAdc() override;
  IioAdc(const IioAdc&) = delete;
  IioAdc& operator=(const IioAdc&) = delete;

  // False with a message naming the device, the file and the reason.
  bool open(const IioAdcConfig& config, char* error, std::size_t capacity);
  void close();
  bool read(hal::AdcSample& sample) override;

  const char* devicePath() const { return device_dir_.data(); }
  double voltsPerCount() const { return volts_per_count_; }
  std::int32_t offset() const { return offset_; }
  // Buffered: reads that found the buffer full and discarded it.
  std::uint32_t fullBuffers() const { return full_buffers_; }

 private:
  bool readPolled(hal::AdcSample& sample);
  bool readBuffered(hal::AdcSample& sample);

  const hal::Clock& clock_;
  IioAdcConfig cfg_;
  std::array<char, 256> device_dir_{};
  std::array<int, hal::kAdcChannels> raw_fd_{-1, -1, -1, -1, -1, -1};
  int buffer_fd_ = -1;
  double volts_per_count_ = 0.0;
  std::int32_t offset_ = 0;
  // Buffered layout.
  std::array<IioScanType, hal::kAdcChannels> type_{};
  std::array<std::size_t, hal::kAdcChannels> byte_offset_{};
  std::size_t scan_bytes_ = 0;
  std::array<std::uint8_t, 512> scan_buf_{};
  std::size_t scan_fill_ = 0;
  std::array<std::int32_t, hal::kAdcChannels> last_counts_{};
  bool have_scan_ = false;
  std::uint32_t full_buffers_ = 0;
  bool have_scan_delivered_ = false;
  hal::TimeNs last_stamp_ = 0;
  std::uint32_t sequence_ = 0, errors_ = 0;
};

}  // namespace dentibot::drivers
