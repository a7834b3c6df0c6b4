// The bench monitor's model of the robot's CAN bus: every frame is decoded
// with the drivers' codecs (ATI NETCANOEM, CANopen / CiA 402, SocketCAN
// error frames) into one line of text, and the bus's health is followed:
// per-id counts, rates and gaps, bus load against the bit rate, ATI
// requests without a reply, samples later than the controller's period,
// SDO requests without a reply, the drive's TPDO and heartbeat timing.
// Time is the frame's stamp (a log's or the kernel's), so a capture read
// back gives what the live view gave.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dentibot/drivers/ati_netcan_codec.h"
#include "dentibot/drivers/can_error_frame.h"
#include "dentibot/hal/can_bus.h"

namespace dentibot::canmon {

struct MonitorConfig {
  std::uint8_t ati_base_id = drivers::ati::kDefaultBaseId;
  std::uint8_t node_id = 1;              // the handpiece drive's CANopen node
  std::uint32_t rpdo1_cob_id = 0;        // 0: 0x200 + node
  std::uint32_t tpdo1_cob_id = 0;        // 0: 0x180 + node
  double velocity_units_per_rpm = 1.0;   // drive velocity units per file rpm
  double rated_torque_nm = 0.05;         // at the file, for 1000 per mille
  std::uint32_t bitrate = 1'000'000;     // bit/s of the interface
  double sample_period_s = 0.01;         // the controller's ATI polling period (100 Hz)
  double tpdo_period_s = 0.01;           // the drive's TPDO1 event timer
  double heartbeat_period_s = 0.05;      // the drive's heartbeat producer time
  double late_factor = 1.5;              // a periodic frame this many periods after the last is late
  double reply_timeout_s = 0.005;        // an ATI request unanswered this long: a missing reply
  double sdo_timeout_s = 0.1;            // an SDO request unanswered this long: a missing reply
  double gap_factor = 5.0;               // an interval this many mean periods long is a gap
  std::optional<drivers::ati::Calibration> calibration;  // given; else read off the bus
};

enum class Protocol : std::uint8_t { kAti, kCanopen, kErrorFrame, kUnknown };

struct FrameReport {
  Protocol protocol = Protocol::kUnknown;
  std::string text;               // the decoding, one line
  std::vector<std::string> alarms;  // missing replies, late samples, gaps, errors found at this frame
};

struct IdStats {
  std::string label;              // what the id carries ("ATI gauges 1/2", "TPDO1 node 1", ...)
  std::uint64_t count = 0;
  std::int64_t first_ns = 0, last_ns = 0;
  std::int64_t max_interval_ns = 0;
  std::uint64_t gaps = 0;
  std::string last_text;
};

struct Counters {
  std::uint64_t frames = 0;       // including error frames
  std::uint64_t error_frames = 0;
  std::uint64_t bits = 0;         // bit times of the frames on the wire
  std::uint64_t ati_requests = 0, ati_samples = 0, ati_missing_replies = 0, ati_late_replies = 0, ati_late_samples = 0;
  std::uint64_t ati_saturated = 0, ati_status_errors = 0, ati_malformed = 0;
  std::uint64_t sdo_requests = 0, sdo_missing_replies = 0, sdo_aborts = 0;
  std::uint64_t emergencies = 0, tpdo_late = 0, heartbeat_late = 0;
  std::uint64_t gaps = 0, unknown = 0;
};

struct AtiView {
  bool have_sample = false;
  std::uint16_t status = 0;
  std::array<std::int16_t, 6> gauges{};
  bool saturated = false;
  bool have_wrench = false;
  std::array<double, 6> wrench{};  // N, N*m in the sensor's frame, raw (no bias removed)
  double last_latency_s = 0.0, max_latency_s = 0.0;
};

struct DriveView {
  std::string nmt_state = "unknown";
  std::string cia402_state = "unknown";
  std::uint16_t statusword = 0, controlword = 0;
  double velocity_rpm = 0.0, target_rpm = 0.0, torque_mNm = 0.0;
  std::string last_emergency;
};

class BusMonitor {
 public:
  explicit BusMonitor(const MonitorConfig& config);

  // One frame at time_ns (wall clock or the log's); times must not go back
  // by more than a reorder (they are then taken as equal).
  FrameReport feed(const hal::CanFrame& frame, std::int64_t time_ns);
  // Time passes without frames: a gauge request unanswered past its
  // timeout is reported (returned as an alarm) and counted as a late reply
  // when the reply comes, as missing when the next request or the end
  // comes first; an SDO request past its timeout is missing.
  std::vector<std::string> advance(std::int64_t time_ns);
  // The end of the capture or of the live run: what is still unanswered is missing.
  std::vector<std::string> finish(std::int64_t time_ns);

  // The refreshing terminal view and the end-of-run summary.
  std::string view(std::int64_t now_ns) const;

  const Counters& counters() const { return counters_; }
  const std::map<std::uint32_t, IdStats>& ids() const { return ids_; }
  const AtiView& ati() const { return ati_; }
  const DriveView& drive() const { return drive_; }
  bool calibrationKnown() const { return calibration_.has_value(); }
  drivers::canerr::BusState busState() const { return bus_state_; }
  // Mean bus load since the first frame, and over the last second, in percent.
  double meanLoadPercent() const;
  double recentLoadPercent(std::int64_t now_ns) const;

 private:
  FrameReport decodeAti(const hal::CanFrame& f, std::int64_t t);
  FrameReport decodeCanopen(const hal::CanFrame& f, std::int64_t t, bool& known);
  FrameReport decodeErrorFrame(const hal::CanFrame& f);
  void checkPeriodic(std::int64_t& last_ns, double period_s, std::int64_t t, std::uint64_t& counter,
                     const char* what, std::vector<std::string>& alarms);
  std::string wrenchText(const std::array<double, 6>& w) const;
  std::string labelFor(const hal::CanFrame& f) const;
  void tryCompleteCalibration();
  std::uint32_t rpdo1() const;
  std::uint32_t tpdo1() const;

  MonitorConfig cfg_;
  Counters counters_;
  std::map<std::uint32_t, IdStats> ids_;
  std::optional<drivers::ati::Calibration> calibration_;
  // ATI state.
  drivers::ati::GaugeAssembler assembler_;
  std::optional<std::int64_t> gauge_request_ns_;
  bool gauge_request_overdue_ = false;
  std::int64_t last_sample_ns_ = 0;
  AtiView ati_;
  bool set_calibration_pending_ = false;
  int calibration_axis_ = -1;
  drivers::ati::Calibration learning_;
  std::array<std::uint8_t, 6> rows_learnt_{};  // bit per row part
  bool counts_learnt_ = false, units_learnt_ = false;
  // CANopen state.
  std::optional<std::int64_t> sdo_request_ns_;
  std::int64_t last_tpdo_ns_ = 0, last_heartbeat_ns_ = 0;
  DriveView drive_;
  // Bus.
  drivers::canerr::BusState bus_state_ = drivers::canerr::BusState::kErrorActive;
  std::int64_t first_ns_ = 0, last_ns_ = 0;
  std::deque<std::pair<std::int64_t, int>> recent_bits_;  // (time, bits) of the last second
};

// "Fx +0.123 N ..." helpers shared with the program.
std::string atiStatusText(std::uint16_t status);
std::string hexBytes(const hal::CanFrame& f);

}  // namespace dentibot::canmon
