// The black-box file (docs/blackbox.md): a header — magic "DBBX", version,
// sizes, the tick period, the wall-clock start, the build identity, what
// recorded it, the configuration text (config_text.h), its CRC-32 — then
// one fixed-size TickRecord per tick, each with its own CRC-32.
//
// BlackBoxWriter is the sink the tap pushes into: a lock-free ring filled by
// the loop, drained by a writer thread at normal priority that encodes,
// writes and, every fsync period, makes the data durable. Records the ring
// could not take, and records the disk refused, are counted in dropped():
// the controller's supervisor reads it every tick.
//
// BlackBoxReader reads a file up to its last whole record (a file cut at
// any byte, by a power loss, is readable up to there), and reports records
// whose CRC fails and gaps in the tick sequence.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dentibot/firmware/blackbox/tick_record.h"
#include "dentibot/firmware/telemetry_ring.h"

namespace dentibot::firmware::blackbox {

constexpr std::uint16_t kFileVersionMajor = 1;
constexpr std::uint16_t kFileVersionMinor = 0;

struct FileHeader {
  std::uint16_t version_major = kFileVersionMajor;
  std::uint16_t version_minor = kFileVersionMinor;
  std::uint32_t record_size = 0;      // bytes per tick record
  std::int64_t period_ns = 0;         // the executive's tick
  std::int64_t wall_start_ns = 0;     // CLOCK_REALTIME when the file was opened
  std::string build;                  // build_identity.h
  std::string producer;               // what recorded it ("dentibot sim --canal A1 ...")
  std::string configuration;          // config_text.h
};

// CLOCK_REALTIME now, ns since the epoch (the header's start time).
std::int64_t wallClockNowNs();

// The header's bytes (magic, fields, CRC-32).
std::vector<std::uint8_t> encodeHeader(const FileHeader& header);

struct WriterConfig {
  double fsync_period_s = 1.0;   // data made durable at least this often (regular files)
  int rt_cpu = -1;               // the control loop's CPU, kept free of the writer
};

class BlackBoxWriter final : public hal::TelemetrySink {
 public:
  static constexpr std::size_t kRingCapacity = 4096;  // ticks: 4 s at 1 kHz, 41 s at 100 Hz
  using Ring = SpscRing<TickRecord, kRingCapacity>;

  BlackBoxWriter() = default;
  ~BlackBoxWriter() override { close(); }
  BlackBoxWriter(const BlackBoxWriter&) = delete;
  BlackBoxWriter& operator=(const BlackBoxWriter&) = delete;

  // Creates the file (never overwrites one: O_EXCL), writes and syncs the
  // header, starts the writer thread. false with `why` naming the path.
  bool open(const std::string& path, const FileHeader& header, const WriterConfig& config, std::string& why);
  // Adopts an open descriptor (a FIFO, a pipe): the same, without fsync
  // where the descriptor is not a regular file.
  bool openFd(int fd, const std::string& name, const FileHeader& header, const WriterConfig& config, std::string& why);
  // Drains the ring, writes, syncs and closes; blocks until the disk took it.
  void close();

  // hal::TelemetrySink: called by the tap at the end of each tick.
  bool push(const void* record, std::size_t size) override { return ring_->push(record, size); }
  // Ring overflows plus records the disk refused.
  std::uint64_t dropped() const override {
    return ring_->dropped() + write_lost_.load(std::memory_order_relaxed);
  }

  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  std::uint64_t ringDropped() const { return ring_->dropped(); }
  std::uint64_t writeLost() const { return write_lost_.load(std::memory_order_relaxed); }
  int lastErrno() const { return last_errno_.load(std::memory_order_relaxed); }
  std::uint32_t fsyncs() const { return fsyncs_.load(std::memory_order_relaxed); }
  bool isOpen() const { return fd_ >= 0; }
  const std::string& name() const { return name_; }

 private:
  void run();
  bool writeAll(const std::uint8_t* p, std::size_t n);
  void sync();

  std::unique_ptr<Ring> ring_ = std::make_unique<Ring>();  // allocated once, before the loop
  int fd_ = -1;
  bool regular_ = false;
  std::string name_;
  WriterConfig cfg_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0}, write_lost_{0};
  std::atomic<int> last_errno_{0};
  std::atomic<std::uint32_t> fsyncs_{0};
  std::thread thread_;
};

struct ReadReport {
  std::uint64_t records = 0;         // whole records with a good CRC
  std::uint64_t crc_failures = 0;    // whole records whose CRC or magic failed (skipped)
  std::uint64_t gaps = 0;            // places where the tick sequence jumps
  std::uint64_t missing_ticks = 0;   // ticks those gaps leave out
  std::uint64_t trailing_bytes = 0;  // a cut record at the end (power loss)
  std::uint64_t first_tick = 0, last_tick = 0;
};

class BlackBoxReader {
 public:
  // Reads the header; false with `why` (unreadable, not a black box, other
  // major version, header cut or corrupt).
  bool open(const std::string& path, std::string& why);
  const FileHeader& header() const { return header_; }
  // The next good record (CRC failures are counted and skipped); false at
  // the end of the whole records.
  bool next(TickRecord& out);
  const ReadReport& report() const { return report_; }
  // The byte offset of the last record read (for messages).
  std::uint64_t offset() const { return offset_; }

 private:
  std::FILE* file_ = nullptr;
  FileHeader header_;
  ReadReport report_;
  std::uint64_t offset_ = 0, file_size_ = 0, data_start_ = 0;
  bool have_tick_ = false;
  std::vector<std::uint8_t> buf_;

 public:
  BlackBoxReader() = default;
  ~BlackBoxReader();
  BlackBoxReader(const BlackBoxReader&) = delete;
  BlackBoxReader& operator=(const BlackBoxReader&) = delete;
};

}  // namespace dentibot::firmware::blackbox
