// The robot's side of the Meca500 text protocol (INTERFACES.md 1.2), written
// for the emulator from the interface description alone: it shares no code
// with the driver's codec (drivers/meca500_protocol.h), so that a mistake in
// one side shows up as a failing exchange instead of cancelling out.
//
// Requests "Name" or "Name(a,b,...)" (names compared without case, spaces
// around arguments allowed, a trailing newline accepted); responses
// "[CODE][payload]" with a four-digit code. Numbers with a fraction are
// written with six decimals and a '.', stamps as plain integers.
//
// No allocation, no exceptions; std::from_chars / std::to_chars (locale-free).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace dentibot::sim::meca_text {

// The codes the emulated robot sends (INTERFACES.md 1.2).
namespace code {
constexpr std::uint16_t kUnknownCommand = 1001;
constexpr std::uint16_t kSyntaxError = 1002;
constexpr std::uint16_t kArgumentError = 1003;
constexpr std::uint16_t kNotActivated = 1005;
constexpr std::uint16_t kNotHomed = 1006;
constexpr std::uint16_t kAlreadyInError = 1011;
constexpr std::uint16_t kMotorsActivated = 2000;
constexpr std::uint16_t kHomingDone = 2002;
constexpr std::uint16_t kMotorsDeactivated = 2004;
constexpr std::uint16_t kErrorReset = 2005;
constexpr std::uint16_t kNoErrorToReset = 2006;
constexpr std::uint16_t kStatusRobot = 2007;
constexpr std::uint16_t kJoints = 2026;
constexpr std::uint16_t kMotionPaused = 2042;
constexpr std::uint16_t kMotionResumed = 2043;
constexpr std::uint16_t kMotionCleared = 2044;
constexpr std::uint16_t kRealTimeMonitoring = 2117;
constexpr std::uint16_t kRtJointPosition = 2210;
constexpr std::uint16_t kRtCycleEnd = 2230;
constexpr std::uint16_t kConnected = 3000;
constexpr std::uint16_t kAnotherClient = 3001;
constexpr std::uint16_t kMotionError = 3005;
}  // namespace code

enum class RequestError : std::uint8_t {
  kNone = 0,
  kSyntax,        // no name, unbalanced parentheses, a field that is not a number
  kTooManyArguments,
  kNotFinite,     // "nan", "inf": a number, but no value a command may carry
};

struct Request {
  static constexpr std::size_t kNameCapacity = 32;
  static constexpr int kMaxArguments = 8;
  char name[kNameCapacity] = {};
  double argument[kMaxArguments] = {};
  int arguments = 0;
};

// Parses one request (the transport has removed the NUL).
RequestError parseRequest(std::string_view text, Request& out);
// Case-insensitive name comparison, as the robot compares command names.
bool isNamed(const Request& request, std::string_view name);

// Writers: each returns the number of characters written (no NUL counted,
// one written after them) or 0 when the buffer is too small.
std::size_t writeResponse(char* out, std::size_t capacity, std::uint16_t code, std::string_view payload);
// "[CODE][v1,...,vn]" (values with six decimals).
std::size_t writeValues(char* out, std::size_t capacity, std::uint16_t code, const double* values, int count);
// "[CODE][stamp,v1,...,vn]" (stamp: integer microseconds).
std::size_t writeStampedValues(char* out, std::size_t capacity, std::uint16_t code, std::int64_t stamp,
                               const double* values, int count);

}  // namespace dentibot::sim::meca_text
