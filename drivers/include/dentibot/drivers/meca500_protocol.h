// Meca500 TCP text protocol (INTERFACES.md 1.2), pure codec: messages are
// ASCII, NUL-terminated on the wire (the transport strips and appends the
// NUL). Replies "[CODE][payload]" with a 4-digit code (1xxx command errors,
// 2xxx responses, 3xxx status / general errors); anything before the first
// '[' is ignored. Commands "Name" or "Name(a,b,c)".
//
// No allocation, no exceptions; fixed-size buffers owned by the caller.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace dentibot::drivers::meca {

// Reply and record codes used by the driver and the emulator.
enum Code : std::uint16_t {
  kBufferFull = 1000,
  kUnknownCommand = 1001,
  kSyntaxError = 1002,
  kArgumentError = 1003,
  kNotActivated = 1005,
  kNotHomed = 1006,
  kJointOverLimit = 1007,
  kAlreadyInError = 1011,
  kSingularity = 1012,
  kHomingFailed = 1014,
  kOutOfReach = 1016,
  kMotorsActivated = 2000,
  kHomingDone = 2002,
  kMotorsDeactivated = 2004,
  kErrorReset = 2005,
  kNoErrorToReset = 2006,
  kStatusRobot = 2007,
  kJoints = 2026,
  kPose = 2027,
  kMotionPaused = 2042,
  kMotionResumed = 2043,
  kMotionCleared = 2044,
  kRealTimeMonitoring = 2117,
  kRtTargetJointPos = 2200,
  kRtJointPos = 2210,
  kRtJointVel = 2212,
  kRtCycleEnd = 2230,
  kConnected = 3000,
  kAnotherClient = 3001,
  kEndOfMovement = 3004,
  kMotionError = 3005,
  kEndOfBlock = 3012,
  kCheckpoint = 3030,
};

bool isCommandError(std::uint16_t code);  // 1xxx
bool isStatusError(std::uint16_t code);   // the 3xxx codes that put the robot in error (3005)

struct Reply {
  std::uint16_t code = 0;
  const char* payload = nullptr;  // points into the parsed message, not terminated
  std::size_t payload_length = 0;
};

// Parses "[CODE][payload]" (leading garbage before the first '[' ignored).
bool parseReply(const char* message, std::size_t length, Reply& out);

// Comma-separated decimal numbers ("1.5,-2,3e-1"); at most max_values;
// false on anything else (empty fields, trailing garbage, too many values).
bool parseNumbers(const char* text, std::size_t length, double* values, int max_values, int& count);

// "[2007][as,hs,sm,es,pm,eob,eom]"
struct StatusRobot {
  bool activated = false, homed = false, simulation = false, error = false, paused = false;
  bool end_of_block = false, end_of_movement = false;
};
bool parseStatusRobot(const Reply& reply, StatusRobot& out);

// "[2210][t_us,q1..q6]" (deg): the robot's timestamp and six joint values.
struct RtJoints {
  std::int64_t t_us = 0;
  std::array<double, 6> q_deg{};
};
bool parseRtJoints(const Reply& reply, RtJoints& out);

// A command: its name (case kept as received) and numeric arguments.
struct Command {
  static constexpr std::size_t kMaxName = 32;
  static constexpr int kMaxArgs = 8;
  char name[kMaxName] = {};
  std::array<double, kMaxArgs> args{};
  int arg_count = 0;
  bool has_parentheses = false;
};
bool parseCommand(const char* message, std::size_t length, Command& out);
// Case-insensitive name comparison, as the robot compares command names.
bool commandIs(const Command& c, const char* name);

// Formatting; each returns the length written (without NUL), 0 when the
// buffer is too small.
std::size_t formatNumberList(char* buffer, std::size_t capacity, const double* values, int count);  // "v1,v2,..." (6 decimals)
std::size_t formatCommand(char* buffer, std::size_t capacity, const char* name);
std::size_t formatCommand(char* buffer, std::size_t capacity, const char* name, const double* args, int count);
std::size_t formatReply(char* buffer, std::size_t capacity, std::uint16_t code, const char* payload);
std::size_t formatReplyNumbers(char* buffer, std::size_t capacity, std::uint16_t code, std::int64_t stamp,
                               const double* values, int count);

}  // namespace dentibot::drivers::meca
