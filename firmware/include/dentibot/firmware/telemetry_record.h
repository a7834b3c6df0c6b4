// The telemetry record on the wire (docs/telemetry.md): one fixed-size,
// versioned, little-endian datagram per published tick, for the people
// watching (dentibot-telemetry, the supervision GUI). Pure codec: no
// sockets, no allocation, no exceptions.
//
// Versioning: a record starts with the magic "DBTM", a major and a minor
// version and its size. Within one major version fields are only ever
// appended (the minor goes up), so a receiver reads the fields it knows and
// ignores what follows them; a record of another major version is refused.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/firmware/controller_app.h"

namespace dentibot::firmware::telemetry {

constexpr std::uint16_t kVersionMajor = 1;
constexpr std::uint16_t kVersionMinor = 0;
constexpr std::size_t kRecordSize = 352;  // bytes of a 1.0 record (header included)
constexpr std::size_t kHeaderSize = 16;

// Bits of Record::flags.
enum Flag : std::uint8_t {
  kPoseValid = 1u << 0,      // T_F_P holds a tooth pose estimate
  kApexWarning = 1u << 1,    // the tip within the warning distance of the canal length
  kRateLimited = 1u << 2,    // the joint command was scaled to the arm's limits
  kHandpieceRead = 1u << 3,  // the handpiece fields were reported by the drive this tick
};

struct Record {
  std::uint16_t version_major = kVersionMajor;  // as received (decode) / written (encode)
  std::uint16_t version_minor = kVersionMinor;
  std::uint16_t every = 1;       // the stream: one record every `every` ticks
  std::uint64_t sequence = 0;    // per stream, +1 per record sent
  std::uint64_t tick = 0;
  std::int64_t t_ns = 0;         // controller's monotonic clock
  std::array<double, 6> q_rad{};     // joints, measured
  std::array<double, 6> T_F_P{};     // tooth in {F}: t (m), rotation vector (rad)
  std::array<double, 6> wrench_F{};  // compensated contact wrench on the file (N, N*m)
  std::array<double, 6> error{};     // inner-loop tracking error (m, rad)
  double depth_m = 0.0;              // live insertion depth
  double canal_length_m = 0.0;       // of the preoperative model (0: none)
  double desired_force_N = 0.0;
  double spin_command_rpm = 0.0;     // signed, + cutting direction
  double handpiece_speed_rpm = 0.0;  // measured by the drive, signed
  double handpiece_torque_Nm = 0.0;  // measured by the drive, signed
  double force_limit_N = 0.0;        // S2 apical force limit
  double torque_limit_Nm = 0.0;      // S2 axial torque limit
  std::int64_t arm_age_ns = -1;      // age of each feed's newest sample; -1 before the first
  std::int64_t pots_age_ns = -1;
  std::int64_t wrench_age_ns = -1;
  std::int64_t wake_latency_ns = 0;  // previous tick's wake-up after its deadline
  std::int64_t tick_work_ns = 0;     // previous tick's tasks, start to end
  std::uint8_t state = 0;            // fsm::ProcedureState
  std::uint8_t transition = 0;       // fsm::Transition taken this tick
  std::uint8_t verdict = 0;          // fsm::SafetyVerdict (FREEZE latched)
  std::uint8_t reason = 0;           // fsm::SafetyReason
  std::uint8_t ptm_status = 0;       // control::PtmStatus
  std::uint8_t ptm_iterations = 0;
  std::uint8_t flags = 0;            // Flag bits
  std::uint32_t dropped = 0;         // records the controller could not queue, so far
};

// What does not change during a run (from the configuration).
struct RunConstants {
  double canal_length_m = 0.0;
  double force_limit_N = 0.0;
  double torque_limit_Nm = 0.0;
};

// Those of a controller's configuration (canal length 0 without a canal).
RunConstants runConstantsFor(const ControllerConfig& config);

Record fromController(const ControllerRecord& r, const RunConstants& constants);

// Writes kRecordSize bytes; 0 when capacity is smaller.
std::size_t encode(const Record& record, std::uint8_t* out, std::size_t capacity);

enum class DecodeStatus : std::uint8_t { kOk = 0, kTooShort, kBadMagic, kOtherMajor, kSizeMismatch };
const char* toString(DecodeStatus s);
// Reads one datagram of `size` bytes.
DecodeStatus decode(const std::uint8_t* data, std::size_t size, Record& out);

}  // namespace dentibot::firmware::telemetry
