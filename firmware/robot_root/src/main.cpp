// dentibot: the robot's program.
//   dentibot run --config FILE           bring-up, gravity identification, the procedure
//   dentibot check-config FILE           validate a configuration and print what it sets
//   dentibot latency [--seconds S] [--hz 100|1000]
//                                        the executive's wake-up latency histogram
//   dentibot calibrate pots ...          the string pots' voltage -> length calibration
//   dentibot replay FILE                 rerun the controller core on a black box's inputs,
//                                        compare every output bit for bit
//   dentibot sim [options]               the simulator (runs dentibot-sim, installed beside this
//                                        program: the robot binary holds no simulator code)
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "dentibot/cli/options.h"
#include "dentibot/drivers/iio_adc.h"
#include "dentibot/drivers/string_pot_calibration.h"
#include "dentibot/firmware/blackbox/replay.h"
#include "dentibot/firmware/build_identity.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/firmware/robot/latency.h"
#include "dentibot/firmware/robot/robot_config.h"
#include "dentibot/firmware/robot/robot_run.h"
#include "dentibot/firmware/robot/rt_setup.h"

using namespace dentibot;
using namespace dentibot::firmware::robot;

namespace {

int execSimulator(int argc, char** argv) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "dentibot: cannot find its own path: %s\n", std::strerror(errno));
    return 2;
  }
  self[n] = '\0';
  char* slash = std::strrchr(self, '/');
  if (slash == nullptr) return 2;
  *slash = '\0';
  // Installed side by side (bin/), or in the build tree (firmware/robot_root
  // beside firmware/sim_root).
  const std::string candidates[] = {std::string(self) + "/dentibot-sim", std::string(self) + "/../sim_root/dentibot-sim"};
  for (const std::string& target : candidates) {
    if (access(target.c_str(), X_OK) != 0) continue;
    std::vector<char*> args;
    args.push_back(const_cast<char*>(target.c_str()));
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(target.c_str(), args.data());
    std::fprintf(stderr, "dentibot: cannot run the simulator %s: %s\n", target.c_str(), std::strerror(errno));
    return 2;
  }
  std::fprintf(stderr, "dentibot: the simulator dentibot-sim is not installed beside %s\n", self);
  return 2;
}

int replayBlackBox(const std::string& path) {
  using namespace dentibot::firmware::blackbox;
  ReplayResult r;
  std::string why;
  const auto progress = [](std::uint64_t ticks) {
    std::fprintf(stderr, "  %llu ticks replayed\n", static_cast<unsigned long long>(ticks));
  };
  if (!replayFile(path, r, why, progress, 30000)) {
    std::fprintf(stderr, "dentibot replay: %s\n", why.c_str());
    return 2;
  }
  std::printf("black box %s\n  recorded by %s\n  build %s\n  this build %s\n", path.c_str(), r.header.producer.c_str(),
              r.header.build.c_str(), firmware::buildIdentity());
  std::printf("  %llu tick records (ticks %llu..%llu), %llu CRC failures, %llu gaps, %llu trailing bytes\n",
              static_cast<unsigned long long>(r.read.records), static_cast<unsigned long long>(r.read.first_tick),
              static_cast<unsigned long long>(r.read.last_tick), static_cast<unsigned long long>(r.read.crc_failures),
              static_cast<unsigned long long>(r.read.gaps), static_cast<unsigned long long>(r.read.trailing_bytes));
  switch (r.outcome) {
    case ReplayOutcome::kMatched:
      std::printf("replay: all %llu ticks reproduced bit for bit\n", static_cast<unsigned long long>(r.ticks));
      return 0;
    case ReplayOutcome::kDiffers:
      std::printf("replay: tick %llu differs (the %llu ticks before it reproduced): %s\n",
                  static_cast<unsigned long long>(r.differing_tick), static_cast<unsigned long long>(r.ticks - 1),
                  r.first_difference.c_str());
      if (r.header.build != firmware::buildIdentity()) {
        std::printf("  (recorded by another build: a different compiler or source may round differently)\n");
      }
      return 1;
    case ReplayOutcome::kIncomplete:
      std::printf("replay: ticks 0..%llu reproduced bit for bit; the record is not continuous after tick %llu,\n"
                  "  so the controller's state beyond it is unknown and the replay stops there\n",
                  static_cast<unsigned long long>(r.stopped_after_tick), static_cast<unsigned long long>(r.stopped_after_tick));
      return 3;
  }
  return 2;
}

bool loadOrReport(const std::string& path, RobotConfig& cfg) {
  ConfigProblems problems;
  if (loadRobotConfig(path.c_str(), cfg, problems)) return true;
  std::fprintf(stderr, "dentibot: %s: %zu problem%s:\n", path.c_str(), problems.messages.size(),
               problems.messages.size() == 1 ? "" : "s");
  for (const std::string& m : problems.messages) std::fprintf(stderr, "  %s\n", m.c_str());
  return false;
}

void printConfig(const RobotConfig& c) {
  std::printf("devices:\n");
  std::printf("  CAN bus       %s at %u bit/s\n", c.can.interface.data(), unsigned(c.can_bitrate));
  std::printf("  F/T sensor    ATI NETCANOEM, base id 0x%02X, calibration %u; handpiece %.3f kg\n",
              unsigned(c.ati.base_id), unsigned(c.ati.calibration_index), c.handpiece_mass_kg);
  std::printf("  arm           Meca500 at %s:%u, velocity timeout %.3f s\n", c.meca.address.c_str(), unsigned(c.meca.port),
              c.meca_driver.velocity_timeout_s);
  std::printf("  string pots   IIO device %s, channels", c.adc.device.data());
  for (int ch : c.adc.channels) std::printf(" %d", ch);
  std::printf(" (%s), valid counts [%d, %d]\n", c.adc.buffered ? "buffered" : "polled", int(c.pots.min_valid_count),
              int(c.pots.max_valid_count));
  std::printf("  handpiece     CiA 402 node %u, max %.0f rpm, rated torque %.1f mN*m\n", unsigned(c.handpiece.node_id),
              c.handpiece.max_speed_rpm, c.handpiece.rated_torque_nm * 1e3);
  std::printf("  foot switch   %s, %zu keys bound\n", c.operator_input.path.data(), c.operator_input.key_count);
  std::printf("canal:          %s (%s, %.2f mm)\n", c.canal_file.c_str(), c.canal.name, c.canal.length_mm);
  std::printf("gravity:        %s\n", c.gravity_identify ? "identified at start-up" : "as configured");
  std::printf("rates:          %.0f Hz inner, every %d ticks outer\n", c.inner_rate_hz, c.outer_divider);
  std::printf("limits:         apical force %.2f N, axial torque %.1f mN*m, patient speed check %s\n",
              c.controller.supervisor.apical_force_limit, c.controller.supervisor.axial_torque_limit * 1e3,
              c.controller.supervisor.check_patient_speed ? "on" : "off");
  std::printf("real time:      SCHED_FIFO %d, CPU %d, memory %s, on failure %s; watchdog after %d ticks at %d\n",
              c.rt.priority, c.rt.cpu, c.rt.lock_memory ? "locked" : "not locked",
              c.rt.on_failure == RtFailurePolicy::kRefuse ? "refuse" : "run degraded", c.rt.watchdog_missed_ticks,
              c.rt.watchdog_priority);
  std::printf("telemetry:     ");
  if (c.telemetry.empty()) std::printf(" none (outbound only when configured)");
  for (const firmware::TelemetryDestination& t : c.telemetry) {
    std::printf(" %s:%u every %u tick(s);", t.endpoint.host, static_cast<unsigned>(t.endpoint.port),
                static_cast<unsigned>(t.every));
  }
  std::printf("\n");
  if (c.blackbox_directory.empty()) {
    std::printf("black box:      none (the run is not recorded)\n");
  } else {
    std::printf("black box:      %s/dentibot-<UTC time>.dbbx, synced every %.2f s\n", c.blackbox_directory.c_str(),
                c.blackbox_fsync_period_s);
  }
}

// Calibration points: "string,volts,length_mm" per line (# comments).
bool readPoints(const std::string& path, std::vector<drivers::PotCalibrationPoint>& points) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "dentibot calibrate pots: cannot read %s: %s\n", path.c_str(), std::strerror(errno));
    return false;
  }
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#' || line.compare(b, 6, "string") == 0) continue;
    int s = 0;
    double v = 0, l = 0;
    char tail = 0;
    if (std::sscanf(line.c_str(), " %d , %lf , %lf %c", &s, &v, &l, &tail) != 3 || s < 1 || s > 6 || !std::isfinite(v) ||
        !std::isfinite(l) || l <= 0) {
      std::fprintf(stderr, "dentibot calibrate pots: %s:%d: expected \"string,volts,length_mm\" with string 1-6, not \"%s\"\n",
                   path.c_str(), n, line.c_str());
      return false;
    }
    points.push_back({s - 1, v, l * 1e-3});
  }
  return true;
}

// Live: the engineer sets every string to a known length on the jig; the ADC
// is averaged over 100 scans for each.
bool livePoints(const RobotConfig& cfg, std::vector<drivers::PotCalibrationPoint>& points) {
  firmware::MonotonicClock clock;
  drivers::IioAdc adc(clock);
  char err[256];
  if (!adc.open(cfg.adc, err, sizeof err)) {
    std::fprintf(stderr, "dentibot calibrate pots: %s\n", err);
    return false;
  }
  std::string line;
  for (;;) {
    std::printf("known length of every string on the jig, mm (empty line: done): ");
    std::fflush(stdout);
    if (!std::getline(std::cin, line) || line.empty()) break;
    char* end = nullptr;
    const double l = std::strtod(line.c_str(), &end);
    if (end == line.c_str() || *end != '\0' || !(l > 0 && l < 1000)) {
      std::printf("  not a length in mm: %s\n", line.c_str());
      continue;
    }
    std::array<double, 6> sum{};
    int scans = 0;
    for (int k = 0; k < 1000 && scans < 100; ++k) {
      hal::AdcSample s;
      if (adc.read(s) && s.health.ok()) {
        for (std::size_t i = 0; i < 6; ++i) sum[i] += (s.counts[i] + s.offset) * s.volts_per_count;
        ++scans;
      }
      (void)clock.sleepUntil(clock.now() + 1'000'000);
    }
    if (scans < 10) {
      std::fprintf(stderr, "dentibot calibrate pots: the ADC delivered %d scans\n", scans);
      return false;
    }
    for (int i = 0; i < 6; ++i) points.push_back({i, sum[static_cast<std::size_t>(i)] / scans, l * 1e-3});
    std::printf("  %d scans averaged\n", scans);
  }
  return true;
}

int calibratePots(const std::string& samples, const std::string& config_path) {
  std::vector<drivers::PotCalibrationPoint> points;
  if (!samples.empty()) {
    if (!readPoints(samples, points)) return 2;
  } else {
    RobotConfig cfg;
    if (!loadOrReport(config_path, cfg)) return 2;
    if (!livePoints(cfg, points)) return 3;
  }
  const auto fits = drivers::fitPotCalibration(points.data(), points.size());
  std::printf("| string | points | fixed length [mm] | gain [mm/V] | RMS residual [mm] | max residual [mm] |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|\n");
  bool all = true;
  for (int i = 0; i < 6; ++i) {
    const drivers::PotFit& f = fits[static_cast<std::size_t>(i)];
    if (!f.ok) {
      std::printf("| %d | %d | - | - | - | - |\n", i + 1, f.points);
      all = false;
      continue;
    }
    std::printf("| %d | %d | %.4f | %.5f | %.4f | %.4f |\n", i + 1, f.points, f.fixed_length_m * 1e3,
                f.metres_per_volt * 1e3, f.rms_residual_m * 1e3, f.max_residual_m * 1e3);
  }
  if (!all) {
    std::fprintf(stderr, "dentibot calibrate pots: every string needs readings at two or more lengths\n");
    return 2;
  }
  std::printf("\n# for [devices.pots] of the configuration:\nfixed_length_mm = [");
  for (int i = 0; i < 6; ++i) std::printf("%s%.4f", i ? ", " : "", fits[static_cast<std::size_t>(i)].fixed_length_m * 1e3);
  std::printf("]\nmm_per_volt = [");
  for (int i = 0; i < 6; ++i) std::printf("%s%.5f", i ? ", " : "", fits[static_cast<std::size_t>(i)].metres_per_volt * 1e3);
  std::printf("]\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "sim") == 0) return execSimulator(argc, argv);
  if (argc >= 2 && argv[1][0] != '-') {
    bool known = false;
    for (const char* s : {"run", "check-config", "latency", "calibrate", "replay"}) known = known || std::strcmp(argv[1], s) == 0;
    if (!known) {
      std::fprintf(stderr, "dentibot: unknown subcommand \"%s\" (run, check-config, latency, calibrate, replay, sim; dentibot --help)\n",
                   argv[1]);
      return 2;
    }
  }

  CLI::App app{"dentibot: the DentiBot controller on the robot (see also: dentibot sim --help)", "dentibot"};
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 done; 1 the run ended in a FREEZE or a watchdog trip; 2 bad usage or configuration;\n"
      "3 a device absent or failing at bring-up; 4 the real-time set-up refused.\n"
      "replay: 0 every tick reproduced bit for bit, 1 a tick differs, 2 the file unreadable or not a black box,\n"
      "3 reproduced up to a gap or a corrupt record, where the replay stopped.");

  std::string config_path;
  double duration = 0;
  bool bring_up_only = false;
  CLI::App* run = app.add_subcommand("run", "bring-up, gravity identification, then the procedure under the executive");
  run->add_option("--config", config_path, "the robot's configuration (TOML; config/bench.toml documents it)")->required();
  run->add_option("--duration", duration, "stop after this many seconds (0: until stopped)")
      ->check(cli::Number(0.0, 86400.0));
  run->add_flag("--bring-up-only", bring_up_only, "stop after the devices are up (a wiring check)");

  std::string check_path;
  CLI::App* check = app.add_subcommand("check-config", "validate a configuration file and print what it sets");
  check->add_option("FILE", check_path, "the configuration")->required();

  LatencyRun lat;
  std::string hz = "100";
  CLI::App* latency = app.add_subcommand("latency", "the executive's wake-up latency histogram (as cyclictest measures it)");
  latency->add_option("--seconds", lat.seconds, "how long to measure")->check(cli::Number(0.1, 3600.0))->capture_default_str();
  latency->add_option("--hz", hz, "the tick rate")->check(CLI::IsMember({"100", "1000"}))->capture_default_str();
  latency->add_option("--priority", lat.priority, "SCHED_FIFO priority (0: the normal scheduler)")
      ->check(cli::Integer(0, 98))
      ->capture_default_str();
  latency->add_option("--cpu", lat.cpu, "pin to this CPU (-1: any)")->check(cli::Integer(-1, 1023))->capture_default_str();

  std::string samples, cal_config;
  CLI::App* calibrate = app.add_subcommand("calibrate", "bench calibrations");
  calibrate->require_subcommand(1);
  CLI::App* pots = calibrate->add_subcommand(
      "pots", "string pots: readings at known lengths in, each string's fixed length and gain with residuals out");
  auto* samples_opt = pots->add_option("--samples", samples, "CSV of readings: string (1-6), volts, length_mm");
  pots->add_option("--config", cal_config, "live: read the configured ADC while the jig sets known lengths")
      ->excludes(samples_opt);

  std::string replay_path;
  CLI::App* replay = app.add_subcommand(
      "replay", "rerun the controller core on a black box's recorded inputs and compare every output bit for bit");
  replay->add_option("FILE", replay_path, "the black box (dentibot run, dentibot sim --blackbox)")->required();

  return cli::runProgram(app, argc, argv, [&]() -> int {
    if (*replay) return replayBlackBox(replay_path);
    if (*check) {
      RobotConfig cfg;
      if (!loadOrReport(check_path, cfg)) return 2;
      printConfig(cfg);
      std::printf("%s: valid\n", check_path.c_str());
      return 0;
    }
    if (*run) {
      RobotConfig cfg;
      if (!loadOrReport(config_path, cfg)) return 2;
      RobotRunOptions opt;
      opt.duration_s = duration;
      opt.bring_up_only = bring_up_only;
      opt.config_path = config_path;
      return runRobot(cfg, opt);
    }
    if (*latency) {
      lat.hz = std::stod(hz);
      RtSettings rt;
      rt.priority = lat.priority;
      rt.cpu = lat.cpu;
      rt.on_failure = RtFailurePolicy::kDegraded;
      const RtReport report = applyRealtime(rt);
      printRtReport(report, stdout);
      if (lat.priority > 0 && !report.scheduler_set) lat.priority = 0;
      LatencyHistogram h;
      if (!measureLatency(lat, h, stdout)) {
        std::fprintf(stderr, "dentibot latency: the clock could not be slept on\n");
        return 3;
      }
      printLatency(lat, h, stdout);
      return 0;
    }
    if (*pots) {
      if (samples.empty() && cal_config.empty()) {
        std::fprintf(stderr, "dentibot calibrate pots: give --samples FILE or --config FILE (live)\n");
        return 2;
      }
      return calibratePots(samples, cal_config);
    }
    return 2;
  });
}
