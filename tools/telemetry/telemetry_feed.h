// The receiving side of the controller's telemetry (docs/telemetry.md):
// decodes datagrams, follows each stream's sequence (lost, reordered and
// duplicated records, a sender that restarted), and renders the compact
// view, the summary and the CSV rows of dentibot-telemetry.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "dentibot/firmware/telemetry_record.h"

namespace dentibot::tools::telemetry_feed {

// A UDP socket bound to `at` (numeric IPv4 or "localhost") for receiving the
// feed; -1 with the reason in `why`.
int openReceiveSocket(const char* host, std::uint16_t port, std::string& why);

using firmware::telemetry::DecodeStatus;
using firmware::telemetry::Record;

struct StreamStats {
  std::uint16_t every = 0;      // 0: the slot is free
  std::uint64_t received = 0;   // records accepted (duplicates not counted)
  std::uint64_t lost = 0;       // sequence numbers never seen (net of late arrivals)
  std::uint64_t reordered = 0;  // arrived after a later one
  std::uint64_t duplicated = 0;
  std::uint64_t restarts = 0;   // the sequence went back far: the sender started again
  std::uint64_t next = 0;       // the sequence expected next
  std::uint64_t seen_below = 0; // bit i: next - 1 - i was received (a 64-record window)
};

class FeedMonitor {
 public:
  static constexpr std::size_t kMaxStreams = 8;

  // One datagram, arrived at `arrival_s` (any monotonic seconds).
  DecodeStatus feed(const std::uint8_t* data, std::size_t size, double arrival_s);

  bool haveRecord() const { return have_; }
  const Record& latest() const { return latest_; }
  // Rejected datagrams by cause (index: DecodeStatus).
  std::uint64_t rejected(DecodeStatus s) const { return rejected_[static_cast<std::size_t>(s)]; }
  std::uint64_t rejectedTotal() const;
  const StreamStats* stream(std::uint16_t every) const;
  std::size_t streamCount() const;
  const StreamStats& streamAt(std::size_t i) const { return streams_[i]; }

  // The refreshing view (a few lines) at `now_s`, in the clock of feed().
  std::string view(double now_s) const;
  std::string summary() const;

  static std::string csvHeader();
  static std::string csvRow(const Record& r);

 private:
  StreamStats* streamFor(std::uint16_t every);
  std::array<StreamStats, kMaxStreams> streams_{};
  std::array<std::uint64_t, 5> rejected_{};
  Record latest_;
  bool have_ = false;
  double latest_arrival_s_ = 0.0;
};

}  // namespace dentibot::tools::telemetry_feed
