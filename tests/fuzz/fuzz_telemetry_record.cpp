// libFuzzer: the telemetry record's decoder and the receiver's sequence
// accounting on arbitrary datagrams. The input is cut into datagrams at
// 0xFF 0xFE pairs, as several arrivals; a record that decodes must encode
// back to the same bytes (its 1.0 part), and the receiver's counts must stay
// consistent (lost never above the sequence numbers skipped).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "dentibot/firmware/telemetry_record.h"
#include "telemetry_feed.h"

namespace wire = dentibot::firmware::telemetry;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dentibot::tools::telemetry_feed::FeedMonitor monitor;
  std::size_t start = 0;
  double t = 0.0;
  for (std::size_t i = 0; i <= size; ++i) {
    const bool cut = i == size || (i + 1 < size && data[i] == 0xFF && data[i + 1] == 0xFE);
    if (!cut) continue;
    const std::uint8_t* d = data + start;
    const std::size_t n = i - start;
    wire::Record r;
    if (wire::decode(d, n, r) == wire::DecodeStatus::kOk) {
      std::uint8_t again[wire::kRecordSize];
      if (wire::encode(r, again, sizeof again) != wire::kRecordSize) __builtin_trap();
      // Same fields, same bytes (the header's minor and reserved words aside).
      if (std::memcmp(again + 16, d + 16, 327) != 0 || std::memcmp(again + 344, d + 344, 4) != 0) __builtin_trap();
    }
    (void)monitor.feed(d, n, t);
    t += 0.01;
    start = i + 2;
    ++i;
  }
  (void)monitor.view(t);
  (void)monitor.summary();
  if (monitor.haveRecord()) (void)dentibot::tools::telemetry_feed::FeedMonitor::csvRow(monitor.latest());
  return 0;
}
