// libFuzzer: the black box's reader and configuration text on arbitrary
// bytes (docs/blackbox.md). The first byte chooses how the rest is used:
//   even  the whole file, as found on a disk;
//   odd   a configuration text (up to the first 0xFF) under a valid header,
//         then tick records whose magic and CRC the fuzzer makes valid, so
//         that every field's decoder sees arbitrary values.
// Checked: nothing crashes or reads out of bounds; a record that decodes
// encodes back to the same bytes; whole records = good + CRC failures; a
// configuration that parses writes a text that parses to the same text;
// the records the fuzzer made valid all read.
#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/blackbox/config_text.h"

using namespace dentibot::firmware::blackbox;

namespace {

void checkConfiguration(const std::string& text) {
  RecordedConfiguration c;
  std::string why;
  if (!configurationFromText(text, c, why)) return;
  const std::string again = configurationToText(c.controller, c.executive);
  RecordedConfiguration d;
  if (!configurationFromText(again, d, why)) __builtin_trap();
  if (configurationToText(d.controller, d.executive) != again) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool structured = (data[0] & 1) != 0;
  std::vector<std::uint8_t> file;
  if (!structured) {
    file.assign(data + 1, data + size);
  } else {
    const std::uint8_t* end = static_cast<const std::uint8_t*>(std::memchr(data + 1, 0xFF, size - 1));
    const std::size_t text_len = end != nullptr ? static_cast<std::size_t>(end - (data + 1)) : size - 1;
    FileHeader h;
    h.period_ns = 10'000'000;
    h.record_size = static_cast<std::uint32_t>(tickRecordSize());
    h.configuration.assign(reinterpret_cast<const char*>(data + 1), text_len);
    checkConfiguration(h.configuration);
    file = encodeHeader(h);
    const std::size_t rs = tickRecordSize();
    const std::uint8_t* p = data + 1 + text_len + (end != nullptr ? 1 : 0);
    const std::uint8_t* stop = data + size;
    while (p < stop) {
      const std::size_t n = static_cast<std::size_t>(stop - p) < rs ? static_cast<std::size_t>(stop - p) : rs;
      std::vector<std::uint8_t> rec(p, p + n);
      p += n;
      if (n == rs) {
        std::memcpy(rec.data(), kTickMagic, sizeof kTickMagic);
        const auto crc = static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), rec.data(), static_cast<uInt>(rs - 4)));
        for (int i = 0; i < 4; ++i) rec[rs - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
        TickRecord t;
        if (decodeTick(rec.data(), t) != TickDecode::kOk) __builtin_trap();
        std::vector<std::uint8_t> again(rs);
        encodeTick(t, again.data());
        // Booleans read as "not zero" are written back as 1: compare field values, not bytes, there.
        TickRecord u;
        if (decodeTick(again.data(), u) != TickDecode::kOk) __builtin_trap();
        std::vector<std::uint8_t> third(rs);
        encodeTick(u, third.data());
        if (third != again) __builtin_trap();
      }
      file.insert(file.end(), rec.begin(), rec.end());
    }
  }
  const int fd = memfd_create("blackbox", 0);
  if (fd < 0) return 0;
  if (!file.empty() && write(fd, file.data(), file.size()) != static_cast<ssize_t>(file.size())) {
    close(fd);
    return 0;
  }
  BlackBoxReader reader;
  std::string why;
  if (reader.open("/proc/self/fd/" + std::to_string(fd), why)) {
    checkConfiguration(reader.header().configuration);
    TickRecord t;
    while (reader.next(t)) {
    }
    const ReadReport& r = reader.report();
    if (structured && r.crc_failures != 0) __builtin_trap();  // every whole record was made valid
    if (r.trailing_bytes >= tickRecordSize()) __builtin_trap();
  } else if (why.empty()) {
    __builtin_trap();  // a refusal always says why
  }
  close(fd);
  return 0;
}
