// The log format of can-utils (`candump -L`, read by `canplayer`), one
// classic CAN frame per line (INTERFACES.md 3):
//   (1700000000.123456) can0 200#00000064FF9C0000
// uppercase hex, a 3-digit standard id, an 8-digit extended id, error frames
// with 0x20000000 set in the 8-digit id, `123#` for DLC 0, `123#R` (and
// `123#R5`) for a remote frame. The parser also takes what cansend takes:
// lowercase hex and '.' between data bytes. CAN FD (`##`) and the DLC codes
// above 8 (`_X`) are refused by name: this project's bus is classic CAN.
// Pure: no I/O, no heap, no exceptions (the bench monitor, the tests and a
// fuzz target share it).
#pragma once

#include <cstddef>
#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::drivers::candump {

constexpr std::size_t kMaxInterfaceName = 15;  // IFNAMSIZ - 1
// The longest line formatLine() writes: "(" 20 "." 6 ") " iface " " 8 "#" 16.
constexpr std::size_t kMaxLineLength = 80;

struct LogRecord {
  std::int64_t time_ns = 0;  // the log's wall-clock stamp (candump writes microseconds)
  char interface[kMaxInterfaceName + 1] = {};
  hal::CanFrame frame;       // id with the EFF/RTR/ERR flags; stamps left 0
};

enum class ParseError : std::uint8_t {
  kNone = 0,
  kEmpty,             // nothing but white space
  kNoTimestamp,       // the line does not start with "(seconds.fraction)"
  kBadTimestamp,      // digits missing, too many, or out of range
  kNoInterface,       // no interface name after the stamp
  kInterfaceTooLong,  // more than 15 characters
  kNoSeparator,       // no '#' after the id
  kBadId,             // not 3 or 8 hex digits, or a standard id above 0x7FF
  kCanFd,             // "##": a CAN FD frame
  kBadData,           // an odd number of hex digits or a non-hex character
  kTooLong,           // more than 8 data bytes
  kBadRemoteLength,   // "R" followed by something other than one digit 0-8
  kRemoteErrorFrame,  // "R" on an error frame's id (0x20000000 set): no such frame
  kLongDlc,           // "_X": a DLC code above 8
  kTrailing,          // characters after the frame
};
const char* toString(ParseError e);

struct ParseResult {
  ParseError error = ParseError::kNone;
  std::size_t column = 0;  // 1-based column where the problem was found
  bool ok() const { return error == ParseError::kNone; }
};

// Parses one line (without or with its '\n'; a trailing '\r' and blanks are
// allowed). On failure out is unspecified.
ParseResult parseLine(const char* line, std::size_t length, LogRecord& out);

// Writes the record as candump -L does, without the newline, NUL-terminated;
// returns the length, 0 when capacity is too small (kMaxLineLength + 1 always
// suffices) or the record cannot be written (an empty or too long interface
// name, a DLC above 8, a negative time).
std::size_t formatLine(const LogRecord& record, char* out, std::size_t capacity);

}  // namespace dentibot::drivers::candump
