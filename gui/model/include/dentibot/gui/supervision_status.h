// What the supervision panel says about one telemetry record (docs/gui.md):
// the procedure state, the supervisor's verdict and its reason, the depth
// against the canal length, force and torque against the S2 limits, the
// tracking error, and the alarms, each with its level. The words are the
// controller's own names (fsm::toString), as dentibot-telemetry prints them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dentibot/firmware/telemetry_record.h"

namespace dentibot::gui {

struct Alarm {
  enum class Level : std::uint8_t { kNotice = 0, kWarning, kCritical };
  Level level = Level::kNotice;
  std::string text;
};

struct SupervisionStatus {
  std::string state;    // "cleaning-shaping"
  std::string verdict;  // "ok", "hrc", "freeze"
  std::string reason;   // the supervisor's reason ("none" when ok)
  double depth_mm = 0.0, canal_length_mm = 0.0;  // canal length 0: no canal model
  double apical_force_N = 0.0, force_limit_N = 0.0;    // apical force: -F_z on the file
  double axial_torque_Nm = 0.0, torque_limit_Nm = 0.0; // |M_z|
  double lateral_error_mm = 0.0, axial_error_mm = 0.0, rotation_error_deg = 0.0;
  std::vector<Alarm> alarms;  // most severe first
};

// Fraction of an S2 limit at which the panel warns.
constexpr double kS2WarningFraction = 0.8;

SupervisionStatus supervisionStatus(const firmware::telemetry::Record& record);

const char* toString(Alarm::Level level);

}  // namespace dentibot::gui
