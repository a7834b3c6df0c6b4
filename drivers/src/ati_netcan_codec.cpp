#include "dentibot/drivers/ati_netcan_codec.h"

#include <cstring>

namespace dentibot::drivers::ati {

hal::CanFrame request(std::uint8_t base_id, std::uint8_t opcode) {
  hal::CanFrame f;
  f.id = frameId(base_id, opcode);
  f.len = 0;
  return f;
}

hal::CanFrame request(std::uint8_t base_id, std::uint8_t opcode, std::uint8_t arg) {
  hal::CanFrame f = request(base_id, opcode);
  f.len = 1;
  f.data[0] = arg;
  return f;
}

std::uint16_t readU16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::int16_t readI16(const std::uint8_t* p) { return static_cast<std::int16_t>(readU16(p)); }
std::uint32_t readU32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}
float readF32(const std::uint8_t* p) {
  const std::uint32_t u = readU32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
void writeU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void writeU32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
void writeF32(std::uint8_t* p, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  writeU32(p, u);
}

bool GaugeAssembler::feed(const hal::CanFrame& frame, GaugeSample& out) {
  const std::uint8_t op = opcodeOf(frame.id);
  if (op == kReadGauges) {
    if (frame.len != 8) {
      ++malformed_;
      have_first_ = false;
      return false;
    }
    if (have_first_) ++malformed_;  // the previous first frame lost its partner
    partial_.status = readU16(&frame.data[0]);
    partial_.sg[0] = readI16(&frame.data[2]);
    partial_.sg[2] = readI16(&frame.data[4]);
    partial_.sg[4] = readI16(&frame.data[6]);
    have_first_ = true;
    first_stamp_ns_ = frame.stamp_ns;
    return false;
  }
  if (op == kGaugesSecond) {
    const bool apart = first_stamp_ns_ != 0 && frame.stamp_ns != 0 &&
                       (frame.stamp_ns - first_stamp_ns_ > kMaxAnswerSpreadNs || frame.stamp_ns < first_stamp_ns_);
    if (!have_first_ || frame.len != 6 || apart) {
      ++malformed_;
      have_first_ = false;
      return false;
    }
    partial_.sg[1] = readI16(&frame.data[0]);
    partial_.sg[3] = readI16(&frame.data[2]);
    partial_.sg[5] = readI16(&frame.data[4]);
    partial_.saturated = false;
    for (std::int16_t g : partial_.sg) {
      if (g == -32768 || g == 32767) partial_.saturated = true;
    }
    out = partial_;
    have_first_ = false;
    return true;
  }
  return false;
}

double forceUnitToNewton(std::uint8_t code) {
  switch (code) {
    case 1: return 4.4482216152605;   // lbf
    case 2: return 1.0;               // N
    case 3: return 4448.2216152605;   // klbf
    case 4: return 1000.0;            // kN
    case 5: return 9.80665;           // kgf
    case 6: return 0.00980665;        // gf
    default: return 0.0;
  }
}

double torqueUnitToNewtonMetre(std::uint8_t code) {
  switch (code) {
    case 1: return 0.1129848290276167;  // lbf*in
    case 2: return 1.3558179483314004;  // lbf*ft
    case 3: return 1.0;                 // N*m
    case 4: return 0.001;               // N*mm
    case 5: return 0.0980665;           // kgf*cm
    case 6: return 1000.0;              // kN*m
    default: return 0.0;
  }
}

void gaugesToWrench(const Calibration& cal, const std::array<std::int16_t, 6>& sg, const std::array<double, 6>& bias,
                    std::array<double, 6>& ft) {
  const double fscale = forceUnitToNewton(cal.force_unit) / static_cast<double>(cal.counts_per_force);
  const double tscale = torqueUnitToNewtonMetre(cal.torque_unit) / static_cast<double>(cal.counts_per_torque);
  for (std::size_t r = 0; r < 6; ++r) {
    double acc = 0.0;
    for (std::size_t c = 0; c < 6; ++c) acc += static_cast<double>(cal.matrix[r][c]) * (sg[c] - bias[c]);
    ft[r] = acc * (r < 3 ? fscale : tscale);
  }
}

}  // namespace dentibot::drivers::ati
