#include "dentibot/drivers/cia402_handpiece.h"

#include <cmath>

namespace dentibot::drivers {

using namespace canopen;

const char* toString(Cia402DriverState s) {
  switch (s) {
    case Cia402DriverState::kPreOperational: return "pre-operational";
    case Cia402DriverState::kConfigure: return "configure";
    case Cia402DriverState::kStart: return "start";
    case Cia402DriverState::kEnable: return "enable";
    case Cia402DriverState::kRun: return "run";
    case Cia402DriverState::kFault: return "fault";
    case Cia402DriverState::kFailed: return "failed";
  }
  return "unknown";
}

const char* toString(Cia402Fault f) {
  switch (f) {
    case Cia402Fault::kNone: return "none";
    case Cia402Fault::kSdoTimeout: return "SDO step unanswered";
    case Cia402Fault::kSdoAbort: return "SDO write aborted by the drive";
    case Cia402Fault::kEnableTimeout: return "drive did not reach operation enabled";
    case Cia402Fault::kEmergency: return "EMCY from the drive";
    case Cia402Fault::kDriveFault: return "drive in fault";
    case Cia402Fault::kQuickStop: return "drive in quick stop";
    case Cia402Fault::kHeartbeatLost: return "heartbeat lost";
    case Cia402Fault::kPdoTimeout: return "TPDO1 stale";
    case Cia402Fault::kBusError: return "CAN bus error";
    case Cia402Fault::kLeftOperationEnabled: return "drive left operation enabled";
  }
  return "unknown";
}

Cia402Handpiece::Cia402Handpiece(hal::CanBus& bus, const hal::Clock& clock, const Cia402Config& config)
    : bus_(bus), clock_(clock), cfg_(config) {
  std::size_t n = 0;
  const auto add = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size) {
    if (n < steps_.size()) steps_[n++] = SdoStep{i, s, v, size};
  };
  add(kModesOfOperation, 0, static_cast<std::uint8_t>(kProfileVelocityMode), 1);
  add(kProfileAcceleration, 0, cfg_.profile_acceleration, 4);
  add(kProfileDeceleration, 0, cfg_.profile_acceleration, 4);
  add(kQuickStopDeceleration, 0, cfg_.quick_stop_deceleration, 4);
  add(kProducerHeartbeat, 0, cfg_.heartbeat_ms, 2);
  if (cfg_.configure_pdo_mapping) {
    // Disable, remap, set the COB-ID and enable (CiA 301 PDO mapping procedure).
    add(kRpdo1Comm, 1, 0x80000000U | rpdoId(), 4);
    add(kRpdo1Map, 0, 0, 1);
    add(kRpdo1Map, 1, mapEntry(kControlword, 0, 16), 4);
    add(kRpdo1Map, 2, mapEntry(kTargetVelocity, 0, 32), 4);
    add(kRpdo1Map, 0, 2, 1);
    add(kRpdo1Comm, 2, 0xFF, 1);  // asynchronous: acts on reception
    add(kRpdo1Comm, 1, rpdoId(), 4);
    add(kTpdo1Comm, 1, 0x80000000U | tpdoId(), 4);
    add(kTpdo1Map, 0, 0, 1);
    add(kTpdo1Map, 1, mapEntry(kStatusword, 0, 16), 4);
    add(kTpdo1Map, 2, mapEntry(kVelocityActual, 0, 32), 4);
    add(kTpdo1Map, 3, mapEntry(kTorqueActual, 0, 16), 4);
    add(kTpdo1Map, 0, 3, 1);
    add(kTpdo1Comm, 2, 0xFF, 1);
    add(kTpdo1Comm, 5, cfg_.tpdo_event_ms, 2);
    add(kTpdo1Comm, 1, tpdoId(), 4);
  }
  step_count_ = n;
}

void Cia402Handpiece::enter(Cia402DriverState s, hal::TimeNs now) {
  state_ = s;
  step_sent_ = false;
  deadline_ns_ = now + (s == Cia402DriverState::kEnable ? cfg_.enable_timeout_ns : cfg_.step_timeout_ns);
}

void Cia402Handpiece::fail(Cia402Fault f, hal::TimeNs now) {
  fault_ = f;
  ++errors_;
  (void)quickStop();
  enter(Cia402DriverState::kFailed, now);
}

void Cia402Handpiece::toFault(Cia402Fault f, hal::TimeNs now) {
  if (state_ == Cia402DriverState::kFault || state_ == Cia402DriverState::kFailed) return;
  fault_ = f;
  ++errors_;
  (void)quickStop();
  enter(Cia402DriverState::kFault, now);
}

bool Cia402Handpiece::quickStop() {
  target_ = 0;
  return sendRpdo(kCwQuickStop, 0);
}

bool Cia402Handpiece::sendRpdo(std::uint16_t controlword, std::int32_t velocity) {
  return bus_.send(encodeRpdo1(rpdoId(), Rpdo1{controlword, velocity})) == hal::CanIoResult::kOk;
}

void Cia402Handpiece::resetFault() {
  if (state_ != Cia402DriverState::kFault) return;
  fault_ = Cia402Fault::kNone;
  fault_reset_sent_ = false;
  target_ = 0;
  enter(Cia402DriverState::kEnable, clock_.now());
}

void Cia402Handpiece::handle(const hal::CanFrame& f, hal::TimeNs now) {
  NmtState nmt_state{};
  Emergency e;
  Tpdo1 t;
  if (decodeHeartbeat(cfg_.node_id, f, nmt_state)) {
    heartbeat_ns_ = now;
    have_heartbeat_ = true;
    if (state_ == Cia402DriverState::kRun && nmt_state != NmtState::kOperational) toFault(Cia402Fault::kHeartbeatLost, now);
    return;
  }
  if (decodeEmergency(cfg_.node_id, f, e)) {
    if (e.error_code == 0) return;  // "error reset / no error"
    emcy_ = e;
    toFault(Cia402Fault::kEmergency, now);
    return;
  }
  if (f.id == tpdoId() && decodeTpdo1(f, t)) {
    tpdo_ = t;
    have_tpdo_ = true;
    tpdo_ns_ = now;
    ++sequence_;
    if (state_ == Cia402DriverState::kRun) {
      const hal::Cia402State s = hal::decodeCia402State(t.statusword);
      if (s == hal::Cia402State::kFault || s == hal::Cia402State::kFaultReactionActive) {
        toFault(Cia402Fault::kDriveFault, now);
      } else if (s == hal::Cia402State::kQuickStopActive) {
        toFault(Cia402Fault::kQuickStop, now);
      } else if (s != hal::Cia402State::kOperationEnabled) {
        toFault(Cia402Fault::kLeftOperationEnabled, now);
      }
    }
    return;
  }
  const SdoReply r = decodeSdoReply(cfg_.node_id, f);
  if (r.kind == SdoReplyKind::kNone || state_ != Cia402DriverState::kConfigure || step_ >= step_count_) return;
  const SdoStep& s = steps_[step_];
  if (r.index != s.index || r.subindex != s.subindex) return;  // not this step's answer
  if (r.kind == SdoReplyKind::kAbort) {
    abort_code_ = r.value;
    fail(Cia402Fault::kSdoAbort, now);
    return;
  }
  if (r.kind == SdoReplyKind::kDownloadOk) {
    ++step_;
    step_sent_ = false;
    deadline_ns_ = now + cfg_.step_timeout_ns;
  }
}

void Cia402Handpiece::sendStep(hal::TimeNs now) {
  if (step_sent_) return;
  const SdoStep& s = steps_[step_];
  if (bus_.send(sdoDownload(cfg_.node_id, s.index, s.subindex, s.value, s.size)) != hal::CanIoResult::kOk) {
    fail(Cia402Fault::kBusError, now);
    return;
  }
  step_sent_ = true;
}

void Cia402Handpiece::enableStep(hal::TimeNs now) {
  if (!have_tpdo_) {
    // Before the first TPDO: ask for the walk's first step (a drive in
    // switch-on-disabled answers it, and its TPDO tells the state).
    if (!step_sent_) step_sent_ = sendRpdo(kCwShutdown, 0);
    return;
  }
  switch (hal::decodeCia402State(tpdo_.statusword)) {
    case hal::Cia402State::kOperationEnabled:
      enter(Cia402DriverState::kRun, now);
      return;
    case hal::Cia402State::kFault:
      if (!fault_reset_sent_) fault_reset_sent_ = sendRpdo(kCwFaultReset, 0);
      else (void)sendRpdo(0, 0);  // the reset acts on the rising edge of bit 7
      return;
    case hal::Cia402State::kSwitchOnDisabled:
    case hal::Cia402State::kQuickStopActive:
      (void)sendRpdo(kCwShutdown, 0);
      return;
    case hal::Cia402State::kReadyToSwitchOn:
      (void)sendRpdo(kCwSwitchOn, 0);
      return;
    case hal::Cia402State::kSwitchedOn:
      (void)sendRpdo(kCwEnableOperation, 0);
      return;
    default:
      return;  // not ready yet, or a fault reaction in progress
  }
}

void Cia402Handpiece::poll() {
  const hal::TimeNs now = clock_.now();
  hal::CanFrame f;
  int drained = 0;
  for (; drained < 64; ++drained) {
    const hal::CanIoResult rc = bus_.receive(f, 0);
    if (rc == hal::CanIoResult::kOk) {
      handle(f, now);
    } else {
      if (rc == hal::CanIoResult::kClosed || rc == hal::CanIoResult::kBusError) {
        if (state_ == Cia402DriverState::kRun) toFault(Cia402Fault::kBusError, now);
      }
      break;
    }
  }
  if (!started_) {
    started_ = true;
    (void)bus_.send(nmt(NmtCommand::kPreOperational, cfg_.node_id));
    step_ = 0;
    enter(Cia402DriverState::kConfigure, now);
  }
  switch (state_) {
    case Cia402DriverState::kPreOperational:
      break;
    case Cia402DriverState::kConfigure:
      if (step_ >= step_count_) {
        if (bus_.send(nmt(NmtCommand::kStart, cfg_.node_id)) != hal::CanIoResult::kOk) {
          fail(Cia402Fault::kBusError, now);
          break;
        }
        enter(Cia402DriverState::kStart, now);
        heartbeat_ns_ = now;
        break;
      }
      if (now > deadline_ns_) {
        fail(Cia402Fault::kSdoTimeout, now);
        break;
      }
      sendStep(now);
      break;
    case Cia402DriverState::kStart:
      enter(Cia402DriverState::kEnable, now);
      [[fallthrough]];
    case Cia402DriverState::kEnable:
      if (now > deadline_ns_) {
        fail(Cia402Fault::kEnableTimeout, now);
        break;
      }
      enableStep(now);
      break;
    case Cia402DriverState::kRun: {
      const hal::TimeNs hb_limit = static_cast<hal::TimeNs>(cfg_.heartbeat_ms) * 1'000'000 * cfg_.heartbeat_misses;
      if (cfg_.heartbeat_ms > 0 && now - heartbeat_ns_ > hb_limit) {
        toFault(Cia402Fault::kHeartbeatLost, now);
      } else if (now - tpdo_ns_ > cfg_.tpdo_timeout_ns) {
        toFault(Cia402Fault::kPdoTimeout, now);
      }
      break;
    }
    case Cia402DriverState::kFault:
    case Cia402DriverState::kFailed:
      break;
  }
}

bool Cia402Handpiece::command(const hal::HandpieceCommand& cmd) {
  poll();
  if (state_ != Cia402DriverState::kRun) {
    // Never anything but a stop outside Run.
    (void)sendRpdo(state_ == Cia402DriverState::kEnable ? kCwShutdown : kCwQuickStop, 0);
    return false;
  }
  double rpm = std::isfinite(cmd.speed_rpm) ? std::fmin(std::fabs(cmd.speed_rpm), cfg_.max_speed_rpm) : 0.0;
  if (cmd.direction == hal::SpinDirection::kStopped) rpm = 0.0;
  if (cmd.direction == hal::SpinDirection::kReverse) rpm = -rpm;
  target_ = static_cast<std::int32_t>(std::lround(rpm * cfg_.velocity_units_per_rpm));
  if (!sendRpdo(kCwEnableOperation, target_)) {
    toFault(Cia402Fault::kBusError, clock_.now());
    return false;
  }
  return true;
}

bool Cia402Handpiece::read(hal::HandpieceState& s) {
  poll();
  const hal::TimeNs now = clock_.now();
  s.statusword = tpdo_.statusword;
  s.state = have_tpdo_ ? hal::decodeCia402State(tpdo_.statusword) : hal::Cia402State::kUnknown;
  s.speed_rpm = static_cast<double>(tpdo_.velocity_actual) / cfg_.velocity_units_per_rpm;
  s.torque_nm = static_cast<double>(tpdo_.torque_actual) * 1e-3 * cfg_.rated_torque_nm;
  s.last_emergency_code = emcy_.error_code;
  s.health.stamp_ns = tpdo_ns_;
  s.health.sequence = sequence_;
  s.health.error_count = errors_;
  if (state_ == Cia402DriverState::kFault || state_ == Cia402DriverState::kFailed) {
    s.health.status = hal::DeviceStatus::kDeviceError;
  } else if (state_ != Cia402DriverState::kRun) {
    s.health.status = hal::DeviceStatus::kNotStarted;
  } else if (now - tpdo_ns_ > cfg_.tpdo_timeout_ns) {
    s.health.status = hal::DeviceStatus::kStale;
  } else {
    s.health.status = hal::DeviceStatus::kOk;
  }
  return have_tpdo_;
}

}  // namespace dentibot::drivers
