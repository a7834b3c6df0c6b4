// The robot's configuration: one TOML file, parsed and validated once at
// start-up (toml++ in its no-exceptions mode), never in the loop. Every
// problem is reported with the key's dotted path and the reason: unknown
// key, wrong type, out of range (with the range), missing device. The
// documented examples are config/bench.toml (the real bench), config/plant.toml
// (the wire-level bench) and config/absent.toml (devices that do not exist).
//
// Units: the file says them in the key names (_mm, _deg, _s, _ms, _N, _mNm);
// the struct holds SI.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dentibot/control/canal_path.h"
#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/drivers/cia402_handpiece.h"
#include "dentibot/drivers/evdev_input.h"
#include "dentibot/drivers/iio_adc.h"
#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/drivers/string_pot_driver.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/telemetry_publisher.h"

namespace dentibot::firmware::robot {

enum class RtFailurePolicy : std::uint8_t { kRefuse = 0, kDegraded };

struct RtSettings {
  bool lock_memory = true;            // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t stack_prefault_bytes = 512 * 1024;
  int priority = 80;                  // SCHED_FIFO 1..99 (0: SCHED_OTHER)
  int cpu = -1;                       // pinned CPU (-1: any)
  int cpu_dma_latency_us = 0;         // held in /dev/cpu_dma_latency while running (no deep C-states); -1: leave it
  RtFailurePolicy on_failure = RtFailurePolicy::kRefuse;
  int watchdog_missed_ticks = 5;      // ticks without progress before the safe state
  int watchdog_priority = 90;         // above the control loop
};

struct MecaEndpoint {
  std::string address = "192.168.0.100";
  std::uint16_t port = 10000;
  double connect_timeout_s = 2.0;
};

struct RobotConfig {
  // Devices.
  drivers::SocketCanConfig can;           // the one bus of the ATI board and the handpiece drive
  std::uint32_t can_bitrate = 1'000'000;  // bit/s, as set with `ip link` (docs/target.md)
  drivers::AtiDriverConfig ati;
  double handpiece_mass_kg = 0.40;        // known weight: the plausibility check at start-up
  MecaEndpoint meca;
  drivers::Meca500DriverConfig meca_driver;
  drivers::IioAdcConfig adc;
  drivers::StringPotCalibration pots;
  drivers::Cia402Config handpiece;
  drivers::EvdevInputConfig operator_input;
  bool gravity_identify = true;           // identify the handpiece's weight at start-up (SPEC 4.2)
  std::string canal_file;                 // the preoperative model (dentibot-canal output)
  control::CanalModel canal;
  // The controller.
  ControllerConfig controller;
  double inner_rate_hz = 100.0;
  double max_data_age_ms = 0.0;  // [limits] max_data_age_ms; 0: two ticks
  int outer_divider = 5;
  RtSettings rt;
  // [telemetry]: outbound UDP records for the people watching (docs/telemetry.md).
  std::vector<TelemetryDestination> telemetry;
  // [blackbox]: every tick recorded (docs/blackbox.md), one file per run in
  // `directory` (none: not recorded, and the run says so).
  std::string blackbox_directory;
  double blackbox_fsync_period_s = 1.0;
  double bring_up_timeout_s = 5.0;        // every device up within this, or a named failure
};

struct ConfigProblems {
  std::vector<std::string> messages;      // "devices.can.interfce: unknown key (did you mean interface?)"
  bool ok() const { return messages.empty(); }
};

// Parses TOML text (source names it in messages); the struct is filled as
// far as it could be. False with problems listed.
bool parseRobotConfig(const std::string& text, const char* source, RobotConfig& config, ConfigProblems& problems);
// Reads and parses a file; a missing, unreadable or non-regular file is a problem.
bool loadRobotConfig(const char* path, RobotConfig& config, ConfigProblems& problems);

}  // namespace dentibot::firmware::robot
