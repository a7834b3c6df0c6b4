// One tick of the black box (docs/blackbox.md): everything that entered the
// controller core during the tick — each device's sample exactly as its
// driver returned it, the dentist's input, the clock readings the executive
// handed to the tasks, the executive's timing report — and everything that
// left it: the commands to the arm and the handpiece, the verdict, the
// state, and a digest of the published record. With the configuration in
// the file's header this is enough to rerun the core tick by tick
// (replay.h) and to compare every output bit for bit.
//
// The field list is written once (visitTick): the binary codec, the CSV
// columns and the replay's comparison all walk it, so they cannot disagree.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/executive.h"
#include "dentibot/hal/arm_port.h"
#include "dentibot/hal/handpiece_motor.h"
#include "dentibot/hal/operator_input.h"
#include "dentibot/hal/string_pots.h"
#include "dentibot/hal/wrench_sensor.h"

namespace dentibot::firmware::blackbox {

// What the actuate task asked of the arm this tick.
enum class ArmCall : std::uint8_t { kNone = 0, kStop = 1, kVelocity = 2 };

struct TickRecord {
  std::uint64_t tick = 0;
  // --- inputs
  std::array<std::int64_t, kTaskCount> task_now_ns{};  // the clock reading each task was run with (0: not run)
  TimingFaults timing;                                 // the executive's report after the tick
  bool joints_called = false, joints_returned = false;
  hal::JointSample joints;  // the out-parameter after the call, whole
  bool pots_called = false, pots_returned = false;
  hal::StringLengthSample strings;
  bool wrench_called = false, wrench_returned = false;
  hal::WrenchSample wrench;
  bool wrench_request_called = false, wrench_request_returned = false;
  bool handpiece_read_called = false, handpiece_read_returned = false;
  hal::HandpieceState handpiece;
  bool operator_called = false, operator_returned = false;
  hal::OperatorInputSample operator_input;
  bool recorder_dropped_read = false;
  std::uint64_t recorder_dropped = 0;  // the black box's own loss counter as the controller read it
  // --- outputs (the device calls' results are inputs)
  ArmCall arm_call = ArmCall::kNone;
  std::array<double, 6> arm_qdot_rad_s{};
  bool arm_call_returned = false;
  bool handpiece_command_called = false, handpiece_command_returned = false;
  hal::HandpieceCommand handpiece_command;
  bool published = false;
  std::uint8_t verdict = 0, reason = 0, state = 0, transition = 0;
  std::uint32_t record_digest = 0;  // CRC-32 of every field of the published ControllerRecord
  // Of the published record, for the people reading the black box
  // (dentibot-blackbox plot); the digest covers them as well.
  std::array<double, 6> wrench_F{};  // compensated contact wrench on the file (N, N*m)
  double depth_m = 0.0;              // live insertion depth
  double desired_force_N = 0.0;
  double spin_rpm = 0.0;             // commanded, signed
};

// On disk (docs/blackbox.md): "DBTK", the fields of visitTick little-endian,
// then the CRC-32 (zlib's) of everything before it.
constexpr std::uint8_t kTickMagic[4] = {'D', 'B', 'T', 'K'};
std::size_t tickRecordSize();  // bytes, magic and CRC included
// Writes tickRecordSize() bytes.
void encodeTick(const TickRecord& record, std::uint8_t* out);
enum class TickDecode : std::uint8_t { kOk = 0, kBadMagic, kBadCrc };
const char* toString(TickDecode d);
// Reads tickRecordSize() bytes.
TickDecode decodeTick(const std::uint8_t* in, TickRecord& out);

// Each field's name (the CSV column: group.name, arrays name_0..5), type
// and place in the encoded record: docs/blackbox.md's table is this list
// (dentibot-blackbox --layout prints it). Tools only (allocates).
struct TickField {
  enum class Type : std::uint8_t { kU8, kU16, kU32, kU64, kI16, kI32, kI64, kF64, kFlag };
  std::string name;
  Type type;
  std::size_t offset, size;
};
const char* toString(TickField::Type t);
std::vector<TickField> tickFieldLayout();
// A field's value in an encoded record, as text (booleans 0/1, doubles
// with 17 significant digits: the value exactly).
std::string fieldValue(const std::uint8_t* encoded, const TickField& field);
// CRC-32, zlib's (the records' and the header's).
std::uint32_t crc32Of(const std::uint8_t* bytes, std::size_t n);

inline constexpr const char* kChannelNames[6] = {"0", "1", "2", "3", "4", "5"};
inline constexpr const char* kAxisNames[3] = {"x", "y", "z"};

// CRC-32 (zlib's) over a canonical little-endian encoding of every field.
std::uint32_t digest(const ControllerRecord& record);

// Walks every field in file order: v.u8/u16/u32/u64/i16/i32/i64/f64/f64s6/
// flag/enum8(group, name, reference). The names are the CSV columns (dentibot-blackbox csv).
template <typename V, typename R>
void visitHealth(V& v, const char* prefix, R& h) {
  v.enum8(prefix, "status", h.status);
  v.i64(prefix, "stamp_ns", h.stamp_ns);
  v.u32(prefix, "sequence", h.sequence);
  v.u32(prefix, "error_count", h.error_count);
  v.u32(prefix, "dropped", h.dropped);
}

template <typename V, typename T>
void visitTick(V& v, T& r) {
  v.u64("", "tick", r.tick);
  for (std::size_t i = 0; i < r.task_now_ns.size(); ++i) v.i64("now_ns", kTaskTable[i].name, r.task_now_ns[i]);
  v.flag("timing", "task_overrun", r.timing.task_overrun);
  v.flag("timing", "tick_overrun", r.timing.tick_overrun);
  v.flag("timing", "slip", r.timing.slip);
  v.i64("timing", "wake_latency_ns", r.timing.wake_latency_ns);
  v.i64("timing", "tick_work_ns", r.timing.tick_work_ns);

  v.flag("arm", "called", r.joints_called);
  v.flag("arm", "returned", r.joints_returned);
  v.f64s6("arm", "q_rad", r.joints.q_rad);
  v.i64("arm", "robot_time_us", r.joints.robot_time_us);
  v.flag("arm", "activated", r.joints.status.activated);
  v.flag("arm", "homed", r.joints.status.homed);
  v.flag("arm", "simulation", r.joints.status.simulation);
  v.flag("arm", "error", r.joints.status.error);
  v.flag("arm", "paused", r.joints.status.paused);
  v.flag("arm", "end_of_block", r.joints.status.end_of_block);
  v.flag("arm", "end_of_movement", r.joints.status.end_of_movement);
  v.u16("arm", "last_error_code", r.joints.status.last_error_code);
  visitHealth(v, "arm", r.joints.health);

  v.flag("pots", "called", r.pots_called);
  v.flag("pots", "returned", r.pots_returned);
  v.f64s6("pots", "length_m", r.strings.length_m);
  for (std::size_t i = 0; i < r.strings.counts.size(); ++i) v.i32("pots_counts", kChannelNames[i], r.strings.counts[i]);
  visitHealth(v, "pots", r.strings.health);

  v.flag("wrench", "called", r.wrench_called);
  v.flag("wrench", "returned", r.wrench_returned);
  for (std::size_t i = 0; i < r.wrench.gauges.size(); ++i) v.i16("wrench_gauge", kChannelNames[i], r.wrench.gauges[i]);
  v.u16("wrench", "status_word", r.wrench.status_word);
  for (std::size_t i = 0; i < 3; ++i) v.f64("wrench_force_S", kAxisNames[i], r.wrench.force_S[i]);
  for (std::size_t i = 0; i < 3; ++i) v.f64("wrench_torque_S", kAxisNames[i], r.wrench.torque_S[i]);
  v.flag("wrench", "saturated", r.wrench.saturated);
  visitHealth(v, "wrench", r.wrench.health);
  v.flag("wrench_request", "called", r.wrench_request_called);
  v.flag("wrench_request", "returned", r.wrench_request_returned);

  v.flag("handpiece", "called", r.handpiece_read_called);
  v.flag("handpiece", "returned", r.handpiece_read_returned);
  v.u16("handpiece", "statusword", r.handpiece.statusword);
  v.enum8("handpiece", "state", r.handpiece.state);
  v.f64("handpiece", "speed_rpm", r.handpiece.speed_rpm);
  v.f64("handpiece", "motor_current_a", r.handpiece.motor_current_a);
  v.f64("handpiece", "torque_nm", r.handpiece.torque_nm);
  v.u16("handpiece", "last_emergency_code", r.handpiece.last_emergency_code);
  visitHealth(v, "handpiece", r.handpiece.health);

  v.flag("operator", "called", r.operator_called);
  v.flag("operator", "returned", r.operator_returned);
  v.enum8("operator", "event", r.operator_input.event);
  v.u8("operator", "file_size", r.operator_input.file_size);
  v.flag("operator", "dead_man_pressed", r.operator_input.dead_man_pressed);
  visitHealth(v, "operator", r.operator_input.health);

  v.flag("recorder", "read", r.recorder_dropped_read);
  v.u64("recorder", "dropped", r.recorder_dropped);

  v.enum8("out_arm", "call", r.arm_call);
  v.f64s6("out_arm", "qdot_rad_s", r.arm_qdot_rad_s);
  v.flag("out_arm", "returned", r.arm_call_returned);
  v.flag("out_handpiece", "called", r.handpiece_command_called);
  v.flag("out_handpiece", "returned", r.handpiece_command_returned);
  v.f64("out_handpiece", "speed_rpm", r.handpiece_command.speed_rpm);
  v.enum8("out_handpiece", "direction", r.handpiece_command.direction);
  v.flag("out", "published", r.published);
  v.u8("out", "verdict", r.verdict);
  v.u8("out", "reason", r.reason);
  v.u8("out", "state", r.state);
  v.u8("out", "transition", r.transition);
  v.u32("out", "record_digest", r.record_digest);
  v.f64s6("out", "wrench_F", r.wrench_F);
  v.f64("out", "depth_m", r.depth_m);
  v.f64("out", "desired_force_N", r.desired_force_N);
  v.f64("out", "spin_rpm", r.spin_rpm);
}

}  // namespace dentibot::firmware::blackbox
