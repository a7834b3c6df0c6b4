// The handpiece's drive, a CiA 402 node in profile velocity mode on a
// hal::CanBus, as hal::HandpieceMotor. An explicit state machine:
//   PreOperational  NMT enter pre-operational
//   Configure       expedited SDO writes, each answered before the next:
//                   mode 3, profile acceleration/deceleration, quick-stop
//                   deceleration, heartbeat producer time, and (unless the
//                   drive's mapping is fixed) RPDO1 = controlword + target
//                   velocity, TPDO1 = statusword + velocity + torque actual
//                   with an event timer
//   Start           NMT start
//   Enable          controlword walk: Shutdown -> Switch on -> Enable
//                   operation (Fault reset once when the drive is in Fault)
//   Run             RPDO1 each command(); TPDO1 gives state, speed, torque
//   Fault           an EMCY, a fault or quick-stop statusword, a lost
//                   heartbeat or stale TPDO, a refused command: quick stop
//                   with target 0 is sent, commands are refused until
//                   resetFault() (an operator action)
//   Failed          bring-up did not finish (a step unanswered or aborted)
// Every step has a deadline; poll() advances the machine and drains the bus
// without blocking; read() and command() poll. No heap, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/drivers/cia402_codec.h"
#include "dentibot/hal/clock.h"
#include "dentibot/hal/handpiece_motor.h"

namespace dentibot::drivers {

struct Cia402Config {
  std::uint8_t node_id = 1;
  bool configure_pdo_mapping = true;      // false: the drive's own mapping is already RPDO1/TPDO1 as above
  std::uint32_t rpdo1_cob_id = 0;         // 0: 0x200 + node
  std::uint32_t tpdo1_cob_id = 0;         // 0: 0x180 + node
  double velocity_units_per_rpm = 1.0;    // drive velocity units per file rpm (gear and unit scaling)
  double rated_torque_nm = 0.05;          // N*m at the file for 1000 per mille
  double max_speed_rpm = 1000.0;          // commands are clamped to this
  std::uint32_t profile_acceleration = 20000;   // drive units per s
  std::uint32_t quick_stop_deceleration = 100000;
  std::uint16_t heartbeat_ms = 50;        // the drive's producer time
  std::uint8_t tpdo_event_ms = 10;        // TPDO1 event timer
  int heartbeat_misses = 3;               // heartbeat periods without one -> Fault
  hal::TimeNs tpdo_timeout_ns = 50'000'000;
  hal::TimeNs step_timeout_ns = 200'000'000;     // each SDO or NMT step
  hal::TimeNs enable_timeout_ns = 1'000'000'000;
};

enum class Cia402DriverState : std::uint8_t {
  kPreOperational = 0, kConfigure, kStart, kEnable, kRun, kFault, kFailed
};
const char* toString(Cia402DriverState s);

// Why the driver left Run or bring-up failed.
enum class Cia402Fault : std::uint8_t {
  kNone = 0, kSdoTimeout, kSdoAbort, kEnableTimeout, kEmergency, kDriveFault, kQuickStop, kHeartbeatLost,
  kPdoTimeout, kBusError, kLeftOperationEnabled
};
const char* toString(Cia402Fault f);

class Cia402Handpiece final : public hal::HandpieceMotor {
 public:
  Cia402Handpiece(hal::CanBus& bus, const hal::Clock& clock, const Cia402Config& config);

  void poll();
  bool command(const hal::HandpieceCommand& cmd) override;
  bool read(hal::HandpieceState& state) override;
  // Operator action after a fault: fault reset and the enable walk again.
  void resetFault();
  // Immediate stop: quick stop, target 0 (also what Fault sends).
  bool quickStop();

  Cia402DriverState state() const { return state_; }
  Cia402Fault fault() const { return fault_; }
  std::uint32_t lastAbortCode() const { return abort_code_; }
  const canopen::Emergency& lastEmergency() const { return emcy_; }

 private:
  struct SdoStep {
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint32_t value;
    std::uint8_t size;
  };
  void enter(Cia402DriverState s, hal::TimeNs now);
  void fail(Cia402Fault f, hal::TimeNs now);
  void toFault(Cia402Fault f, hal::TimeNs now);
  void handle(const hal::CanFrame& f, hal::TimeNs now);
  void sendStep(hal::TimeNs now);
  void enableStep(hal::TimeNs now);
  bool sendRpdo(std::uint16_t controlword, std::int32_t velocity);
  std::uint32_t rpdoId() const { return cfg_.rpdo1_cob_id != 0 ? cfg_.rpdo1_cob_id : canopen::kRpdo1Base + cfg_.node_id; }
  std::uint32_t tpdoId() const { return cfg_.tpdo1_cob_id != 0 ? cfg_.tpdo1_cob_id : canopen::kTpdo1Base + cfg_.node_id; }

  hal::CanBus& bus_;
  const hal::Clock& clock_;
  Cia402Config cfg_;
  Cia402DriverState state_ = Cia402DriverState::kPreOperational;
  Cia402Fault fault_ = Cia402Fault::kNone;
  hal::TimeNs deadline_ns_ = 0;
  bool started_ = false;
  std::array<SdoStep, 24> steps_{};
  std::size_t step_count_ = 0, step_ = 0;
  bool step_sent_ = false;
  bool fault_reset_sent_ = false;
  std::uint32_t abort_code_ = 0;
  canopen::Emergency emcy_;
  canopen::Tpdo1 tpdo_;
  bool have_tpdo_ = false;
  hal::TimeNs tpdo_ns_ = 0, heartbeat_ns_ = 0;
  bool have_heartbeat_ = false;
  std::int32_t target_ = 0;
  std::uint32_t sequence_ = 0, errors_ = 0;
};

}  // namespace dentibot::drivers
