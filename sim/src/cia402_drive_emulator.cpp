#include "dentibot/sim/cia402_drive_emulator.h"

#include <cmath>

namespace dentibot::sim {

namespace {
// Little-endian field access, CANopen's byte order.
std::uint32_t le(const std::uint8_t* p, int n) {
  std::uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
void putLe(std::uint8_t* p, std::uint32_t v, int n) {
  for (int i = 0; i < n; ++i) {
    p[i] = static_cast<std::uint8_t>(v & 0xFFU);
    v >>= 8;
  }
}
}  // namespace

Cia402DriveEmulator::Cia402DriveEmulator(hal::CanBus& bus, const Cia402DriveConfig& config) : bus_(bus), cfg_(config) {
  const std::uint32_t node = cfg_.node_id;
  const Entry entries[] = {
      {0x1017, 0, 2, 0, true},                      // producer heartbeat time, ms (0: off)
      {0x1400, 1, 4, 0x200 + node, true},            // RPDO1 COB-ID
      {0x1400, 2, 1, 0xFF, true},
      {0x1600, 0, 1, 2, true},                       // RPDO1 mapping: controlword, target velocity
      {0x1600, 1, 4, 0x60400010, true},
      {0x1600, 2, 4, 0x60FF0020, true},
      {0x1600, 3, 4, 0, true},
      {0x1800, 1, 4, 0x180 + node, true},            // TPDO1 COB-ID
      {0x1800, 2, 1, 0xFF, true},
      {0x1800, 5, 2, 0, true},                       // event timer, ms
      {0x1A00, 0, 1, 2, true},                       // TPDO1 mapping: statusword, velocity actual
      {0x1A00, 1, 4, 0x60410010, true},
      {0x1A00, 2, 4, 0x606C0020, true},
      {0x1A00, 3, 4, 0, true},
      {0x6040, 0, 2, 0, true},
      {0x6041, 0, 2, 0, false},
      {0x6060, 0, 1, 0, true},
      {0x6061, 0, 1, 0, false},
      {0x606C, 0, 4, 0, false},
      {0x6077, 0, 2, 0, false},
      {0x6083, 0, 4, 10000, true},
      {0x6084, 0, 4, 10000, true},
      {0x6085, 0, 4, 50000, true},
      {0x60FF, 0, 4, 0, true},
  };
  for (const Entry& e : entries) od_[od_count_++] = e;
}

Cia402DriveEmulator::Entry* Cia402DriveEmulator::find(std::uint16_t index, std::uint8_t sub) {
  for (std::size_t i = 0; i < od_count_; ++i)
    if (od_[i].index == index && od_[i].sub == sub) return &od_[i];
  return nullptr;
}

std::uint32_t Cia402DriveEmulator::get(std::uint16_t index, std::uint8_t sub) {
  const Entry* e = find(index, sub);
  return e != nullptr ? e->value : 0;
}

std::uint16_t Cia402DriveEmulator::statusword() const {
  switch (power_) {
    case PowerState::kSwitchOnDisabled: return 0x0250;  // bit 6, remote (9), voltage enabled (4)
    case PowerState::kReadyToSwitchOn: return 0x0231;
    case PowerState::kSwitchedOn: return 0x0233;
    case PowerState::kOperationEnabled: return 0x0237;
    case PowerState::kQuickStopActive: return 0x0217;
    case PowerState::kFault: return 0x0218;
  }
  return 0;
}

void Cia402DriveEmulator::send(std::uint32_t id, const std::uint8_t* data, std::uint8_t len) {
  if (silent_) return;  // a node that has gone quiet answers nothing
  hal::CanFrame f;
  f.id = id;
  f.len = len;
  for (int i = 0; i < len; ++i) f.data[i] = data[i];
  (void)bus_.send(f);
}

void Cia402DriveEmulator::injectFault(std::uint16_t emcy_code) {
  power_ = PowerState::kFault;
  std::uint8_t d[8] = {};
  putLe(d, emcy_code, 2);
  d[2] = 0x01;  // generic error
  send(0x080U + cfg_.node_id, d, 8);
}

void Cia402DriveEmulator::onControlword(std::uint16_t cw) {
  const bool fault_reset_edge = (cw & 0x80) != 0 && (controlword_ & 0x80) == 0;
  controlword_ = cw;
  const bool ev = (cw & 0x02) != 0, qs = (cw & 0x04) != 0, so = (cw & 0x01) != 0, eo = (cw & 0x08) != 0;
  switch (power_) {
    case PowerState::kFault:
      if (fault_reset_edge) power_ = PowerState::kSwitchOnDisabled;
      break;
    case PowerState::kSwitchOnDisabled:
      if (ev && qs && !so) power_ = PowerState::kReadyToSwitchOn;
      break;
    case PowerState::kReadyToSwitchOn:
      if (!ev) power_ = PowerState::kSwitchOnDisabled;
      else if (!qs) power_ = PowerState::kSwitchOnDisabled;
      else if (so) power_ = eo ? PowerState::kOperationEnabled : PowerState::kSwitchedOn;
      break;
    case PowerState::kSwitchedOn:
      if (!ev || !qs) power_ = PowerState::kSwitchOnDisabled;
      else if (!so) power_ = PowerState::kReadyToSwitchOn;
      else if (eo) power_ = PowerState::kOperationEnabled;
      break;
    case PowerState::kOperationEnabled:
      if (!ev) power_ = PowerState::kSwitchOnDisabled;
      else if (!qs) power_ = PowerState::kQuickStopActive;
      else if (!so) power_ = PowerState::kReadyToSwitchOn;
      else if (!eo) power_ = PowerState::kSwitchedOn;
      break;
    case PowerState::kQuickStopActive:
      // Stays until the motor is at rest, then the drive disables (option code 2).
      if (!ev) power_ = PowerState::kSwitchOnDisabled;
      break;
  }
}

void Cia402DriveEmulator::onSdo(const hal::CanFrame& f) {
  if (f.len != 8) return;
  const std::uint8_t cmd = f.data[0];
  const std::uint16_t index = static_cast<std::uint16_t>(le(f.data + 1, 2));
  const std::uint8_t sub = f.data[3];
  std::uint8_t r[8] = {};
  r[1] = f.data[1];
  r[2] = f.data[2];
  r[3] = sub;
  const auto abort = [&](std::uint32_t code) {
    r[0] = 0x80;
    putLe(r + 4, code, 4);
    send(0x580U + cfg_.node_id, r, 8);
  };
  Entry* e = find(index, sub);
  const int ccs = cmd >> 5;
  if (ccs == 1) {  // download
    if ((cmd & 0x03) != 0x03) return abort(0x05040001);  // only expedited with size
    const int bytes = 4 - ((cmd >> 2) & 0x03);
    if (e == nullptr) return abort(find(index, 0) != nullptr ? 0x06090011 : 0x06020000);
    if (!e->writable) return abort(0x06010002);
    if (bytes != e->size) return abort(0x06070010);
    if (index == abort_index_) return abort(0x08000022);
    if (nmt_ == 0x05 && (index == 0x1600 || index == 0x1A00)) return abort(0x08000022);
    e->value = le(f.data + 4, bytes);
    ++sdo_writes_;
    if (index == 0x6060) mode_ = static_cast<std::int8_t>(e->value);
    if (index == 0x6040) onControlword(static_cast<std::uint16_t>(e->value));
    r[0] = 0x60;
    send(0x580U + cfg_.node_id, r, 8);
    return;
  }
  if (ccs == 2) {  // upload
    if (e == nullptr) return abort(0x06020000);
    const std::uint32_t v = index == 0x6041 ? statusword() : e->value;
    r[0] = static_cast<std::uint8_t>(0x43 | ((4 - e->size) << 2));
    putLe(r + 4, v, e->size);
    send(0x580U + cfg_.node_id, r, 8);
    return;
  }
  abort(0x05040001);
}

void Cia402DriveEmulator::onRpdo(const hal::CanFrame& f) {
  if (nmt_ != 0x05) return;  // PDOs only when operational
  const std::uint32_t n = get(0x1600, 0);
  int offset = 0;
  for (std::uint8_t i = 1; i <= n && i <= 3; ++i) {
    const std::uint32_t m = get(0x1600, i);
    const int bytes = static_cast<int>(m & 0xFF) / 8;
    if (offset + bytes > f.len) return;  // shorter than the mapping: ignored
    const std::uint32_t v = le(f.data + offset, bytes);
    const std::uint16_t index = static_cast<std::uint16_t>(m >> 16);
    if (index == 0x6040) onControlword(static_cast<std::uint16_t>(v));
    if (index == 0x60FF) target_ = static_cast<std::int32_t>(v);
    offset += bytes;
  }
}

void Cia402DriveEmulator::onFrame(const hal::CanFrame& f) {
  if ((f.id & (hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag | hal::CanFrame::kErrFlag)) != 0) return;
  const std::uint32_t id = f.id & hal::CanFrame::kSffMask;
  if (id == 0 && f.len == 2 && (f.data[1] == cfg_.node_id || f.data[1] == 0)) {
    switch (f.data[0]) {
      case 0x01: nmt_ = 0x05; break;
      case 0x02: nmt_ = 0x04; break;
      case 0x80: nmt_ = 0x7F; break;
      case 0x81:
      case 0x82: booted_ = false; nmt_ = 0x7F; break;
      default: break;
    }
    return;
  }
  if (id == 0x600U + cfg_.node_id && nmt_ != 0x04) return onSdo(f);
  const std::uint32_t rpdo = get(0x1400, 1);
  if ((rpdo & 0x80000000U) == 0 && id == (rpdo & 0x7FF)) onRpdo(f);
}

void Cia402DriveEmulator::sendTpdo() {
  const std::uint32_t tpdo = get(0x1800, 1);
  if ((tpdo & 0x80000000U) != 0) return;
  std::uint8_t d[8] = {};
  int offset = 0;
  const std::uint32_t n = get(0x1A00, 0);
  for (std::uint8_t i = 1; i <= n && i <= 3; ++i) {
    const std::uint32_t m = get(0x1A00, i);
    const int bytes = static_cast<int>(m & 0xFF) / 8;
    if (offset + bytes > 8) break;
    std::uint32_t v = 0;
    switch (m >> 16) {
      case 0x6041: v = statusword(); break;
      case 0x606C: v = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(speed_rpm_ * cfg_.units_per_rpm))); break;
      case 0x6077: {
        const double pm = std::fmax(-32768.0, std::fmin(32767.0, load_torque_nm_ / cfg_.rated_torque_nm * 1000.0));
        v = static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(pm)));
        break;
      }
      default: break;
    }
    putLe(d + offset, v, bytes);
    offset += bytes;
  }
  send(tpdo & 0x7FF, d, static_cast<std::uint8_t>(offset));
}

void Cia402DriveEmulator::step(double t) {
  const double dt = t_ < 0 ? 0.0 : t - t_;
  t_ = t;
  if (!booted_ && cfg_.send_boot_up && !silent_) {
    const std::uint8_t boot = 0x00;
    send(0x700U + cfg_.node_id, &boot, 1);
    next_heartbeat_ = t;
    next_tpdo_ = t;
  }
  booted_ = true;
  hal::CanFrame f;
  for (int i = 0; i < 64 && bus_.receive(f, 0) == hal::CanIoResult::kOk; ++i) onFrame(f);
  // The motor: toward the target in operation enabled, toward rest otherwise,
  // at most the profile (or quick-stop) acceleration.
  double goal = 0.0;
  if (power_ == PowerState::kOperationEnabled && mode_ == 3) goal = static_cast<double>(target_) / cfg_.units_per_rpm;
  const double accel_units = static_cast<double>(power_ == PowerState::kQuickStopActive ? get(0x6085, 0)
                                                 : goal == 0.0 ? get(0x6084, 0) : get(0x6083, 0));
  const double max_step = accel_units / cfg_.units_per_rpm * dt;
  double change = cfg_.speed_time_constant > 0 ? (goal - speed_rpm_) * std::fmin(1.0, dt / cfg_.speed_time_constant)
                                               : goal - speed_rpm_;
  change = std::fmax(-max_step, std::fmin(max_step, change));
  if (power_ == PowerState::kFault || power_ == PowerState::kSwitchOnDisabled) change = -speed_rpm_;  // coasts: modelled as stopped
  speed_rpm_ += change;
  if (power_ == PowerState::kQuickStopActive && std::fabs(speed_rpm_) < 1e-6) power_ = PowerState::kSwitchOnDisabled;
  if (silent_) return;
  const double hb = static_cast<double>(get(0x1017, 0)) * 1e-3;
  if (hb > 0 && t >= next_heartbeat_) {
    send(0x700U + cfg_.node_id, &nmt_, 1);
    next_heartbeat_ = t + hb;
  }
  const double ev = static_cast<double>(get(0x1800, 5)) * 1e-3;
  if (nmt_ == 0x05 && ev > 0 && t >= next_tpdo_) {
    sendTpdo();
    next_tpdo_ = t + ev;
  }
}

}  // namespace dentibot::sim
