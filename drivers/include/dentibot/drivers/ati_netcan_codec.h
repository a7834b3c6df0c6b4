// Codec of the ATI NETCANOEM board's CAN protocol (INTERFACES.md 2): pure,
// frames in, typed values out. 11-bit ids: id = (base_id << 4) | opcode;
// every multi-byte value big-endian.
//
// Conversion of a gauge sample: ft = C (sg - bias); forces / CpF, torques /
// CpT, in the board's units, then to N and N*m by the unit codes. A gauge at
// -32768 or +32767 is saturated; status word bit 15 flags any board error.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::drivers::ati {

enum Opcode : std::uint8_t {
  kReadGauges = 0x0,      // response: op 0x0 (status, sg0, sg2, sg4) then op 0x1 (sg1, sg3, sg5)
  kGaugesSecond = 0x1,
  kReadCalibrationRow = 0x2,  // response: ops 0x2, 0x3, 0x4 with two float32 each
  kSerialNumber = 0x5,
  kSetActiveCalibration = 0x6,
  kCountsPerUnit = 0x7,
  kUnitCodes = 0x8,
  kDiagnosticAdc = 0x9,
  kReset = 0xC,
  kSetBaseId = 0xD,
  kSetBitRate = 0xE,
  kFirmwareVersion = 0xF,
};

constexpr std::uint16_t kStatusAnyError = 0x8000;
constexpr std::uint8_t kDefaultBaseId = 0x20;

constexpr std::uint32_t frameId(std::uint8_t base_id, std::uint8_t opcode) {
  return (static_cast<std::uint32_t>(base_id & 0x7F) << 4) | (opcode & 0x0F);
}
constexpr std::uint8_t opcodeOf(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0x0F); }
constexpr std::uint8_t baseIdOf(std::uint32_t id) { return static_cast<std::uint8_t>((id >> 4) & 0x7F); }

hal::CanFrame request(std::uint8_t base_id, std::uint8_t opcode);
hal::CanFrame request(std::uint8_t base_id, std::uint8_t opcode, std::uint8_t arg);

// Big-endian field access.
std::uint16_t readU16(const std::uint8_t* p);
std::int16_t readI16(const std::uint8_t* p);
std::uint32_t readU32(const std::uint8_t* p);
float readF32(const std::uint8_t* p);
void writeU16(std::uint8_t* p, std::uint16_t v);
void writeU32(std::uint8_t* p, std::uint32_t v);
void writeF32(std::uint8_t* p, float v);

struct GaugeSample {
  std::uint16_t status = 0;
  std::array<std::int16_t, 6> sg{};
  bool saturated = false;
};

// Assembles the two response frames of one gauge read. feed() returns true
// when a complete sample is ready (the second frame after a first); a frame
// out of order or of the wrong length is counted and discards the half sample.
// The board sends the two frames of an answer back to back (about 0.1 ms
// apart at 1 Mbit/s): halves received further apart than kMaxAnswerSpreadNs
// (by their receive stamps, where both have one) are not one answer — a
// first frame whose partner was lost, paired with the next answer's second
// — and are discarded the same way.
class GaugeAssembler {
 public:
  static constexpr hal::TimeNs kMaxAnswerSpreadNs = 1'000'000;
  bool feed(const hal::CanFrame& frame, GaugeSample& out);
  std::uint32_t malformed() const { return malformed_; }

 private:
  bool have_first_ = false;
  hal::TimeNs first_stamp_ns_ = 0;
  GaugeSample partial_;
  std::uint32_t malformed_ = 0;
};

struct Calibration {
  std::array<std::array<float, 6>, 6> matrix{};  // rows Fx..Tz, columns SG0..SG5
  std::uint32_t counts_per_force = 1000000;
  std::uint32_t counts_per_torque = 1000000;
  std::uint8_t force_unit = 2;   // 2 = N
  std::uint8_t torque_unit = 3;  // 3 = N*m
};

// Scale to SI of the unit codes; 0 for an unknown code.
double forceUnitToNewton(std::uint8_t code);
double torqueUnitToNewtonMetre(std::uint8_t code);

// ft (N, N*m) from gauges and a bias (gauge counts, e.g. a tare).
void gaugesToWrench(const Calibration& cal, const std::array<std::int16_t, 6>& sg, const std::array<double, 6>& bias,
                    std::array<double, 6>& ft);

}  // namespace dentibot::drivers::ati
