#include "dentibot/firmware/telemetry_record.h"

#include <cstring>

#include "dentibot/firmware/le_bytes.h"

namespace dentibot::firmware::telemetry {

namespace {

constexpr std::uint8_t kMagic[4] = {'D', 'B', 'T', 'M'};

using Writer = LeWriter;
using Reader = LeReader;

}  // namespace

RunConstants runConstantsFor(const ControllerConfig& config) {
  return RunConstants{config.canal != nullptr ? config.canal->length_mm * 1e-3 : 0.0,
                      config.supervisor.apical_force_limit, config.supervisor.axial_torque_limit};
}

Record fromController(const ControllerRecord& c, const RunConstants& k) {
  Record r;
  r.tick = c.tick;
  r.t_ns = c.t_ns;
  r.q_rad = c.q_rad;
  for (int i = 0; i < 6; ++i) {
    const auto u = static_cast<std::size_t>(i);
    r.T_F_P[u] = c.p_meas[i];
    r.wrench_F[u] = c.wrench_F[i];
    r.error[u] = c.error[i];
  }
  r.depth_m = c.depth;
  r.canal_length_m = k.canal_length_m;
  r.desired_force_N = c.desired_force;
  r.spin_command_rpm = c.spin_rpm;
  r.handpiece_speed_rpm = c.handpiece_speed_rpm;
  r.handpiece_torque_Nm = c.handpiece_torque_nm;
  r.force_limit_N = k.force_limit_N;
  r.torque_limit_Nm = k.torque_limit_Nm;
  r.arm_age_ns = c.arm_age_ns;
  r.pots_age_ns = c.pots_age_ns;
  r.wrench_age_ns = c.wrench_age_ns;
  r.wake_latency_ns = c.prev_wake_latency_ns;
  r.tick_work_ns = c.prev_tick_work_ns;
  r.state = static_cast<std::uint8_t>(c.state);
  r.transition = static_cast<std::uint8_t>(c.transition);
  r.verdict = static_cast<std::uint8_t>(c.verdict);
  r.reason = static_cast<std::uint8_t>(c.reason);
  r.ptm_status = c.ptm_status;
  r.ptm_iterations = c.ptm_iterations;
  r.flags = static_cast<std::uint8_t>((c.pose_valid ? kPoseValid : 0) | (c.apex_warning ? kApexWarning : 0) |
                                      (c.rate_limited ? kRateLimited : 0) | (c.handpiece_read ? kHandpieceRead : 0));
  return r;
}

std::size_t encode(const Record& r, std::uint8_t* out, std::size_t capacity) {
  if (capacity < kRecordSize) return 0;
  Writer w(out);
  for (std::uint8_t m : kMagic) w.u8(m);
  w.u16(kVersionMajor);
  w.u16(kVersionMinor);
  w.u16(static_cast<std::uint16_t>(kRecordSize));
  w.u16(r.every);
  w.u32(0);  // reserved
  w.u64(r.sequence);
  w.u64(r.tick);
  w.i64(r.t_ns);
  w.f64s(r.q_rad);
  w.f64s(r.T_F_P);
  w.f64s(r.wrench_F);
  w.f64s(r.error);
  for (double v : {r.depth_m, r.canal_length_m, r.desired_force_N, r.spin_command_rpm, r.handpiece_speed_rpm,
                   r.handpiece_torque_Nm, r.force_limit_N, r.torque_limit_Nm}) {
    w.f64(v);
  }
  for (std::int64_t v : {r.arm_age_ns, r.pots_age_ns, r.wrench_age_ns, r.wake_latency_ns, r.tick_work_ns}) w.i64(v);
  for (std::uint8_t v : {r.state, r.transition, r.verdict, r.reason, r.ptm_status, r.ptm_iterations, r.flags}) w.u8(v);
  w.u8(0);  // reserved
  w.u32(r.dropped);
  w.u32(0);  // reserved
  return kRecordSize;
}

const char* toString(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTooShort: return "shorter than a version 1.0 record";
    case DecodeStatus::kBadMagic: return "not a telemetry record (magic)";
    case DecodeStatus::kOtherMajor: return "another major version";
    case DecodeStatus::kSizeMismatch: return "size field differs from the datagram's size";
  }
  return "unknown";
}

DecodeStatus decode(const std::uint8_t* data, std::size_t size, Record& out) {
  if (size < kHeaderSize) return DecodeStatus::kTooShort;
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) return DecodeStatus::kBadMagic;
  Reader h(data + 4);
  Record r;
  r.version_major = h.u16();
  r.version_minor = h.u16();
  const std::uint16_t declared = h.u16();
  r.every = h.u16();
  if (r.version_major != kVersionMajor) return DecodeStatus::kOtherMajor;
  if (declared != size) return DecodeStatus::kSizeMismatch;
  if (size < kRecordSize) return DecodeStatus::kTooShort;
  Reader b(data + kHeaderSize);  // the 1.0 fields; a later minor's appended ones are ignored
  r.sequence = b.u64();
  r.tick = b.u64();
  r.t_ns = b.i64();
  b.f64s(r.q_rad);
  b.f64s(r.T_F_P);
  b.f64s(r.wrench_F);
  b.f64s(r.error);
  for (double* v : {&r.depth_m, &r.canal_length_m, &r.desired_force_N, &r.spin_command_rpm, &r.handpiece_speed_rpm,
                    &r.handpiece_torque_Nm, &r.force_limit_N, &r.torque_limit_Nm}) {
    *v = b.f64();
  }
  for (std::int64_t* v : {&r.arm_age_ns, &r.pots_age_ns, &r.wrench_age_ns, &r.wake_latency_ns, &r.tick_work_ns}) {
    *v = b.i64();
  }
  for (std::uint8_t* v : {&r.state, &r.transition, &r.verdict, &r.reason, &r.ptm_status, &r.ptm_iterations, &r.flags}) {
    *v = b.u8();
  }
  (void)b.u8();
  r.dropped = b.u32();
  out = r;
  return DecodeStatus::kOk;
}

}  // namespace dentibot::firmware::telemetry
