// A CiA 402 servo drive on a CAN bus, as the handpiece's drive behaves:
// NMT (boot-up heartbeat, pre-operational, operational, stopped), expedited
// SDO read/write of a small object dictionary (the objects a profile
// velocity drive has, PDO communication and mapping), RPDO1/TPDO1 laid out
// by whatever mapping was written, the power state machine driven by the
// controlword, a first-order speed response limited by the profile
// acceleration (and the quick-stop deceleration), a heartbeat and TPDO1 on
// their timers, EMCY on a fault. Written from CiA 301/402 on its own — it
// shares no code with the driver it tests.
//
// Seams for tests and the wire-level bench: injectFault (EMCY + Fault),
// silence (no heartbeat, no PDO), a drive that aborts an SDO write.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::sim {

struct Cia402DriveConfig {
  std::uint8_t node_id = 1;
  double units_per_rpm = 1.0;   // velocity units per file rpm
  double rated_torque_nm = 0.05;
  double speed_time_constant = 0.02;  // s, below the acceleration limit
  bool send_boot_up = true;
};

class Cia402DriveEmulator {
 public:
  enum class PowerState : std::uint8_t {
    kSwitchOnDisabled, kReadyToSwitchOn, kSwitchedOn, kOperationEnabled, kQuickStopActive, kFault
  };

  Cia402DriveEmulator(hal::CanBus& bus, const Cia402DriveConfig& config);

  // Advance to t (seconds since power-up): handle received frames, move the
  // motor, send what the timers ask for.
  void step(double t);

  void injectFault(std::uint16_t emcy_code);
  void setSilent(bool silent) { silent_ = silent; }
  void setAbortOn(std::uint16_t index) { abort_index_ = index; }
  void setLoadTorque(double torque_nm) { load_torque_nm_ = torque_nm; }

  PowerState powerState() const { return power_; }
  std::uint8_t nmtState() const { return nmt_; }
  double speedRpm() const { return speed_rpm_; }
  std::int8_t mode() const { return mode_; }
  std::uint32_t sdoWrites() const { return sdo_writes_; }
  std::uint16_t statusword() const;

 private:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;  // bytes
    std::uint32_t value;
    bool writable;
  };
  Entry* find(std::uint16_t index, std::uint8_t sub);
  std::uint32_t get(std::uint16_t index, std::uint8_t sub);
  void onFrame(const hal::CanFrame& f);
  void onSdo(const hal::CanFrame& f);
  void onRpdo(const hal::CanFrame& f);
  void onControlword(std::uint16_t cw);
  void send(std::uint32_t id, const std::uint8_t* data, std::uint8_t len);
  void sendTpdo();

  hal::CanBus& bus_;
  Cia402DriveConfig cfg_;
  std::array<Entry, 40> od_{};
  std::size_t od_count_ = 0;
  PowerState power_ = PowerState::kSwitchOnDisabled;
  std::uint8_t nmt_ = 0x7F;  // pre-operational after boot-up
  std::int8_t mode_ = 0;
  std::uint16_t controlword_ = 0;
  std::int32_t target_ = 0;
  double speed_rpm_ = 0.0;
  double load_torque_nm_ = 0.0;
  double t_ = -1.0, next_heartbeat_ = 0.0, next_tpdo_ = 0.0;
  bool booted_ = false, silent_ = false;
  std::uint16_t abort_index_ = 0;
  std::uint32_t sdo_writes_ = 0;
};

}  // namespace dentibot::sim
