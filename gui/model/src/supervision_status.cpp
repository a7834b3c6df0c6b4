#include "dentibot/gui/supervision_status.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dentibot/control/ptm.h"
#include "dentibot/control/spatial.h"
#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/fsm/safety_supervisor.h"

namespace dentibot::gui {

namespace telemetry = firmware::telemetry;

namespace {

std::string printed(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

// An S2 quantity against its limit: a warning from kS2WarningFraction on,
// critical at the limit.
void checkLimit(std::vector<Alarm>& alarms, const char* what, double value, double limit, double scale,
                const char* unit) {
  if (!(limit > 0.0) || value < kS2WarningFraction * limit) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.2f %s: %.0f %% of the S2 limit %.2f %s", what, value * scale, unit,
                100.0 * value / limit, limit * scale, unit);
  alarms.push_back({value >= limit ? Alarm::Level::kCritical : Alarm::Level::kWarning, buf});
}

}  // namespace

const char* toString(Alarm::Level level) {
  switch (level) {
    case Alarm::Level::kNotice: return "notice";
    case Alarm::Level::kWarning: return "warning";
    case Alarm::Level::kCritical: return "critical";
  }
  return "unknown";
}

SupervisionStatus supervisionStatus(const telemetry::Record& r) {
  SupervisionStatus s;
  const auto verdict = static_cast<fsm::SafetyVerdict>(r.verdict);
  s.state = fsm::toString(static_cast<fsm::ProcedureState>(r.state));
  s.verdict = fsm::toString(verdict);
  s.reason = fsm::toString(static_cast<fsm::SafetyReason>(r.reason));
  s.depth_mm = r.depth_m * 1e3;
  s.canal_length_mm = r.canal_length_m * 1e3;
  s.apical_force_N = -r.wrench_F[2];
  s.force_limit_N = r.force_limit_N;
  s.axial_torque_Nm = std::fabs(r.wrench_F[5]);
  s.torque_limit_Nm = r.torque_limit_Nm;
  s.lateral_error_mm = std::hypot(r.error[0], r.error[1]) * 1e3;
  s.axial_error_mm = std::fabs(r.error[2]) * 1e3;
  s.rotation_error_deg =
      control::radToDeg(std::sqrt(r.error[3] * r.error[3] + r.error[4] * r.error[4] + r.error[5] * r.error[5]));

  auto& a = s.alarms;
  if (verdict == fsm::SafetyVerdict::kFreeze) {
    a.push_back({Alarm::Level::kCritical, "FREEZE (" + s.reason + "): the arm is held; the dentist takes over"});
  } else if (verdict == fsm::SafetyVerdict::kHrc) {
    a.push_back({Alarm::Level::kWarning, "HRC (" + s.reason + "): the file follows the dentist's hand"});
  }
  checkLimit(a, "apical force", s.apical_force_N, s.force_limit_N, 1.0, "N");
  checkLimit(a, "axial torque", s.axial_torque_Nm, s.torque_limit_Nm, 1e3, "mN*m");
  if ((r.flags & telemetry::kApexWarning) != 0) {
    a.push_back({Alarm::Level::kWarning, printed("apex: the tip at %.2f mm of the %.2f mm canal", s.depth_mm,
                                                 s.canal_length_mm)});
  }
  const auto ptm = static_cast<control::PtmStatus>(r.ptm_status);
  if ((r.flags & telemetry::kPoseValid) == 0) {
    a.push_back({Alarm::Level::kWarning, std::string("no tooth pose yet (PTM: ") + control::toString(ptm) + ")"});
  } else if (ptm != control::PtmStatus::kConverged) {
    a.push_back({Alarm::Level::kWarning, std::string("PTM: ") + control::toString(ptm)});
  }
  if (r.dropped > 0) {
    a.push_back({Alarm::Level::kNotice,
                  "the controller could not queue " + std::to_string(r.dropped) + " telemetry records"});
  }
  std::stable_sort(a.begin(), a.end(), [](const Alarm& x, const Alarm& y) { return x.level > y.level; });
  return s;
}

}  // namespace dentibot::gui
