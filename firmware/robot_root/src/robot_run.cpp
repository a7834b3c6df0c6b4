#include "dentibot/firmware/robot/robot_run.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <optional>

#include "dentibot/control/ptm.h"
#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/drivers/cia402_codec.h"
#include "dentibot/drivers/cia402_handpiece.h"
#include "dentibot/drivers/evdev_input.h"
#include "dentibot/drivers/iio_adc.h"
#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/drivers/string_pot_driver.h"
#include "dentibot/drivers/tcp_message_channel.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/executive.h"
#include "dentibot/firmware/gravity_identification.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/firmware/robot/rt_setup.h"
#include "dentibot/firmware/robot/watchdog.h"
#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/blackbox/config_text.h"
#include "dentibot/firmware/blackbox/recorder.h"
#include "dentibot/firmware/build_identity.h"
#include "dentibot/firmware/telemetry_publisher.h"
#include "dentibot/firmware/telemetry_ring.h"
#include "dentibot/firmware/tick_rates.h"

namespace dentibot::firmware::robot {

namespace {

std::atomic<int> g_signals{0};
Watchdog* g_watchdog = nullptr;

// First SIGINT/SIGTERM: a controlled stop by the loop. Second: the watchdog
// forces the safe state at once.
void onSignal(int) {
  const int n = g_signals.fetch_add(1) + 1;
  if (n >= 2 && g_watchdog != nullptr) g_watchdog->requestSafeStop();
}

const char* toString(drivers::AtiNetCanDriver::State s) {
  using S = drivers::AtiNetCanDriver::State;
  switch (s) {
    case S::kReset: return "reset";
    case S::kSetCalibration: return "set-calibration";
    case S::kReadCounts: return "read-counts-per-unit";
    case S::kReadUnits: return "read-unit-codes";
    case S::kReadMatrix: return "read-calibration-matrix";
    case S::kRun: return "run";
  }
  return "unknown";
}

// The watchdog's way to the safe state: its own CAN socket, a quick stop to
// the handpiece drive (the loop's device objects are not touched). The arm
// stops by its velocity timeout once the loop's commands cease.
class HandpieceQuickStop final : public SafeStateAction {
 public:
  explicit HandpieceQuickStop(const hal::Clock& clock) : bus_(clock) {}
  bool open(const drivers::SocketCanConfig& can, std::uint32_t rpdo_id, char* error, std::size_t capacity) {
    rpdo_id_ = rpdo_id;
    return bus_.open(can, error, capacity);
  }
  void forceSafe() override {
    const hal::CanFrame f = drivers::canopen::encodeRpdo1(rpdo_id_, {drivers::canopen::kCwQuickStop, 0});
    for (int i = 0; i < 3; ++i) (void)bus_.send(f);  // best effort: the loop is not answering
    sent_.store(true);
  }
  bool sent() const { return sent_.load(); }

 private:
  drivers::SocketCanBus bus_;
  std::uint32_t rpdo_id_ = 0;
  std::atomic<bool> sent_{false};
};

// Every device of the robot, built once from the configuration.
struct RobotDevices {
  MonotonicClock clock;
  drivers::SocketCanBus ati_bus{clock};
  drivers::SocketCanBus handpiece_bus{clock};
  drivers::TcpMessageChannel meca_channel;
  drivers::Meca500Driver arm;
  drivers::IioAdc adc{clock};
  drivers::StringPotDriver pots;
  drivers::AtiNetCanDriver ati;
  drivers::Cia402Handpiece handpiece;
  drivers::EvdevOperatorInput input{clock};
  SpscRing<ControllerRecord, 256> ring;
  HandpieceQuickStop quick_stop{clock};
  Watchdog watchdog;

  explicit RobotDevices(const RobotConfig& c)
      : arm(meca_channel, clock, c.meca_driver),
        pots(adc, c.pots),
        ati(ati_bus, clock, c.ati),
        handpiece(handpiece_bus, clock, c.handpiece) {}
};

std::optional<RobotDevices> g_devices;
std::optional<ControllerApp> g_app;
std::optional<blackbox::BlackBoxTap> g_tap;
blackbox::BlackBoxWriter g_blackbox;

class BringUp {
 public:
  BringUp(const RobotConfig& c, RobotDevices& d, std::FILE* log) : c_(c), d_(d), log_(log) {}

  // Each device gets the whole bound from the moment its own bring-up
  // starts (the log says "each device within"): a slow arm homing must not
  // use up the force sensor's time.
  bool run() {
    return can() && adc() && footSwitch() && startDevice() && arm() && startDevice() && forceSensor() &&
           startDevice() && handpiece() && startDevice() && pots();
  }
  bool armUp() const { return arm_up_; }
  bool handpieceUp() const { return handpiece_up_; }

 private:
  bool failed(const char* device, const char* why) {
    std::fprintf(log_, "dentibot run: bring-up failed: %s: %s\n", device, why);
    return false;
  }
  void ok(const char* what) { std::fprintf(log_, "  %-12s ok (%s)\n", what, detail_); }
  bool pause() {
    if (arm_up_) d_.arm.poll();  // keep the arm's connection drained while the others come up
    const hal::TimeNs next = d_.clock.now() + 5'000'000;
    return d_.clock.sleepUntil(next) && g_signals.load() == 0;
  }
  bool timedOut() const { return d_.clock.now() > deadline_ns_; }
  bool startDevice() {
    deadline_ns_ = d_.clock.now() + static_cast<hal::TimeNs>(c_.bring_up_timeout_s * 1e9);
    return true;
  }

  bool can() {
    drivers::SocketCanConfig ati = c_.can;
    ati.filters[0] = {static_cast<std::uint32_t>(c_.ati.base_id) << 4,
                      0x7F0U | hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag};
    ati.filter_count = 1;
    char err[256];
    if (!d_.ati_bus.open(ati, err, sizeof err)) return failed("CAN bus (force/torque sensor)", err);
    drivers::SocketCanConfig hp = c_.can;
    const std::uint32_t n = c_.handpiece.node_id;
    const std::uint32_t mask = 0x7FFU | hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag;
    const std::uint32_t tpdo = c_.handpiece.tpdo1_cob_id != 0 ? c_.handpiece.tpdo1_cob_id : 0x180 + n;
    hp.filters[0] = {0x080 + n, mask};
    hp.filters[1] = {tpdo, mask};
    hp.filters[2] = {0x580 + n, mask};
    hp.filters[3] = {0x700 + n, mask};
    hp.filter_count = 4;
    if (!d_.handpiece_bus.open(hp, err, sizeof err)) return failed("CAN bus (handpiece drive)", err);
    drivers::SocketCanConfig tx = c_.can;
    tx.filters[0] = {0x7FF, 0x7FFU | hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag};  // sends only
    tx.filter_count = 1;
    const std::uint32_t rpdo = c_.handpiece.rpdo1_cob_id != 0 ? c_.handpiece.rpdo1_cob_id : 0x200 + n;
    if (!d_.quick_stop.open(tx, rpdo, err, sizeof err)) return failed("CAN bus (watchdog's quick stop)", err);
    std::snprintf(detail_, sizeof detail_, "%s, three sockets", c_.can.interface.data());
    ok("CAN bus");
    return true;
  }

  bool adc() {
    char err[256];
    if (!d_.adc.open(c_.adc, err, sizeof err)) return failed("string-pot ADC", err);
    std::snprintf(detail_, sizeof detail_, "%s, %.6g V per count", d_.adc.devicePath(), d_.adc.voltsPerCount());
    ok("pot ADC");
    return true;
  }

  bool footSwitch() {
    char err[256];
    if (!d_.input.open(c_.operator_input, err, sizeof err)) return failed("foot switch", err);
    std::snprintf(detail_, sizeof detail_, "%s, %zu keys", c_.operator_input.path.data(), c_.operator_input.key_count);
    ok("foot switch");
    return true;
  }

  bool arm() {
    char what[160];
    std::snprintf(what, sizeof what, "Meca500 at %s:%u", c_.meca.address.c_str(), unsigned(c_.meca.port));
    if (!d_.meca_channel.connectTo(c_.meca.address.c_str(), c_.meca.port,
                                   static_cast<hal::TimeNs>(c_.meca.connect_timeout_s * 1e9))) {
      return failed(what, "no TCP connection within the connect timeout (address, cable, robot powered?)");
    }
    // Homing takes seconds on the robot: its own bound on top of the bring-up's.
    const hal::TimeNs home_deadline = deadline_ns_ + c_.meca_driver.homing_timeout_ns;
    for (;;) {
      d_.arm.poll();
      const drivers::Meca500State s = d_.arm.state();
      if (s == drivers::Meca500State::kRun) break;
      if (s == drivers::Meca500State::kFailed) return failed(what, "bring-up failed (refused as a second client, or no replies)");
      if (s == drivers::Meca500State::kError) {
        char why[96];
        std::snprintf(why, sizeof why, "the robot reports error %u", unsigned(d_.arm.status().last_error_code));
        return failed(what, why);
      }
      const bool homing = s == drivers::Meca500State::kHome;
      if ((homing ? d_.clock.now() > home_deadline : timedOut())) {
        char why[96];
        std::snprintf(why, sizeof why, "no answer in state %s within the bound", drivers::toString(s));
        return failed(what, why);
      }
      if (!pause()) return failed(what, "interrupted");
    }
    arm_up_ = true;
    std::snprintf(detail_, sizeof detail_, "%s, activated and homed", what);
    ok("arm");
    return true;
  }

  bool forceSensor() {
    char what[192];
    std::snprintf(what, sizeof what, "ATI NETCANOEM (base id 0x%02X) on %s", unsigned(c_.ati.base_id), c_.can.interface.data());
    hal::WrenchSample ws;
    int good = 0;
    while (good < 5) {
      if (d_.ati.read(ws) && ws.health.ok()) ++good;
      if (d_.ati.state() == drivers::AtiNetCanDriver::State::kRun && ws.health.status == hal::DeviceStatus::kDeviceError) {
        char why[96];
        std::snprintf(why, sizeof why, "status word 0x%04X reports an error", unsigned(ws.status_word));
        return failed(what, why);
      }
      (void)d_.ati.requestSample();
      if (timedOut()) {
        char why[192];
        if (d_.ati.lastProblem()[0] != '\0') {
          std::snprintf(why, sizeof why, "the board's calibration was refused: %s", d_.ati.lastProblem());
        } else {
          std::snprintf(why, sizeof why, "no answer in state %s", toString(d_.ati.state()));
        }
        return failed(what, why);
      }
      if (!pause()) return failed(what, "interrupted");
    }
    std::snprintf(detail_, sizeof detail_, "%s, calibration %u", what, unsigned(c_.ati.calibration_index));
    ok("F/T sensor");
    return true;
  }

  bool handpiece() {
    char what[96];
    std::snprintf(what, sizeof what, "handpiece drive (CANopen node %u)", unsigned(c_.handpiece.node_id));
    for (;;) {
      d_.handpiece.poll();
      const drivers::Cia402DriverState s = d_.handpiece.state();
      if (s == drivers::Cia402DriverState::kRun) break;
      if (s == drivers::Cia402DriverState::kFailed || s == drivers::Cia402DriverState::kFault || timedOut()) {
        char why[160];
        if (d_.handpiece.fault() == drivers::Cia402Fault::kSdoAbort) {
          std::snprintf(why, sizeof why, "%s: 0x%08X %s", drivers::toString(d_.handpiece.fault()),
                        unsigned(d_.handpiece.lastAbortCode()), drivers::canopen::sdoAbortText(d_.handpiece.lastAbortCode()));
        } else {
          std::snprintf(why, sizeof why, "%s (in state %s)",
                        d_.handpiece.fault() != drivers::Cia402Fault::kNone ? drivers::toString(d_.handpiece.fault())
                                                                            : "no answer",
                        drivers::toString(s));
        }
        return failed(what, why);
      }
      if (!pause()) return failed(what, "interrupted");
    }
    handpiece_up_ = true;
    std::snprintf(detail_, sizeof detail_, "%s, operation enabled", what);
    ok("handpiece");
    return true;
  }

  bool pots() {
    const control::PtmStroke stroke =
        control::ptmPublishedStroke();
    hal::StringLengthSample s;
    for (;;) {
      if (d_.pots.read(s) && s.health.ok()) break;
      if (timedOut()) {
        for (std::size_t i = 0; i < s.counts.size(); ++i) {
          if (s.counts[i] < c_.pots.min_valid_count || s.counts[i] > c_.pots.max_valid_count) {
            char why[128];
            std::snprintf(why, sizeof why, "string %zu reads %d counts, outside [%d, %d] (open or shorted pot)", i + 1,
                          int(s.counts[i]), int(c_.pots.min_valid_count), int(c_.pots.max_valid_count));
            return failed("string pots", why);
          }
        }
        return failed("string pots", "no valid scan from the ADC");
      }
      if (!pause()) return failed("string pots", "interrupted");
    }
    for (int i = 0; i < 6; ++i) {
      const double l = s.length_m[static_cast<std::size_t>(i)];
      if (std::fabs(l - stroke.nominal_length[i]) > stroke.half_stroke) {
        char why[160];
        std::snprintf(why, sizeof why, "string %d is %.1f mm long, outside its stroke %.1f +- %.1f mm (calibration, mounting)",
                      i + 1, l * 1e3, stroke.nominal_length[i] * 1e3, stroke.half_stroke * 1e3);
        return failed("string pots", why);
      }
    }
    std::snprintf(detail_, sizeof detail_, "six strings within their stroke");
    ok("string pots");
    return true;
  }

  const RobotConfig& c_;
  RobotDevices& d_;
  std::FILE* log_;
  hal::TimeNs deadline_ns_ = 0;
  bool arm_up_ = false, handpiece_up_ = false;
  char detail_[512] = {};
};

// A new file in the configured directory, named by the UTC start time
// (-2, -3, ... when a file of that second exists): a record is never
// overwritten.
bool openBlackBox(const RobotConfig& config, const RobotRunOptions& options, const ControllerConfig& cc,
                  const ExecutiveConfig& ec, blackbox::BlackBoxWriter& writer, std::string& why) {
  blackbox::FileHeader h;
  h.period_ns = ec.period_ns;
  h.wall_start_ns = blackbox::wallClockNowNs();
  h.build = buildIdentity();
  h.producer = "dentibot run --config " + options.config_path;
  h.configuration = blackbox::configurationToText(cc, ec);
  blackbox::WriterConfig wc;
  wc.fsync_period_s = config.blackbox_fsync_period_s;
  wc.rt_cpu = config.rt.cpu;
  // The directory and its parents, where missing.
  const std::string& dir = config.blackbox_directory;
  for (std::size_t at = dir.find('/', 1);; at = dir.find('/', at + 1)) {
    const std::string part = dir.substr(0, at);
    if (mkdir(part.c_str(), 0750) != 0 && errno != EEXIST) {
      why = "cannot create the directory " + part + ": " + std::strerror(errno);
      return false;
    }
    if (at == std::string::npos) break;
  }
  const std::time_t s = static_cast<std::time_t>(h.wall_start_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  for (int n = 1; n < 100; ++n) {
    char name[64];
    if (n == 1) {
      std::snprintf(name, sizeof name, "/dentibot-%s.dbbx", stamp);
    } else {
      std::snprintf(name, sizeof name, "/dentibot-%s-%d.dbbx", stamp, n);
    }
    std::string path = config.blackbox_directory;
    path.append(name);
    if (writer.open(path, h, wc, why)) return true;
    if (why.find("exists already") == std::string::npos) return false;
  }
  return false;
}

// Everything to rest and released: the file stopped, the arm at zero
// velocity, the connections closed.
void safeRelease(RobotDevices& d, bool arm_up, bool handpiece_up, std::FILE* log) {
  if (handpiece_up) {
    (void)d.handpiece.command(hal::HandpieceCommand{});
    hal::HandpieceState hs;
    const hal::TimeNs until = d.clock.now() + 1'000'000'000;
    while (d.clock.now() < until && d.handpiece.read(hs) && std::fabs(hs.speed_rpm) > 5.0) {
      (void)d.clock.sleepUntil(d.clock.now() + 10'000'000);
    }
    (void)d.handpiece.quickStop();
  }
  if (arm_up) {
    if (!d.arm.stop()) std::fprintf(log, "  arm: the stop command could not be sent; the robot's velocity timeout stops it\n");
  }
  d.meca_channel.close();
  d.adc.close();
  d.ati_bus.close();
  d.handpiece_bus.close();
  if (arm_up || handpiece_up) {
    std::fprintf(log, "devices left safe:%s%s connections closed\n", handpiece_up ? " file stopped," : "",
                 arm_up ? " arm at rest," : "");
  } else {
    std::fprintf(log, "no actuator had been started; connections closed\n");
  }
}

// The executive's view: the controller, with the watchdog's heartbeat.
struct WatchedApp {
  blackbox::RecordingApp<ControllerApp>& app;
  Watchdog& watchdog;
  void runTask(TaskId id, std::uint64_t tick, std::int64_t now_ns) { app.runTask(id, tick, now_ns); }
  void onTimingFaults(const TimingFaults& f) {
    app.onTimingFaults(f);
    watchdog.kick();
  }
  bool keepRunning() const { return !watchdog.tripped(); }
};

}  // namespace

int runRobot(const RobotConfig& config, const RobotRunOptions& options) {
  std::FILE* log = options.log;
  const RtReport rt = applyRealtime(config.rt);
  printRtReport(rt, log);
  if (rt.refused) {
    std::fprintf(log, "dentibot run: the real-time set-up failed and rt.on_failure = \"refuse\"\n");
    return kExitRtRefused;
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  g_devices.emplace(config);
  RobotDevices& d = *g_devices;
  std::fprintf(log, "bring-up (each device within %.1f s):\n", config.bring_up_timeout_s);
  BringUp bring(config, d, log);
  if (!bring.run()) {
    safeRelease(d, bring.armUp(), bring.handpieceUp(), log);
    return kExitDeviceFailed;
  }
  if (options.bring_up_only) {
    std::fprintf(log, "bring-up complete\n");
    safeRelease(d, true, true, log);
    return kExitOk;
  }

  ControllerConfig cc = config.controller;
  static control::CanalModel canal;
  canal = config.canal;
  cc.canal = &canal;
  // The gravity parameters: identified by moving the arm, or as configured.
  if (config.gravity_identify) {
    std::fprintf(log, "gravity identification: the wrist moves through %d poses around the start pose\n",
                 GravityRoutineConfig::kPoses);
    GravityRoutineConfig gc;
    gc.known_mass_kg = config.handpiece_mass_kg;
    gc.period_s = 1.0 / config.inner_rate_hz;
    GravityIdentificationRoutine routine(d.arm, d.ati, cc.arm, cc.geometry.T_R_S.R, gc);
    hal::TimeNs next = d.clock.now();
    while (routine.step() == GravityRoutineStatus::kRunning) {
      // The drive is kept served meanwhile (file stopped; its heartbeat and
      // PDOs drained, or the first command after the routine would see it
      // as lost), and so is the foot switch.
      if (!d.handpiece.command(hal::HandpieceCommand{})) {
        std::fprintf(log, "dentibot run: the handpiece drive failed during the identification: %s\n",
                     drivers::toString(d.handpiece.fault()));
        safeRelease(d, true, true, log);
        return kExitDeviceFailed;
      }
      hal::OperatorInputSample op;
      if (d.input.poll(op) && op.event == hal::OperatorEvent::kStop) {
        std::fprintf(log, "dentibot run: stopped by the dentist during the identification\n");
        safeRelease(d, true, true, log);
        return kExitOk;
      }
      next += static_cast<hal::TimeNs>(gc.period_s * 1e9);
      if (!d.clock.sleepUntil(next) || g_signals.load() > 0) break;
    }
    if (routine.status() != GravityRoutineStatus::kDone) {
      std::fprintf(log, "dentibot run: gravity identification failed: %s\n",
                   routine.status() == GravityRoutineStatus::kFailed ? routine.failure() : "interrupted");
      safeRelease(d, true, true, log);
      return kExitDeviceFailed;
    }
    cc.gravity = routine.result().params;
    std::fprintf(log, "  identified %.3f kg, mounting %.2f deg, residuals %.3f N %.2f mN*m\n", routine.identifiedMassKg(),
                 control::radToDeg(cc.gravity.mount_angle), routine.result().rms_force_residual,
                 routine.result().rms_torque_residual * 1e3);
  }

  ControllerDevices devices{d.arm, d.pots, d.ati, d.ring, &d.handpiece, &d.input};
  ExecutiveConfig ec;
  applyRates(TickRates{config.inner_rate_hz, config.outer_divider}, cc, ec);
  // The black box: opened once the configuration is final (its header
  // records it); a configured one that cannot be opened stops the run.
  if (config.blackbox_directory.empty()) {
    std::fprintf(log, "black box: none configured ([blackbox] directory); this run is not recorded\n");
  } else {
    std::string why;
    if (!openBlackBox(config, options, cc, ec, g_blackbox, why)) {
      std::fprintf(log, "dentibot run: black box: %s\n", why.c_str());
      safeRelease(d, true, true, log);
      return kExitDeviceFailed;
    }
    std::fprintf(log, "black box: %s (synced every %.2f s)\n", g_blackbox.name().c_str(), config.blackbox_fsync_period_s);
  }
  g_tap.emplace(devices, g_blackbox.isOpen() ? &g_blackbox : nullptr);
  g_app.emplace(g_tap->devices(), cc);
  blackbox::RecordingApp<ControllerApp> recording{*g_app, *g_tap};
  CyclicExecutive exec(d.clock, ec);
  std::string why;
  if (!d.watchdog.start(ec.period_ns, config.rt.watchdog_missed_ticks, config.rt.watchdog_priority, d.quick_stop, why)) {
    std::fprintf(log, "  warning: %s\n", why.c_str());
  }
  g_watchdog = &d.watchdog;
  WatchedApp watched{recording, d.watchdog};
  // Telemetry: a thread of its own drains the ring (sending never delays a
  // tick); without destinations it drains it all the same.
  TelemetryPublisher publisher(telemetry::runConstantsFor(cc));
  if (!publisher.open(config.telemetry, why)) {
    std::fprintf(log, "  warning: %s; no telemetry sent\n", why.c_str());
  } else {
    for (std::size_t i = 0; i < publisher.streamCount(); ++i) {
      std::fprintf(log, "telemetry to %s:%u, every %u tick(s)\n", publisher.endpoint(i).host,
                   static_cast<unsigned>(publisher.endpoint(i).port), static_cast<unsigned>(config.telemetry[i].every));
    }
  }
  TelemetrySender sender(d.ring, publisher);
  sender.start(config.rt.cpu);
  std::fprintf(log, "running the procedure at %.0f Hz (Ctrl-C: controlled stop; twice: immediate safe stop)\n",
               config.inner_rate_hz);
  const hal::TimeNs t0 = d.clock.now();
  hal::TimeNs last_status = t0;
  bool ended = false;
  while (g_signals.load() == 0 && !d.watchdog.tripped() && !ended) {
    exec.run(watched, 1);
    const ControllerRecord& r = g_app->lastRecord();
    const hal::TimeNs now = d.clock.now();
    if (now - last_status >= 1'000'000'000) {
      last_status = now;
      std::fprintf(log, "  t %7.1f s  %-6s %-22s  %-16s  depth %6.2f mm  f_z %5.2f N  tau_z %5.2f mN*m\n",
                   static_cast<double>(now - t0) * 1e-9, toString(r.verdict), toString(r.reason), fsm::toString(r.state),
                   r.depth * 1e3, r.wrench_F[2], r.wrench_F[5] * 1e3);
      std::fflush(log);
    }
    if (options.duration_s > 0 && static_cast<double>(now - t0) * 1e-9 >= options.duration_s) ended = true;
  }
  d.watchdog.stop();
  g_watchdog = nullptr;
  sender.stop();
  for (std::size_t i = 0; i < publisher.streamCount(); ++i) {
    const TelemetryStreamCounters tc = publisher.counters(i);
    std::fprintf(log, "telemetry to %s:%u: %llu sent, %llu dropped, %llu failed%s%s\n", publisher.endpoint(i).host,
                 static_cast<unsigned>(publisher.endpoint(i).port), static_cast<unsigned long long>(tc.sent),
                 static_cast<unsigned long long>(tc.dropped), static_cast<unsigned long long>(tc.failed),
                 tc.failed > 0 ? ", last: " : "", tc.failed > 0 ? std::strerror(tc.last_errno) : "");
  }
  if (d.ring.dropped() > 0) {
    std::fprintf(log, "telemetry ring: %llu records dropped (the sender fell behind)\n",
                 static_cast<unsigned long long>(d.ring.dropped()));
  }
  if (g_blackbox.isOpen()) {
    g_blackbox.close();
    std::fprintf(log, "black box %s: %llu ticks recorded, %llu lost%s%s\n", g_blackbox.name().c_str(),
                 static_cast<unsigned long long>(g_blackbox.written()), static_cast<unsigned long long>(g_blackbox.dropped()),
                 g_blackbox.lastErrno() != 0 ? "; last error: " : "",
                 g_blackbox.lastErrno() != 0 ? std::strerror(g_blackbox.lastErrno()) : "");
  }
  const ExecutiveStats& st = exec.stats();
  std::fprintf(log, "stopped after %llu ticks: %u tick overruns, %u slips, max wake-up latency %.1f us; watchdog %s\n",
               static_cast<unsigned long long>(st.ticks), st.tick_overruns, st.slips,
               static_cast<double>(st.max_wake_latency_ns) * 1e-3,
               d.watchdog.tripped() ? d.watchdog.reason() : "not tripped");
  std::fprintf(log, "verdict at the stop: %s (%s)\n", toString(g_app->verdict()), toString(g_app->freezeReason()));
  std::fprintf(log, "devices at the stop: arm %s, handpiece drive %s%s%s, F/T sensor %s; %u commands refused\n",
               drivers::toString(d.arm.state()), drivers::toString(d.handpiece.state()),
               d.handpiece.fault() != drivers::Cia402Fault::kNone ? ": " : "",
               d.handpiece.fault() != drivers::Cia402Fault::kNone ? drivers::toString(d.handpiece.fault()) : "",
               toString(d.ati.state()), g_app->commandFailures());
  safeRelease(d, true, true, log);
  if (d.watchdog.tripped()) return kExitFrozen;
  return g_app->verdict() == Verdict::kFreeze ? kExitFrozen : kExitOk;
}

}  // namespace dentibot::firmware::robot
