// libFuzzer: candump -L log lines as dentibot-canmon reads them (a field
// capture is outside input): the line codec, its round trip (a parsed line
// formats to a line that parses to the same record) and the bus monitor's
// decoding and bookkeeping on whatever frames the lines carry.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "bus_monitor.h"
#include "dentibot/drivers/candump_log.h"

namespace cd = dentibot::drivers::candump;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dentibot::canmon::BusMonitor monitor(dentibot::canmon::MonitorConfig{});
  const char* text = reinterpret_cast<const char*>(data);
  std::size_t start = 0;
  std::int64_t last = 0;
  while (start < size) {
    const void* nl = std::memchr(text + start, '\n', size - start);
    const std::size_t end = nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - text) + 1 : size;
    cd::LogRecord rec;
    const cd::ParseResult r = cd::parseLine(text + start, end - start, rec);
    if (r.ok()) {
      char line[cd::kMaxLineLength + 1];
      const std::size_t n = cd::formatLine(rec, line, sizeof line);
      if (n == 0) std::abort();  // every parsed record can be written
      cd::LogRecord back;
      if (!cd::parseLine(line, n, back).ok()) std::abort();
      // Written in microseconds: the stamp comes back truncated to them.
      if (back.frame.id != rec.frame.id || back.frame.len != rec.frame.len ||
          std::memcmp(back.frame.data, rec.frame.data, 8) != 0 || back.time_ns != rec.time_ns / 1000 * 1000 ||
          std::strcmp(back.interface, rec.interface) != 0)
        std::abort();
      (void)monitor.feed(rec.frame, rec.time_ns);
      last = rec.time_ns;
    } else if (r.column == 0 || r.column > end - start + 1) {
      std::abort();  // the column points into the line
    }
    start = end;
  }
  (void)monitor.finish(last);
  (void)monitor.view(last);
  return 0;
}
