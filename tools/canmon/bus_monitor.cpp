#include "bus_monitor.h"

#include <cinttypes>
#include <cstdarg>
#include <cmath>
#include <cstdio>

#include "can_frame_bits.h"
#include "dentibot/drivers/cia402_codec.h"
#include "dentibot/hal/handpiece_motor.h"

namespace dentibot::canmon {

namespace ati = drivers::ati;
namespace co = drivers::canopen;
namespace canerr = drivers::canerr;
using hal::CanFrame;

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

std::int64_t toNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }
double toMs(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }

std::uint32_t getLe(const std::uint8_t* p, int n) {
  std::uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

const char* objectName(std::uint16_t index) {
  switch (index) {
    case co::kControlword: return "controlword";
    case co::kStatusword: return "statusword";
    case co::kModesOfOperation: return "modes of operation";
    case co::kTargetVelocity: return "target velocity";
    case co::kVelocityActual: return "velocity actual";
    case co::kTorqueActual: return "torque actual";
    case co::kProfileAcceleration: return "profile acceleration";
    case co::kProfileDeceleration: return "profile deceleration";
    case co::kQuickStopDeceleration: return "quick-stop deceleration";
    case co::kProducerHeartbeat: return "producer heartbeat time";
    case co::kRpdo1Comm: return "RPDO1 communication";
    case co::kRpdo1Map: return "RPDO1 mapping";
    case co::kTpdo1Comm: return "TPDO1 communication";
    case co::kTpdo1Map: return "TPDO1 mapping";
    default: return "";
  }
}

const char* controlwordName(std::uint16_t cw) {
  if ((cw & co::kCwFaultReset) != 0) return "fault reset";
  switch (cw & 0x000F) {
    case co::kCwEnableOperation: return "enable operation";
    case co::kCwSwitchOn: return "switch on";
    case co::kCwShutdown: return "shutdown";
    case co::kCwQuickStop:
    case 0x0003:
    case 0x000B: return "quick stop";
    default: break;
  }
  if ((cw & 0x0002) == 0) return "disable voltage";
  return "other";
}

const char* emergencyClass(std::uint16_t code) {
  if (code == 0x0000) return "error reset / no error";
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8:
      switch (code) {
        case 0x8110: return "CAN overrun";
        case 0x8120: return "CAN error passive";
        case 0x8130: return "life guard or heartbeat error";
        case 0x8140: return "recovered from bus-off";
        default: return "monitoring";
      }
    case 0x9: return "external error";
    case 0xF: return "device specific";
    default: return "other";
  }
}

const char* forceUnitName(std::uint8_t c) {
  static const char* const names[] = {"?", "lbf", "N", "klbf", "kN", "kgf", "gf"};
  return c < 7 ? names[c] : "?";
}
const char* torqueUnitName(std::uint8_t c) {
  static const char* const names[] = {"?", "lbf*in", "lbf*ft", "N*m", "N*mm", "kgf*cm", "kN*m"};
  return c < 7 ? names[c] : "?";
}

}  // namespace

std::string atiStatusText(std::uint16_t status) {
  if (status == 0) return "ok";
  static const char* const bits[16] = {"watchdog-reset",        "dac/adc-high",      "dac/adc-low",
                                       "analog-ground",         "supply-high",       "supply-low",
                                       "bad-active-calibration", "eeprom-failure",    "invalid-configuration",
                                       "bit9",                  "bit10",             "temperature-high",
                                       "temperature-low",       "bit13",             "can-bus-error",
                                       "any-error"};
  std::string out;
  for (int b = 0; b < 16; ++b) {
    if ((status & (1U << b)) == 0) continue;
    if (!out.empty()) out += ',';
    out += bits[b];
  }
  return out;
}

std::string hexBytes(const CanFrame& f) {
  std::string out;
  if ((f.id & CanFrame::kRtrFlag) != 0 && (f.id & CanFrame::kErrFlag) == 0) return format("R%u", unsigned(f.len));
  for (std::size_t i = 0; i < f.len && i < 8; ++i) out += format(i == 0 ? "%02X" : " %02X", f.data[i]);
  return out;
}

BusMonitor::BusMonitor(const MonitorConfig& config) : cfg_(config), calibration_(config.calibration) {}

std::uint32_t BusMonitor::rpdo1() const { return cfg_.rpdo1_cob_id != 0 ? cfg_.rpdo1_cob_id : co::kRpdo1Base + cfg_.node_id; }
std::uint32_t BusMonitor::tpdo1() const { return cfg_.tpdo1_cob_id != 0 ? cfg_.tpdo1_cob_id : co::kTpdo1Base + cfg_.node_id; }

std::string BusMonitor::labelFor(const CanFrame& f) const {
  if ((f.id & CanFrame::kErrFlag) != 0) return "error frame";
  if ((f.id & CanFrame::kEffFlag) != 0) return "extended id";
  const std::uint32_t id = f.id & CanFrame::kSffMask;
  if (ati::baseIdOf(id) == cfg_.ati_base_id) {
    switch (ati::opcodeOf(id)) {
      case ati::kReadGauges: return "ATI gauges (request, 1/2)";
      case ati::kGaugesSecond: return "ATI gauges 2/2";
      case ati::kReadCalibrationRow:
      case ati::kReadCalibrationRow + 1:
      case ati::kReadCalibrationRow + 2: return "ATI calibration";
      case ati::kSerialNumber: return "ATI serial number";
      case ati::kSetActiveCalibration: return "ATI active calibration";
      case ati::kCountsPerUnit: return "ATI counts per unit";
      case ati::kUnitCodes: return "ATI unit codes";
      case ati::kDiagnosticAdc: return "ATI diagnostic ADC";
      case ati::kReset: return "ATI reset";
      case ati::kSetBaseId: return "ATI set base id";
      case ati::kSetBitRate: return "ATI set bit rate";
      case ati::kFirmwareVersion: return "ATI firmware version";
      default: return "ATI (unknown opcode)";
    }
  }
  const std::uint8_t n = cfg_.node_id;
  if (id == co::kNmtId) return "NMT";
  if (id == co::kSyncId) return "SYNC";
  if (id == rpdo1()) return format("RPDO1 node %u", unsigned(n));
  if (id == tpdo1()) return format("TPDO1 node %u", unsigned(n));
  if (id == co::kEmcyBase + n) return format("EMCY node %u", unsigned(n));
  if (id == co::kSdoRxBase + n) return format("SDO request node %u", unsigned(n));
  if (id == co::kSdoTxBase + n) return format("SDO reply node %u", unsigned(n));
  if (id == co::kHeartbeatBase + n) return format("heartbeat node %u", unsigned(n));
  return "unknown";
}

void BusMonitor::checkPeriodic(std::int64_t& last_ns, double period_s, std::int64_t t, std::uint64_t& counter,
                               const char* what, std::vector<std::string>& alarms) {
  if (last_ns != 0 && period_s > 0.0) {
    const std::int64_t interval = t - last_ns;
    if (interval > toNs(cfg_.late_factor * period_s)) {
      ++counter;
      alarms.push_back(format("late %s: %.1f ms after the previous one (period %.1f ms)", what, toMs(interval),
                              period_s * 1e3));
    }
  }
  last_ns = t;
}

std::string BusMonitor::wrenchText(const std::array<double, 6>& w) const {
  return format("F [%+.3f %+.3f %+.3f] N  T [%+.5f %+.5f %+.5f] N*m", w[0], w[1], w[2], w[3], w[4], w[5]);
}

void BusMonitor::tryCompleteCalibration() {
  if (cfg_.calibration || !counts_learnt_ || !units_learnt_) return;
  for (std::uint8_t r : rows_learnt_)
    if (r != 0x7) return;
  calibration_ = learning_;
}

FrameReport BusMonitor::decodeAti(const CanFrame& f, std::int64_t t) {
  FrameReport rep;
  rep.protocol = Protocol::kAti;
  const std::uint8_t op = ati::opcodeOf(f.id);
  switch (op) {
    case ati::kReadGauges:
      if (f.len == 0) {
        ++counters_.ati_requests;
        if (gauge_request_ns_) {
          ++counters_.ati_missing_replies;
          rep.alarms.push_back(format("ATI: the previous gauge request (%.1f ms ago) got no reply",
                                      toMs(t - *gauge_request_ns_)));
        }
        gauge_request_ns_ = t;
        gauge_request_overdue_ = false;
        rep.text = "ATI read gauges (request)";
        return rep;
      }
      [[fallthrough]];
    case ati::kGaugesSecond: {
      ati::GaugeSample g;
      const std::uint32_t malformed_before = assembler_.malformed();
      const bool done = assembler_.feed(f, g);
      if (assembler_.malformed() != malformed_before) {
        counters_.ati_malformed += assembler_.malformed() - malformed_before;
        rep.alarms.push_back("ATI: gauge frames out of order or of the wrong length");
      }
      if (!done) {
        rep.text = op == ati::kReadGauges && f.len == 8
                       ? format("ATI gauges 1/2: status %s  sg0 %d sg2 %d sg4 %d",
                                atiStatusText(ati::readU16(&f.data[0])).c_str(), ati::readI16(&f.data[2]),
                                ati::readI16(&f.data[4]), ati::readI16(&f.data[6]))
                       : std::string("ATI gauges (malformed)");
        return rep;
      }
      ++counters_.ati_samples;
      ati_.have_sample = true;
      ati_.status = g.status;
      ati_.gauges = g.sg;
      ati_.saturated = g.saturated;
      if (gauge_request_ns_) {
        ati_.last_latency_s = static_cast<double>(t - *gauge_request_ns_) * 1e-9;
        if (ati_.last_latency_s > ati_.max_latency_s) ati_.max_latency_s = ati_.last_latency_s;
        if (gauge_request_overdue_) {
          ++counters_.ati_late_replies;
          rep.alarms.push_back(format("ATI: late reply, %.2f ms after the request", ati_.last_latency_s * 1e3));
        }
        gauge_request_ns_.reset();
        gauge_request_overdue_ = false;
      }
      checkPeriodic(last_sample_ns_, cfg_.sample_period_s, t, counters_.ati_late_samples, "ATI sample", rep.alarms);
      if (g.saturated) {
        ++counters_.ati_saturated;
        rep.alarms.push_back("ATI: a gauge saturated (data unusable)");
      }
      if ((g.status & ati::kStatusAnyError) != 0) {
        ++counters_.ati_status_errors;
        rep.alarms.push_back("ATI status: " + atiStatusText(g.status));
      }
      rep.text = format("ATI sample: status %s  sg [%d %d %d %d %d %d]", atiStatusText(g.status).c_str(), g.sg[0],
                        g.sg[1], g.sg[2], g.sg[3], g.sg[4], g.sg[5]);
      if (calibration_) {
        ati::gaugesToWrench(*calibration_, g.sg, std::array<double, 6>{}, ati_.wrench);
        ati_.have_wrench = true;
        rep.text += "  " + wrenchText(ati_.wrench);
      } else {
        rep.text += "  (no calibration yet)";
      }
      if (g.saturated) rep.text += "  SATURATED";
      return rep;
    }
    case ati::kReadCalibrationRow:
    case ati::kReadCalibrationRow + 1:
    case ati::kReadCalibrationRow + 2:
      if (op == ati::kReadCalibrationRow && f.len == 1) {
        calibration_axis_ = f.data[0] < 6 ? f.data[0] : -1;
        rep.text = format("ATI read calibration row %u (request)", unsigned(f.data[0]));
        return rep;
      }
      if (f.len == 8) {
        const int part = op - ati::kReadCalibrationRow;
        const float a = ati::readF32(&f.data[0]), b = ati::readF32(&f.data[4]);
        if (calibration_axis_ >= 0) {
          const auto r = static_cast<std::size_t>(calibration_axis_);
          learning_.matrix[r][static_cast<std::size_t>(2 * part)] = a;
          learning_.matrix[r][static_cast<std::size_t>(2 * part + 1)] = b;
          rows_learnt_[r] = static_cast<std::uint8_t>(rows_learnt_[r] | (1U << part));
          tryCompleteCalibration();
        }
        rep.text = format("ATI calibration row %d SG%d %.6g  SG%d %.6g", calibration_axis_, 2 * part, double(a),
                          2 * part + 1, double(b));
        return rep;
      }
      break;
    case ati::kSerialNumber:
      if (f.len == 0) {
        rep.text = "ATI serial number (request)";
        return rep;
      }
      {
        std::string s;
        for (std::size_t i = 0; i < f.len; ++i) s += (f.data[i] >= 0x20 && f.data[i] < 0x7F) ? char(f.data[i]) : '.';
        rep.text = "ATI serial number \"" + s + "\"";
      }
      return rep;
    case ati::kSetActiveCalibration:
      if (f.len == 1) {
        rep.text = format("ATI active calibration %u (%s)", unsigned(f.data[0]),
                          set_calibration_pending_ ? "echo" : "request");
        set_calibration_pending_ = !set_calibration_pending_;
        // A board reset makes slot 0 active again: what was read before no longer applies.
        if (!cfg_.calibration) {
          rows_learnt_ = {};
          counts_learnt_ = units_learnt_ = false;
        }
        return rep;
      }
      break;
    case ati::kCountsPerUnit:
      if (f.len == 0) {
        rep.text = "ATI counts per unit (request)";
        return rep;
      }
      if (f.len == 8) {
        learning_.counts_per_force = ati::readU32(&f.data[0]);
        learning_.counts_per_torque = ati::readU32(&f.data[4]);
        counts_learnt_ = learning_.counts_per_force > 0 && learning_.counts_per_torque > 0;
        tryCompleteCalibration();
        rep.text = format("ATI counts per unit: force %" PRIu32 ", torque %" PRIu32, learning_.counts_per_force,
                          learning_.counts_per_torque);
        if (!counts_learnt_) rep.alarms.push_back("ATI: a zero count per unit (the board's calibration is unusable)");
        return rep;
      }
      break;
    case ati::kUnitCodes:
      if (f.len == 0) {
        rep.text = "ATI unit codes (request)";
        return rep;
      }
      if (f.len >= 2) {
        learning_.force_unit = f.data[0];
        learning_.torque_unit = f.data[1];
        units_learnt_ = ati::forceUnitToNewton(f.data[0]) > 0 && ati::torqueUnitToNewtonMetre(f.data[1]) > 0;
        tryCompleteCalibration();
        rep.text = format("ATI unit codes: force %u (%s), torque %u (%s)", unsigned(f.data[0]), forceUnitName(f.data[0]),
                          unsigned(f.data[1]), torqueUnitName(f.data[1]));
        if (!units_learnt_) rep.alarms.push_back("ATI: unknown unit code");
        return rep;
      }
      break;
    case ati::kDiagnosticAdc:
      if (f.len == 1) {
        rep.text = format("ATI diagnostic ADC %u (request)", unsigned(f.data[0]));
        return rep;
      }
      if (f.len == 2) {
        rep.text = format("ATI diagnostic ADC value %u", unsigned(ati::readU16(&f.data[0])));
        return rep;
      }
      break;
    case ati::kReset:
      rep.text = "ATI reset";
      set_calibration_pending_ = false;
      gauge_request_ns_.reset();
      gauge_request_overdue_ = false;
      return rep;
    case ati::kSetBaseId:
      if (f.len == 1) {
        rep.text = format("ATI set base id 0x%02X (after a power cycle)", unsigned(f.data[0]));
        return rep;
      }
      break;
    case ati::kSetBitRate:
      if (f.len == 1) {
        rep.text = format("ATI set bit rate %.0f kbit/s (after a power cycle)", 2000.0 / (f.data[0] + 1.0));
        return rep;
      }
      break;
    case ati::kFirmwareVersion:
      if (f.len == 0) {
        rep.text = "ATI firmware version (request)";
        return rep;
      }
      if (f.len == 4) {
        rep.text = format("ATI firmware %u.%u build %u", unsigned(f.data[0]), unsigned(f.data[1]),
                          unsigned(ati::readU16(&f.data[2])));
        return rep;
      }
      break;
    default:
      rep.text = format("ATI unknown opcode 0x%X", unsigned(op));
      rep.alarms.push_back(rep.text);
      return rep;
  }
  rep.text = format("ATI opcode 0x%X with an unexpected length %u", unsigned(op), unsigned(f.len));
  rep.alarms.push_back(rep.text);
  return rep;
}

FrameReport BusMonitor::decodeCanopen(const CanFrame& f, std::int64_t t, bool& known) {
  FrameReport rep;
  rep.protocol = Protocol::kCanopen;
  known = true;
  const std::uint32_t id = f.id & CanFrame::kSffMask;
  const std::uint8_t node = cfg_.node_id;
  if (id == co::kNmtId) {
    if (f.len == 2) {
      const char* cmd = co::toString(static_cast<co::NmtCommand>(f.data[0]));
      rep.text = f.data[1] == 0 ? format("NMT %s, all nodes", cmd) : format("NMT %s, node %u", cmd, unsigned(f.data[1]));
    } else {
      rep.text = format("NMT with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  if (id == co::kSyncId && f.len == 0) {
    rep.text = "SYNC";
    return rep;
  }
  if (id == rpdo1()) {
    co::Rpdo1 p;
    if (co::decodeRpdo1(f, p)) {
      drive_.controlword = p.controlword;
      drive_.target_rpm = p.target_velocity / cfg_.velocity_units_per_rpm;
      rep.text = format("RPDO1 controlword 0x%04X (%s), target %.1f rpm", unsigned(p.controlword),
                        controlwordName(p.controlword), drive_.target_rpm);
    } else {
      rep.text = format("RPDO1 with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  if (id == tpdo1()) {
    co::Tpdo1 p;
    if (co::decodeTpdo1(f, p)) {
      drive_.statusword = p.statusword;
      drive_.cia402_state = hal::toString(hal::decodeCia402State(p.statusword));
      drive_.velocity_rpm = p.velocity_actual / cfg_.velocity_units_per_rpm;
      drive_.torque_mNm = p.torque_actual * cfg_.rated_torque_nm;  // per mille of N*m = mN*m
      rep.text = format("TPDO1 statusword 0x%04X (%s), %.1f rpm, %.2f mN*m", unsigned(p.statusword),
                        drive_.cia402_state.c_str(), drive_.velocity_rpm, drive_.torque_mNm);
      checkPeriodic(last_tpdo_ns_, cfg_.tpdo_period_s, t, counters_.tpdo_late, "TPDO1", rep.alarms);
    } else {
      rep.text = format("TPDO1 with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  if (id == co::kEmcyBase + node) {
    co::Emergency e;
    if (co::decodeEmergency(node, f, e)) {
      ++counters_.emergencies;
      drive_.last_emergency = format("0x%04X %s (register 0x%02X)", unsigned(e.error_code),
                                     emergencyClass(e.error_code), unsigned(e.error_register));
      rep.text = "EMCY " + drive_.last_emergency;
      if (e.error_code != 0) rep.alarms.push_back("drive emergency: " + drive_.last_emergency);
    } else {
      rep.text = format("EMCY with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  if (id == co::kSdoRxBase + node) {
    ++counters_.sdo_requests;
    if (sdo_request_ns_) {
      ++counters_.sdo_missing_replies;
      rep.alarms.push_back(format("SDO: the previous request (%.1f ms ago) got no reply", toMs(t - *sdo_request_ns_)));
    }
    sdo_request_ns_ = t;
    if (f.len == 8) {
      const std::uint8_t cs = f.data[0];
      const auto index = static_cast<std::uint16_t>(getLe(f.data + 1, 2));
      const std::uint8_t sub = f.data[3];
      const char* name = objectName(index);
      if ((cs & 0xE0) == 0x20) {  // initiate download
        const int size = (cs & 0x01) != 0 ? 4 - ((cs >> 2) & 0x3) : 4;
        rep.text = format("SDO write 0x%04X:%u %s = %u (%d bytes)", unsigned(index), unsigned(sub), name,
                          unsigned(getLe(f.data + 4, size)), size);
      } else if (cs == 0x40) {
        rep.text = format("SDO read 0x%04X:%u %s", unsigned(index), unsigned(sub), name);
      } else {
        rep.text = format("SDO request, command 0x%02X", unsigned(cs));
      }
    } else {
      rep.text = format("SDO request with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  if (id == co::kSdoTxBase + node) {
    sdo_request_ns_.reset();
    const co::SdoReply r = co::decodeSdoReply(node, f);
    switch (r.kind) {
      case co::SdoReplyKind::kDownloadOk:
        rep.text = format("SDO write 0x%04X:%u %s: ok", unsigned(r.index), unsigned(r.subindex), objectName(r.index));
        break;
      case co::SdoReplyKind::kUploadData:
        rep.text = format("SDO read 0x%04X:%u %s = %u", unsigned(r.index), unsigned(r.subindex), objectName(r.index),
                          unsigned(r.value));
        break;
      case co::SdoReplyKind::kAbort:
        ++counters_.sdo_aborts;
        rep.text = format("SDO abort 0x%04X:%u: 0x%08X %s", unsigned(r.index), unsigned(r.subindex),
                          unsigned(r.value), co::sdoAbortText(r.value));
        rep.alarms.push_back(rep.text);
        break;
      case co::SdoReplyKind::kNone:
        rep.text = "SDO reply (not understood)";
        rep.alarms.push_back(rep.text);
        break;
    }
    return rep;
  }
  if (id == co::kHeartbeatBase + node) {
    co::NmtState s;
    if (co::decodeHeartbeat(node, f, s)) {
      drive_.nmt_state = co::toString(s);
      rep.text = format("heartbeat: %s", drive_.nmt_state.c_str());
      checkPeriodic(last_heartbeat_ns_, cfg_.heartbeat_period_s, t, counters_.heartbeat_late, "heartbeat",
                    rep.alarms);
    } else {
      rep.text = format("heartbeat with an unexpected length %u", unsigned(f.len));
      rep.alarms.push_back(rep.text);
    }
    return rep;
  }
  known = false;
  return rep;
}

FrameReport BusMonitor::decodeErrorFrame(const CanFrame& f) {
  FrameReport rep;
  rep.protocol = Protocol::kErrorFrame;
  const canerr::ErrorFrameInfo info = canerr::decode(f);
  bus_state_ = canerr::nextBusState(bus_state_, info);
  char text[256];
  canerr::describe(info, text, sizeof text);
  rep.text = format("ERROR FRAME %s (bus state %s)", text, canerr::toString(bus_state_));
  rep.alarms.push_back(rep.text);
  return rep;
}

FrameReport BusMonitor::feed(const CanFrame& frame, std::int64_t t) {
  if (counters_.frames == 0) first_ns_ = t;
  if (t < last_ns_) t = last_ns_;
  std::vector<std::string> expired = advance(t);
  last_ns_ = t;
  ++counters_.frames;

  FrameReport rep;
  if ((frame.id & CanFrame::kErrFlag) != 0) {
    ++counters_.error_frames;
    rep = decodeErrorFrame(frame);
  } else if ((frame.id & (CanFrame::kEffFlag | CanFrame::kRtrFlag)) != 0) {
    rep.protocol = Protocol::kUnknown;
    rep.text = (frame.id & CanFrame::kEffFlag) != 0 ? "extended-id frame (neither device uses one)"
                                                    : "remote frame (neither device uses one)";
    ++counters_.unknown;
  } else if (ati::baseIdOf(frame.id & CanFrame::kSffMask) == cfg_.ati_base_id) {
    rep = decodeAti(frame, t);
  } else {
    bool known = false;
    rep = decodeCanopen(frame, t, known);
    if (!known) {
      rep.protocol = Protocol::kUnknown;
      rep.text = "unknown id";
      ++counters_.unknown;
    }
  }

  const int bits = frameBits(frame);
  counters_.bits += static_cast<std::uint64_t>(bits);
  if (bits > 0) recent_bits_.emplace_back(t, bits);
  while (!recent_bits_.empty() && recent_bits_.front().first <= t - 1'000'000'000) recent_bits_.pop_front();

  const std::uint32_t key = frame.id & (CanFrame::kEffMask | CanFrame::kEffFlag | CanFrame::kErrFlag);
  IdStats& s = ids_[key];
  if (s.count == 0) {
    s.label = labelFor(frame);
    s.first_ns = t;
  } else {
    const std::int64_t interval = t - s.last_ns;
    if (s.count >= 10) {
      const double mean = static_cast<double>(s.last_ns - s.first_ns) / static_cast<double>(s.count - 1);
      if (static_cast<double>(interval) > cfg_.gap_factor * mean && interval > 1'000'000 &&
          (frame.id & CanFrame::kErrFlag) == 0) {
        ++s.gaps;
        ++counters_.gaps;
        rep.alarms.push_back(format("gap on 0x%03X (%s): %.1f ms without a frame (mean period %.2f ms)",
                                    unsigned(key & CanFrame::kEffMask), s.label.c_str(), toMs(interval), mean / 1e6));
      }
    }
    if (interval > s.max_interval_ns) s.max_interval_ns = interval;
  }
  ++s.count;
  s.last_ns = t;
  s.last_text = rep.text;
  rep.alarms.insert(rep.alarms.begin(), expired.begin(), expired.end());
  return rep;
}

std::vector<std::string> BusMonitor::finish(std::int64_t t) {
  std::vector<std::string> alarms = advance(t);
  if (gauge_request_ns_) {
    ++counters_.ati_missing_replies;
    alarms.push_back("ATI: the last gauge request got no reply");
    gauge_request_ns_.reset();
  }
  if (sdo_request_ns_) {
    ++counters_.sdo_missing_replies;
    alarms.push_back("SDO: the last request got no reply");
    sdo_request_ns_.reset();
  }
  return alarms;
}

std::vector<std::string> BusMonitor::advance(std::int64_t t) {
  std::vector<std::string> alarms;
  // Overdue: said at once (the live view); counted as missing when the next
  // request or the end comes first, as late when the reply does.
  if (gauge_request_ns_ && !gauge_request_overdue_ && t - *gauge_request_ns_ > toNs(cfg_.reply_timeout_s)) {
    gauge_request_overdue_ = true;
    alarms.push_back(format("ATI: no reply to the gauge request within %.1f ms", cfg_.reply_timeout_s * 1e3));
  }
  if (sdo_request_ns_ && t - *sdo_request_ns_ > toNs(cfg_.sdo_timeout_s)) {
    ++counters_.sdo_missing_replies;
    alarms.push_back(format("SDO: no reply from node %u within %.0f ms", unsigned(cfg_.node_id), cfg_.sdo_timeout_s * 1e3));
    sdo_request_ns_.reset();
  }
  return alarms;
}

double BusMonitor::meanLoadPercent() const {
  const double span = static_cast<double>(last_ns_ - first_ns_) * 1e-9;
  if (span <= 0.0 || cfg_.bitrate == 0) return 0.0;
  return 100.0 * static_cast<double>(counters_.bits) / (span * cfg_.bitrate);
}

double BusMonitor::recentLoadPercent(std::int64_t now_ns) const {
  if (cfg_.bitrate == 0) return 0.0;
  std::uint64_t bits = 0;
  for (const auto& [t, b] : recent_bits_)
    if (t > now_ns - 1'000'000'000) bits += static_cast<std::uint64_t>(b);
  return 100.0 * static_cast<double>(bits) / cfg_.bitrate;
}

std::string BusMonitor::view(std::int64_t now_ns) const {
  std::string v;
  const double span = static_cast<double>(last_ns_ - first_ns_) * 1e-9;
  v += format("frames %" PRIu64 " in %.2f s   bus load %.1f %% (last second %.1f %%) at %u bit/s   bus %s   error frames %" PRIu64 "\n",
              counters_.frames, span, meanLoadPercent(), recentLoadPercent(now_ns), unsigned(cfg_.bitrate),
              canerr::toString(bus_state_), counters_.error_frames);
  v += format("ATI base 0x%02X: %" PRIu64 " requests, %" PRIu64 " samples, %" PRIu64 " missing replies, %" PRIu64
              " late replies, %" PRIu64 " late samples, %" PRIu64 " saturated, %" PRIu64 " with status errors, %" PRIu64
              " malformed\n",
              unsigned(cfg_.ati_base_id), counters_.ati_requests, counters_.ati_samples, counters_.ati_missing_replies,
              counters_.ati_late_replies, counters_.ati_late_samples, counters_.ati_saturated, counters_.ati_status_errors, counters_.ati_malformed);
  if (ati_.have_sample) {
    v += format("  status %s   reply %.2f ms (max %.2f)   ", atiStatusText(ati_.status).c_str(),
                ati_.last_latency_s * 1e3, ati_.max_latency_s * 1e3);
    v += ati_.have_wrench ? wrenchText(ati_.wrench)
                          : format("sg [%d %d %d %d %d %d] (no calibration yet)", ati_.gauges[0], ati_.gauges[1],
                                   ati_.gauges[2], ati_.gauges[3], ati_.gauges[4], ati_.gauges[5]);
    v += "\n";
  }
  v += format("handpiece node %u: NMT %s, %s, %.1f rpm (target %.1f), %.2f mN*m   SDO %" PRIu64 " requests, %" PRIu64
              " missing replies, %" PRIu64 " aborts   TPDO1 late %" PRIu64 "   heartbeat late %" PRIu64 "   EMCY %" PRIu64 "%s%s\n",
              unsigned(cfg_.node_id), drive_.nmt_state.c_str(), drive_.cia402_state.c_str(), drive_.velocity_rpm,
              drive_.target_rpm, drive_.torque_mNm, counters_.sdo_requests, counters_.sdo_missing_replies,
              counters_.sdo_aborts, counters_.tpdo_late, counters_.heartbeat_late, counters_.emergencies,
              drive_.last_emergency.empty() ? "" : ", last ", drive_.last_emergency.c_str());
  v += format("%-10s %-28s %9s %9s %10s %10s %6s  %s\n", "id", "carries", "frames", "rate/Hz", "period/ms", "max gap/ms",
              "gaps", "last");
  for (const auto& [key, s] : ids_) {
    const double rate_span = static_cast<double>(s.last_ns - s.first_ns) * 1e-9;
    const double rate = s.count > 1 && rate_span > 0 ? static_cast<double>(s.count - 1) / rate_span : 0.0;
    const std::string id = (key & CanFrame::kErrFlag) != 0   ? format("%08X", unsigned(key & ~CanFrame::kEffFlag))
                           : (key & CanFrame::kEffFlag) != 0 ? format("%08X", unsigned(key & CanFrame::kEffMask))
                                                             : format("%03X", unsigned(key));
    std::string last = s.last_text;
    if (last.size() > 90) last = last.substr(0, 87) + "...";
    v += format("%-10s %-28s %9" PRIu64 " %9.1f %10.2f %10.2f %6" PRIu64 "  %s\n", id.c_str(), s.label.c_str(), s.count,
                rate, rate > 0 ? 1e3 / rate : 0.0, toMs(s.max_interval_ns), s.gaps, last.c_str());
  }
  return v;
}

}  // namespace dentibot::canmon
