#include "dentibot/drivers/candump_log.h"

#include <cstdio>
#include <cstring>

namespace dentibot::drivers::candump {

namespace {

using hal::CanFrame;

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
bool isBlank(char c) { return c == ' ' || c == '\t'; }
bool isLineEnd(char c) { return c == '\r' || c == '\n'; }

ParseResult fail(ParseError e, std::size_t index) { return ParseResult{e, index + 1}; }

constexpr char kHex[] = "0123456789ABCDEF";

}  // namespace

const char* toString(ParseError e) {
  switch (e) {
    case ParseError::kNone: return "ok";
    case ParseError::kEmpty: return "empty line";
    case ParseError::kNoTimestamp: return "no timestamp: a candump -L line starts with (seconds.microseconds)";
    case ParseError::kBadTimestamp: return "malformed timestamp";
    case ParseError::kNoInterface: return "no interface name after the timestamp";
    case ParseError::kInterfaceTooLong: return "interface name longer than 15 characters";
    case ParseError::kNoSeparator: return "no '#' between the id and the data";
    case ParseError::kBadId: return "bad CAN id (3 hex digits up to 7FF, or 8 for an extended or error frame)";
    case ParseError::kCanFd: return "a CAN FD frame (##): this bus is classic CAN";
    case ParseError::kBadData: return "bad data bytes (pairs of hex digits)";
    case ParseError::kTooLong: return "more than 8 data bytes";
    case ParseError::kBadRemoteLength: return "bad remote-frame length (R, or R and one digit 0-8)";
    case ParseError::kRemoteErrorFrame: return "an error frame (id with 0x20000000) cannot be a remote frame (R)";
    case ParseError::kLongDlc: return "a DLC code above 8 (_X): not supported";
    case ParseError::kTrailing: return "unexpected characters after the frame";
  }
  return "unknown error";
}

ParseResult parseLine(const char* line, std::size_t length, LogRecord& out) {
  out = LogRecord{};
  std::size_t i = 0;
  while (i < length && isBlank(line[i])) ++i;
  if (i == length || isLineEnd(line[i])) return fail(ParseError::kEmpty, i);

  // (seconds.fraction)
  if (line[i] != '(') return fail(ParseError::kNoTimestamp, i);
  ++i;
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  while (i < length && line[i] >= '0' && line[i] <= '9') {
    if (++digits > 10) return fail(ParseError::kBadTimestamp, i);
    seconds = seconds * 10 + (line[i] - '0');
    ++i;
  }
  if (digits == 0 || i == length || line[i] != '.') return fail(ParseError::kBadTimestamp, i);
  if (seconds > 9'000'000'000LL) return fail(ParseError::kBadTimestamp, i);
  ++i;
  std::int64_t fraction_ns = 0;
  std::int64_t scale = 100'000'000;
  digits = 0;
  while (i < length && line[i] >= '0' && line[i] <= '9') {
    if (++digits > 9) return fail(ParseError::kBadTimestamp, i);
    fraction_ns += (line[i] - '0') * scale;
    scale /= 10;
    ++i;
  }
  if (digits == 0 || i == length || line[i] != ')') return fail(ParseError::kBadTimestamp, i);
  ++i;
  out.time_ns = seconds * 1'000'000'000LL + fraction_ns;

  // interface
  const std::size_t before_blanks = i;
  while (i < length && isBlank(line[i])) ++i;
  if (i == before_blanks || i == length || isLineEnd(line[i])) return fail(ParseError::kNoInterface, i);
  std::size_t name_length = 0;
  while (i < length && !isBlank(line[i]) && !isLineEnd(line[i])) {
    if (line[i] == '#' || static_cast<unsigned char>(line[i]) < 0x21 || static_cast<unsigned char>(line[i]) > 0x7E)
      return fail(ParseError::kNoInterface, i);
    if (name_length == kMaxInterfaceName) return fail(ParseError::kInterfaceTooLong, i);
    out.interface[name_length++] = line[i];
    ++i;
  }
  const std::size_t before_frame = i;
  while (i < length && isBlank(line[i])) ++i;
  if (i == before_frame || i == length || isLineEnd(line[i])) return fail(ParseError::kNoSeparator, i);

  // id
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < length && line[i] != '#' && !isBlank(line[i]) && !isLineEnd(line[i])) {
    const int v = hexValue(line[i]);
    if (v < 0 || i - id_start >= 8) return fail(ParseError::kBadId, i);
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++i;
  }
  if (i == length || line[i] != '#') return fail(ParseError::kNoSeparator, i);
  const std::size_t id_digits = i - id_start;
  if (id_digits == 3) {
    if (id > CanFrame::kSffMask) return fail(ParseError::kBadId, id_start);
    out.frame.id = id;
  } else if (id_digits == 8) {
    if ((id & (CanFrame::kEffFlag | CanFrame::kRtrFlag)) != 0) return fail(ParseError::kBadId, id_start);
    out.frame.id = (id & CanFrame::kErrFlag) != 0 ? id : (id | CanFrame::kEffFlag);
  } else {
    return fail(ParseError::kBadId, id_start);
  }
  ++i;  // '#'

  // data, or R[len]
  if (i < length && line[i] == '#') return fail(ParseError::kCanFd, i);
  if (i < length && (line[i] == 'R' || line[i] == 'r')) {
    if ((out.frame.id & CanFrame::kErrFlag) != 0) return fail(ParseError::kRemoteErrorFrame, i);
    out.frame.id |= CanFrame::kRtrFlag;
    ++i;
    if (i < length && line[i] >= '0' && line[i] <= '9') {
      if (line[i] > '8') return fail(ParseError::kBadRemoteLength, i);
      out.frame.len = static_cast<std::uint8_t>(line[i] - '0');
      ++i;
      if (i < length && line[i] >= '0' && line[i] <= '9') return fail(ParseError::kBadRemoteLength, i);
    }
  } else {
    std::size_t bytes = 0;
    while (i < length && !isBlank(line[i]) && !isLineEnd(line[i]) && line[i] != '_') {
      if (line[i] == '.' && bytes > 0 && i + 1 < length && hexValue(line[i + 1]) >= 0) {
        ++i;
        continue;
      }
      const int hi = hexValue(line[i]);
      if (hi < 0) return fail(ParseError::kBadData, i);
      if (i + 1 >= length || hexValue(line[i + 1]) < 0) return fail(ParseError::kBadData, i + 1 < length ? i + 1 : i);
      if (bytes == 8) return fail(ParseError::kTooLong, i);
      out.frame.data[bytes++] = static_cast<std::uint8_t>(hi << 4 | hexValue(line[i + 1]));
      i += 2;
    }
    out.frame.len = static_cast<std::uint8_t>(bytes);
    if (i < length && line[i] == '_') return fail(ParseError::kLongDlc, i);
  }

  while (i < length && (isBlank(line[i]) || isLineEnd(line[i]))) ++i;
  if (i != length) return fail(ParseError::kTrailing, i);
  return ParseResult{};
}

std::size_t formatLine(const LogRecord& record, char* out, std::size_t capacity) {
  const std::size_t name_length = strnlen(record.interface, sizeof record.interface);
  if (name_length == 0 || name_length > kMaxInterfaceName || record.frame.len > 8 || record.time_ns < 0 ||
      capacity < kMaxLineLength + 1)
    return 0;
  const std::int64_t micros = record.time_ns / 1000;
  int n = std::snprintf(out, capacity, "(%010lld.%06lld) %.*s ", static_cast<long long>(micros / 1'000'000),
                        static_cast<long long>(micros % 1'000'000), static_cast<int>(name_length), record.interface);
  if (n <= 0) return 0;
  std::size_t pos = static_cast<std::size_t>(n);
  const std::uint32_t id = record.frame.id;
  std::uint32_t shown = 0;
  int id_digits = 3;
  if ((id & CanFrame::kErrFlag) != 0) {
    shown = id & (CanFrame::kEffMask | CanFrame::kErrFlag);
    id_digits = 8;
  } else if ((id & CanFrame::kEffFlag) != 0) {
    shown = id & CanFrame::kEffMask;
    id_digits = 8;
  } else {
    shown = id & CanFrame::kSffMask;
  }
  for (int d = id_digits - 1; d >= 0; --d) out[pos++] = kHex[(shown >> (4 * d)) & 0xF];
  out[pos++] = '#';
  if ((id & CanFrame::kRtrFlag) != 0 && (id & CanFrame::kErrFlag) == 0) {
    out[pos++] = 'R';
    if (record.frame.len > 0) out[pos++] = static_cast<char>('0' + record.frame.len);
  } else {
    for (std::size_t b = 0; b < record.frame.len; ++b) {
      out[pos++] = kHex[record.frame.data[b] >> 4];
      out[pos++] = kHex[record.frame.data[b] & 0xF];
    }
  }
  out[pos] = '\0';
  return pos;
}

}  // namespace dentibot::drivers::candump
