// dentibot-canmon: the bench monitor of the robot's CAN bus, live from a
// SocketCAN interface (or the wire-level bench's unix:PATH bus) or from a
// `candump -L` log. Decodes the ATI board's and the handpiece drive's
// traffic and the error frames with the drivers' codecs, follows rates,
// gaps, bus load, missing replies and late samples, and writes
// candump-compatible logs that canplayer plays back.
//   dentibot-canmon can0                  the refreshing view (a terminal), a summary at the end
//   dentibot-canmon can0 --lines          one line per frame: the candump -L line, then its decoding
//   dentibot-canmon -r capture.log        a capture decoded, as if live
//   dentibot-canmon can0 -w capture.log   and written for canplayer
// Exit status: 0; 2 bad option, configuration or log line (file:line:column);
// 3 the interface cannot be opened or a log cannot be written.
#define TOML_EXCEPTIONS 0
#include <poll.h>
#include <sys/stat.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <toml++/toml.h>

#include "bus_monitor.h"
#include "line_file_writer.h"
#include "dentibot/cli/stop_signals.h"
#include "dentibot/cli/options.h"
#include "dentibot/drivers/candump_log.h"
#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/firmware/robot/robot_config.h"

using namespace dentibot;
namespace candump = dentibot::drivers::candump;

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitDevice = 3;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

std::int64_t wallNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

// A CAN id or node number: decimal or 0x-prefixed hex, the whole text, within [0, max].
CLI::Validator IdNumber(unsigned long max) {
  return CLI::Validator(
      [max](std::string& t) -> std::string {
        const bool hex = t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
        const std::string digits = hex ? t.substr(2) : t;
        if (digits.empty() || digits.size() > 8) return "\"" + t + "\" is not a number (decimal or 0x hex)";
        unsigned long v = 0;
        for (char c : digits) {
          int d = -1;
          if (c >= '0' && c <= '9') d = c - '0';
          else if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
          else if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
          if (d < 0) return "\"" + t + "\" is not a number (decimal or 0x hex)";
          v = v * (hex ? 16 : 10) + static_cast<unsigned long>(d);
        }
        if (v > max) {
          char m[64];
          std::snprintf(m, sizeof m, " is out of range [0, 0x%lX]", max);
          return t + m;
        }
        t = std::to_string(v);
        return {};
      },
      "ID", "IdNumber");
}

// The ATI calibration as the board reports it, from a TOML file.
bool loadCalibration(const std::string& path, drivers::ati::Calibration& cal, std::string& why) {
  toml::parse_result parsed = toml::parse_file(path);
  if (!parsed) {
    why = path + ": " + std::string(parsed.error().description());
    return false;
  }
  const toml::table& t = parsed.table();
  for (const auto& [key, node] : t) {
    const std::string k(key.str());
    if (k != "counts_per_force" && k != "counts_per_torque" && k != "force_unit" && k != "torque_unit" &&
        k != "matrix") {
      why = path + ": unknown key " + k;
      return false;
    }
  }
  auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi, std::int64_t& out) {
    const auto v = t[key].value<std::int64_t>();
    if (!v) {
      why = path + ": " + key + " is required (an integer)";
      return false;
    }
    if (*v < lo || *v > hi) {
      why = path + ": " + key + " = " + std::to_string(*v) + " is out of range [" + std::to_string(lo) + ", " +
            std::to_string(hi) + "]";
      return false;
    }
    out = *v;
    return true;
  };
  std::int64_t cpf = 0, cpt = 0, fu = 0, tu = 0;
  if (!integer("counts_per_force", 1, 1'000'000'000, cpf) || !integer("counts_per_torque", 1, 1'000'000'000, cpt) ||
      !integer("force_unit", 1, 6, fu) || !integer("torque_unit", 1, 6, tu))
    return false;
  const toml::array* rows = t["matrix"].as_array();
  if (rows == nullptr || rows->size() != 6) {
    why = path + ": matrix must be 6 rows (Fx..Tz) of 6 numbers (SG0..SG5)";
    return false;
  }
  for (std::size_t r = 0; r < 6; ++r) {
    const toml::array* row = (*rows)[r].as_array();
    if (row == nullptr || row->size() != 6) {
      why = path + ": matrix row " + std::to_string(r) + " must hold 6 numbers";
      return false;
    }
    for (std::size_t c = 0; c < 6; ++c) {
      const auto v = (*row)[c].value<double>();
      if (!v || !std::isfinite(*v)) {
        why = path + ": matrix[" + std::to_string(r) + "][" + std::to_string(c) + "] is not a finite number";
        return false;
      }
      cal.matrix[r][c] = static_cast<float>(*v);
    }
  }
  cal.counts_per_force = static_cast<std::uint32_t>(cpf);
  cal.counts_per_torque = static_cast<std::uint32_t>(cpt);
  cal.force_unit = static_cast<std::uint8_t>(fu);
  cal.torque_unit = static_cast<std::uint8_t>(tu);
  return true;
}

struct Options {
  std::string interface;
  std::string read_path, write_path, config_path, calibration_path;
  bool lines = false;
  bool quiet = false;
  double duration_s = 0.0;
  std::uint64_t count = 0;
  double refresh_ms = 500.0;
};

// Prints one frame's line and its alarms (--lines), or the alarms alone.
void report(const char* log_line, const canmon::FrameReport& rep, const Options& o) {
  if (o.lines) std::printf("%s  %s\n", log_line, rep.text.c_str());
  if (!o.quiet)
    for (const std::string& a : rep.alarms) std::printf("!! %s\n", a.c_str());
}

int replay(const Options& o, canmon::BusMonitor& monitor, tools::LineFileWriter& writer) {
  std::FILE* in = std::fopen(o.read_path.c_str(), "r");
  if (in == nullptr) {
    std::fprintf(stderr, "dentibot-canmon: cannot read %s: %s\n", o.read_path.c_str(), std::strerror(errno));
    return kExitUsage;
  }
  char* line = nullptr;
  std::size_t capacity = 0;
  std::size_t number = 0;
  ssize_t n = 0;
  std::uint64_t frames = 0;
  std::int64_t last_ns = 0;
  int status = 0;
  while ((n = getline(&line, &capacity, in)) >= 0) {
    ++number;
    candump::LogRecord rec;
    const candump::ParseResult pr = candump::parseLine(line, static_cast<std::size_t>(n), rec);
    if (pr.error == candump::ParseError::kEmpty) continue;
    if (!pr.ok()) {
      std::fprintf(stderr, "dentibot-canmon: %s:%zu:%zu: %s\n", o.read_path.c_str(), number, pr.column,
                   candump::toString(pr.error));
      status = kExitUsage;
      break;
    }
    char out[candump::kMaxLineLength + 1];
    const std::size_t len = candump::formatLine(rec, out, sizeof out);
    const canmon::FrameReport rep = monitor.feed(rec.frame, rec.time_ns);
    report(out, rep, o);
    if (!writer.write(out, len)) {
      status = kExitDevice;
      break;
    }
    last_ns = rec.time_ns;
    if (o.count != 0 && ++frames >= o.count) break;
  }
  const bool read_error = std::ferror(in) != 0;
  std::free(line);
  std::fclose(in);
  if (read_error && status == 0) {
    std::fprintf(stderr, "dentibot-canmon: reading %s failed\n", o.read_path.c_str());
    status = kExitUsage;
  }
  for (const std::string& a : monitor.finish(last_ns)) if (!o.quiet) std::printf("!! %s\n", a.c_str());
  if (!writer.close() && status == 0) status = kExitDevice;
  std::printf("%s", monitor.view(last_ns).c_str());
  return status;
}

int live(const Options& o, canmon::BusMonitor& monitor, tools::LineFileWriter& writer) {
  firmware::MonotonicClock clock;
  drivers::SocketCanConfig cfg;
  if (!drivers::setCanInterface(cfg, o.interface.c_str())) {
    std::fprintf(stderr, "dentibot-canmon: interface name \"%s\" is too long\n", o.interface.c_str());
    return kExitUsage;
  }
  cfg.deliver_error_frames = true;
  drivers::SocketCanBus bus(clock);
  char why[256];
  if (!bus.open(cfg, why, sizeof why)) {
    std::fprintf(stderr, "dentibot-canmon: %s\n", why);
    return kExitDevice;
  }
  cli::onStopSignals(onSignal);

  const bool screen = !o.lines && isatty(STDOUT_FILENO) == 1;
  const hal::TimeNs start = clock.now();
  const hal::TimeNs end = o.duration_s > 0 ? start + static_cast<hal::TimeNs>(o.duration_s * 1e9) : 0;
  const hal::TimeNs refresh = static_cast<hal::TimeNs>(o.refresh_ms * 1e6);
  hal::TimeNs next_refresh = start + refresh;
  std::uint64_t frames = 0;
  bool closed_reported = false;
  int status = 0;
  if (!screen && !o.lines) std::fprintf(stderr, "dentibot-canmon: listening on %s (Ctrl-C for the summary)\n", o.interface.c_str());
  while (g_stop == 0) {
    const hal::TimeNs now = clock.now();
    if (end != 0 && now >= end) break;
    hal::TimeNs deadline = next_refresh;
    if (end != 0 && end < deadline) deadline = end;
    hal::CanFrame f;
    const hal::CanIoResult rc = bus.receive(f, deadline);
    if (rc == hal::CanIoResult::kOk) {
      closed_reported = false;
      const std::int64_t t = f.device_stamp_ns != 0 ? f.device_stamp_ns : wallNowNs();
      candump::LogRecord rec;
      std::snprintf(rec.interface, sizeof rec.interface, "%s",
                    o.interface.rfind("unix:", 0) == 0 ? "vcan0" : o.interface.c_str());
      rec.frame = f;
      rec.frame.stamp_ns = rec.frame.device_stamp_ns = 0;
      rec.time_ns = t;
      char out[candump::kMaxLineLength + 1];
      const std::size_t len = candump::formatLine(rec, out, sizeof out);
      const canmon::FrameReport rep = monitor.feed(rec.frame, t);
      if (!screen) report(out, rep, o);
      if (!writer.write(out, len)) {
        status = kExitDevice;
        break;
      }
      if (o.lines) std::fflush(stdout);
      if (o.count != 0 && ++frames >= o.count) break;
    } else if (rc == hal::CanIoResult::kClosed) {
      if (!closed_reported) std::fprintf(stderr, "dentibot-canmon: %s is down or gone; waiting for it\n", o.interface.c_str());
      closed_reported = true;
      timespec ts{0, 50'000'000};
      nanosleep(&ts, nullptr);
    }
    if (clock.now() >= next_refresh) {
      next_refresh += refresh;
      const std::int64_t wall = wallNowNs();
      const std::vector<std::string> alarms = monitor.advance(wall);
      if (!screen && !o.quiet)
        for (const std::string& a : alarms) std::printf("!! %s\n", a.c_str());
      if (screen) std::printf("\033[H\033[2J%s  %s\n%s", "dentibot-canmon", o.interface.c_str(), monitor.view(wall).c_str());
      std::fflush(stdout);
    }
  }
  if (!writer.close() && status == 0) status = kExitDevice;
  const std::int64_t wall = wallNowNs();
  for (const std::string& a : monitor.finish(wall))
    if (!o.quiet) std::printf("!! %s\n", a.c_str());
  std::printf("%s", monitor.view(wall).c_str());
  const hal::CanBusCounters c = bus.counters();
  std::printf("interface %s: %u frames received, %u dropped by the kernel (rx overflow), %u reopens\n",
              o.interface.c_str(), c.rx_frames, c.rx_overflows, c.reopens);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dentibot-canmon: the bench monitor of the robot's CAN bus (ATI NETCANOEM board, CiA 402 handpiece drive, "
      "error frames). Live from a SocketCAN interface or a candump -L log; decodes every frame, follows rates, "
      "gaps, bus load, missing replies and late samples; writes candump-compatible logs.\n"
      "Exit status: 0; 2 bad option, configuration or log line; 3 interface or log file failure."};
  Options o;
  canmon::MonitorConfig mc;
  std::string ati_base, node, rpdo, tpdo;
  double bitrate = 0, sample_ms = 0, reply_ms = 0, sdo_ms = 0;
  app.add_option("INTERFACE", o.interface, "SocketCAN interface (can0, vcan0) or unix:PATH (the wire-level bench's bus)");
  app.add_option("-r,--read", o.read_path, "decode a candump -L log instead of an interface");
  app.add_option("-w,--write", o.write_path, "write every frame seen to this candump -L log (canplayer plays it back)");
  app.add_flag("--lines", o.lines, "one line per frame (its candump -L line, then the decoding) instead of the view");
  app.add_flag("-q,--quiet", o.quiet, "no alarm lines (missing replies, late samples, gaps, errors); the summary stays");
  app.add_option("--config", o.config_path,
                 "the robot's configuration (config/bench.toml): interface, bit rate, ATI base id, handpiece node, "
                 "PDO ids, the drive's scaling and periods, the loop's rate");
  app.add_option("--bitrate", bitrate, "bit rate of the bus in bit/s, for the bus load [default: 1000000]")
      ->check(cli::Integer(10'000, 2'000'000));
  app.add_option("--ati-base", ati_base, "the ATI board's 7-bit base id [default: 0x20]")->transform(IdNumber(0x7F));
  app.add_option("--node", node, "the handpiece drive's CANopen node id [default: 1]")->transform(IdNumber(127));
  app.add_option("--rpdo1-cob-id", rpdo, "the drive's RPDO1 id [default: 0x200 + node]")->transform(IdNumber(0x7FF));
  app.add_option("--tpdo1-cob-id", tpdo, "the drive's TPDO1 id [default: 0x180 + node]")->transform(IdNumber(0x7FF));
  app.add_option("--calibration", o.calibration_path,
                 "the ATI calibration (TOML: counts_per_force, counts_per_torque, force_unit, torque_unit, matrix = 6 "
                 "rows of 6); without it, it is read off the bus when the driver reads it at start-up");
  app.add_option("--sample-period-ms", sample_ms,
                 "the controller's ATI polling period: a sample more than 1.5 periods after the last is late "
                 "[default: 10, or the configured inner rate]")
      ->check(cli::Number(0.1, 10'000));
  app.add_option("--reply-timeout-ms", reply_ms, "an ATI gauge request unanswered this long is a missing reply [default: 5]")
      ->check(cli::Number(0.1, 10'000));
  app.add_option("--sdo-timeout-ms", sdo_ms, "an SDO request unanswered this long is a missing reply [default: 100]")
      ->check(cli::Number(1, 60'000));
  app.add_option("--duration", o.duration_s, "live: stop after this many seconds (0: until Ctrl-C)")
      ->check(cli::Number(0, 1e6));
  app.add_option("--count", o.count, "stop after this many frames (0: no limit)")->check(cli::Integer(0, 1'000'000'000'000LL));
  app.add_option("--refresh-ms", o.refresh_ms, "live: the view's refresh period")->check(cli::Number(50, 60'000))->capture_default_str();

  return cli::runProgram(app, argc, argv, [&]() -> int {
    if (o.read_path.empty() == o.interface.empty() && o.config_path.empty()) {
      std::fprintf(stderr, "dentibot-canmon: give an INTERFACE or -r FILE (one of them)%s\n",
                   o.read_path.empty() ? "" : ", not both");
      return kExitUsage;
    }
    if (!o.read_path.empty() && !o.interface.empty()) {
      std::fprintf(stderr, "dentibot-canmon: give an INTERFACE or -r FILE, not both\n");
      return kExitUsage;
    }
    if (!o.config_path.empty()) {
      firmware::robot::RobotConfig rc;
      firmware::robot::ConfigProblems problems;
      if (!firmware::robot::loadRobotConfig(o.config_path.c_str(), rc, problems)) {
        for (const std::string& m : problems.messages) std::fprintf(stderr, "dentibot-canmon: %s\n", m.c_str());
        return kExitUsage;
      }
      if (o.interface.empty() && o.read_path.empty()) o.interface = rc.can.interface.data();
      mc.bitrate = rc.can_bitrate;
      mc.ati_base_id = rc.ati.base_id;
      mc.node_id = rc.handpiece.node_id;
      mc.rpdo1_cob_id = rc.handpiece.rpdo1_cob_id;
      mc.tpdo1_cob_id = rc.handpiece.tpdo1_cob_id;
      mc.velocity_units_per_rpm = rc.handpiece.velocity_units_per_rpm;
      mc.rated_torque_nm = rc.handpiece.rated_torque_nm;
      mc.heartbeat_period_s = rc.handpiece.heartbeat_ms * 1e-3;
      mc.tpdo_period_s = rc.handpiece.tpdo_event_ms * 1e-3;
      mc.sample_period_s = 1.0 / rc.inner_rate_hz;
    }
    if (bitrate > 0) mc.bitrate = static_cast<std::uint32_t>(bitrate);
    if (!ati_base.empty()) mc.ati_base_id = static_cast<std::uint8_t>(std::stoul(ati_base));
    if (!node.empty()) mc.node_id = static_cast<std::uint8_t>(std::stoul(node));
    if (!rpdo.empty()) mc.rpdo1_cob_id = static_cast<std::uint32_t>(std::stoul(rpdo));
    if (!tpdo.empty()) mc.tpdo1_cob_id = static_cast<std::uint32_t>(std::stoul(tpdo));
    if (sample_ms > 0) mc.sample_period_s = sample_ms * 1e-3;
    if (reply_ms > 0) mc.reply_timeout_s = reply_ms * 1e-3;
    if (sdo_ms > 0) mc.sdo_timeout_s = sdo_ms * 1e-3;
    if (!o.calibration_path.empty()) {
      drivers::ati::Calibration cal;
      std::string why;
      if (!loadCalibration(o.calibration_path, cal, why)) {
        std::fprintf(stderr, "dentibot-canmon: %s\n", why.c_str());
        return kExitUsage;
      }
      mc.calibration = cal;
    }
    tools::LineFileWriter writer("dentibot-canmon", "log");
    if (!o.write_path.empty() && !writer.open(o.write_path)) return errno == EEXIST ? kExitUsage : kExitDevice;
    canmon::BusMonitor monitor(mc);
    return o.read_path.empty() ? live(o, monitor, writer) : replay(o, monitor, writer);
  });
}
