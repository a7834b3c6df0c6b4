// dentibot-plant: the simulated plant as its own process on the wall clock,
// serving the robot's real interfaces (the wire-level bench, after
// ArduPilot's SITL), so that `dentibot run`, unchanged, runs against it:
//   - the Meca500's control port over TCP (one client; a second one is
//     refused with [3001] as the robot refuses it);
//   - the CAN bus as a Unix SEQPACKET virtual bus ("unix:PATH" in the
//     robot's configuration) with the ATI board and the handpiece's CiA 402
//     drive on it;
//   - the string pots as an IIO sysfs tree rewritten at every conversion;
//   - the foot switch as input_event records on a FIFO, pressed by the
//     simulated dentist, who decides from the controller's telemetry (what a
//     dentist sees on the GUI), never from the controller's internals.
// Where to serve comes from the robot's own configuration file
// (config/plant.toml), so that the two always agree. No driver code: every
// protocol is spoken by the emulators' own code (sim/).
//   dentibot-plant --config config/plant.toml [--duration S] [--file S1,S2]
// It serves until --duration or a signal; scripts/run-bench-sim.sh stops the
// robot program and then the plant when the dentist has ended the treatment.
// Exit status: 0; 2 bad option or configuration; 3 an interface could not
// be served.
#define TOML_EXCEPTIONS 0
#include <arpa/inet.h>
#include <linux/input.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>
#include <toml++/toml.h>

#include "dentibot/cli/options.h"
#include "dentibot/cli/stop_signals.h"
#include "dentibot/control/canal_path.h"
#include "dentibot/firmware/canal_file.h"
#include "dentibot/firmware/sim_rig.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/firmware/telemetry_record.h"
#include "dentibot/sim/cia402_drive_emulator.h"
#include "dentibot/sim/file_size.h"
#include "dentibot/sim/meca500_emulator.h"
#include "dentibot/sim/plant.h"
#include "dentibot/sim/sim_operators.h"
#include "dentibot/sim/simulated_clock.h"
#include "dentibot/sim/wire/foot_switch_fifo.h"
#include "dentibot/sim/wire/iio_tree.h"
#include "dentibot/sim/wire/robot_control_port.h"
#include "dentibot/sim/wire/virtual_can_server.h"

namespace {

using namespace dentibot;

constexpr int kExitUsage = 2;
constexpr int kExitServe = 3;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

// Linux key codes of the names a foot-switch binding may use: letters,
// digits, F1-F10 (<linux/input.h>).
bool keyCode(const std::string& name, std::uint16_t& code) {
  static constexpr struct {
    char c;
    std::uint16_t code;
  } kLetters[] = {{'A', KEY_A}, {'B', KEY_B}, {'C', KEY_C}, {'D', KEY_D}, {'E', KEY_E}, {'F', KEY_F}, {'G', KEY_G},
                  {'H', KEY_H}, {'I', KEY_I}, {'J', KEY_J}, {'K', KEY_K}, {'L', KEY_L}, {'M', KEY_M}, {'N', KEY_N},
                  {'O', KEY_O}, {'P', KEY_P}, {'Q', KEY_Q}, {'R', KEY_R}, {'S', KEY_S}, {'T', KEY_T}, {'U', KEY_U},
                  {'V', KEY_V}, {'W', KEY_W}, {'X', KEY_X}, {'Y', KEY_Y}, {'Z', KEY_Z}};
  if (name.rfind("KEY_", 0) != 0) return false;
  const std::string k = name.substr(4);
  if (k.size() == 1) {
    for (const auto& l : kLetters) {
      if (l.c == k[0]) {
        code = l.code;
        return true;
      }
    }
    if (k[0] >= '1' && k[0] <= '9') {
      code = static_cast<std::uint16_t>(KEY_1 + (k[0] - '1'));
      return true;
    }
    if (k[0] == '0') {
      code = KEY_0;
      return true;
    }
  }
  if (k.size() >= 2 && k[0] == 'F') {
    const int n = std::atoi(k.c_str() + 1);
    if (n >= 1 && n <= 10 && std::to_string(n) == k.substr(1)) {
      code = static_cast<std::uint16_t>(KEY_F1 + (n - 1));
      return true;
    }
  }
  return false;
}

// What the plant serves, read from the robot's configuration.
struct Served {
  std::string can_socket;       // [devices.can] interface = "unix:PATH"
  std::string meca_address = "127.0.0.1";
  std::uint16_t meca_port = 10000;
  std::string iio_root, iio_name = "dentibot-plant-adc";
  std::string iio_dev_root;  // [devices.pots] dev_root: the buffered device's folder (buffered = true)
  std::string foot_switch;
  std::uint8_t ati_base = 0x20;
  std::uint8_t drive_node = 1;
  double units_per_rpm = 1.0;
  double rated_torque_nm = 0.05;
  std::string canal_file;
  std::array<std::uint16_t, 9> keys{};  // by hal::OperatorEvent; 0: not bound
};

bool readServed(const std::string& path, Served& s, std::string& why) {
  toml::parse_result parsed = toml::parse_file(path);
  if (!parsed) {
    why = path + ": " + std::string(parsed.error().description());
    return false;
  }
  const toml::table& t = parsed.table();
  const std::string iface = t["devices"]["can"]["interface"].value_or(std::string());
  if (iface.rfind("unix:", 0) != 0) {
    why = path + ": devices.can.interface must be \"unix:PATH\" (the plant's virtual bus), not \"" + iface + "\"";
    return false;
  }
  s.can_socket = iface.substr(5);
  s.meca_address = t["devices"]["meca500"]["address"].value_or(s.meca_address);
  s.meca_port = static_cast<std::uint16_t>(t["devices"]["meca500"]["port"].value_or(std::int64_t{10000}));
  s.iio_root = t["devices"]["pots"]["sysfs_root"].value_or(std::string());
  s.iio_name = t["devices"]["pots"]["iio_device"].value_or(s.iio_name);
  if (t["devices"]["pots"]["buffered"].value_or(false)) s.iio_dev_root = t["devices"]["pots"]["dev_root"].value_or(std::string());
  s.foot_switch = t["devices"]["foot_switch"]["path"].value_or(std::string());
  s.ati_base = static_cast<std::uint8_t>(t["devices"]["ati"]["base_id"].value_or(std::int64_t{0x20}));
  s.drive_node = static_cast<std::uint8_t>(t["devices"]["handpiece"]["node_id"].value_or(std::int64_t{1}));
  s.units_per_rpm = t["devices"]["handpiece"]["velocity_units_per_rpm"].value_or(1.0);
  s.rated_torque_nm = t["devices"]["handpiece"]["rated_torque_mNm"].value_or(50.0) * 1e-3;
  s.canal_file = t["canal"]["file"].value_or(std::string());
  if (s.iio_root.empty() || s.foot_switch.empty()) {
    why = path + ": devices.pots.sysfs_root and devices.foot_switch.path are needed (where the plant serves them)";
    return false;
  }
  for (const hal::OperatorEventKey& b : hal::kOperatorEventKeys) {
    const std::string name = t["devices"]["foot_switch"][b.key].value_or(std::string());
    if (name.empty()) continue;
    std::uint16_t code = 0;
    if (!keyCode(name, code)) {
      why = path + ": devices.foot_switch." + b.key + ": \"" + name + "\" is not a key the plant can press";
      return false;
    }
    s.keys[static_cast<std::size_t>(b.event)] = code;
  }
  return true;
}

// The dentist's eyes: the controller's telemetry on a UDP port.
class TelemetryEyes {
 public:
  bool open(const std::string& address, std::string& why) {
    const std::size_t colon = address.rfind(':');
    sockaddr_in a{};
    a.sin_family = AF_INET;
    if (colon == std::string::npos || inet_pton(AF_INET, address.substr(0, colon).c_str(), &a.sin_addr) != 1) {
      why = "--dentist-telemetry \"" + address + "\": expected a numeric IPv4 ADDRESS:PORT";
      return false;
    }
    a.sin_port = htons(static_cast<std::uint16_t>(std::atoi(address.c_str() + colon + 1)));
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0 || bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      why = "the dentist's telemetry port " + address + ": " + std::strerror(errno);
      return false;
    }
    return true;
  }
  ~TelemetryEyes() {
    if (fd_ >= 0) close(fd_);
  }
  // Reads every waiting record; true when one arrived.
  bool look() {
    bool any = false;
    std::uint8_t buf[1024];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n < 0) return any;
      firmware::telemetry::Record r;
      if (firmware::telemetry::decode(buf, static_cast<std::size_t>(n), r) == firmware::telemetry::DecodeStatus::kOk &&
          (!have_ || r.tick >= latest_.tick || r.tick + 1000 < latest_.tick)) {
        latest_ = r;
        have_ = true;
        any = true;
      }
    }
  }
  bool have() const { return have_; }
  const firmware::telemetry::Record& latest() const { return latest_; }

 private:
  int fd_ = -1;
  bool have_ = false;
  firmware::telemetry::Record latest_;
};

struct Options {
  std::string config_path;
  std::string dentist_telemetry = "127.0.0.1:7610";
  std::string files;
  std::string scenario = "alignment";
  std::uint32_t seed = 1;
  double duration_s = 0.0;
  double speed_mm_s = 2.5;
  bool ideal = false;
  bool quiet = false;
};

int serve(const Options& o, const Served& s, firmware::SimRunConfig& cfg) {
  sim::PlantConfig pc = firmware::plantConfigFor(cfg);
  pc.meca.start_activated_and_homed = false;  // the robot program activates and homes it
  pc.ati.base_id = s.ati_base;
  sim::Plant plant(pc);
  sim::SimulatedClock clock(plant);
  fsm::ProcedureState seen = fsm::ProcedureState::kIdle;  // on the GUI: the latest telemetry record
  // The dentist and the patient's motion start when the controller's loop
  // runs (its first telemetry record), as both start at 0 in-process: the
  // bring-up and the gravity identification before it take tens of seconds.
  std::optional<sim::SimDentist> dentist;
  plant.setPatientMotionStart(1e300);  // at rest until then

  char why[256];
  sim::wire::RobotControlPort port;
  sim::wire::VirtualCanServer can;
  sim::wire::IioTreeWriter iio;
  sim::wire::FootSwitchFifo foot;
  TelemetryEyes eyes;
  std::string err;
  if (!port.listen(s.meca_address.c_str(), s.meca_port, why, sizeof why) || !can.listen(s.can_socket.c_str(), why, sizeof why) ||
      !iio.create(s.iio_root.c_str(), s.iio_name.c_str(), plant.adc().voltsPerCount() * 1e3, why, sizeof why) ||
      (!s.iio_dev_root.empty() && !iio.createBuffer(s.iio_dev_root.c_str(), why, sizeof why)) ||
      !foot.open(s.foot_switch.c_str(), why, sizeof why)) {
    std::fprintf(stderr, "dentibot-plant: %s\n", why);
    return kExitServe;
  }
  if (!eyes.open(o.dentist_telemetry, err)) {
    std::fprintf(stderr, "dentibot-plant: %s\n", err.c_str());
    return kExitServe;
  }
  can.bridge(plant.canHostSide());
  sim::Cia402DriveConfig dc;
  dc.node_id = s.drive_node;
  dc.units_per_rpm = s.units_per_rpm;
  dc.rated_torque_nm = s.rated_torque_nm;
  sim::Cia402DriveEmulator drive(can.addDevice(), dc);
  std::optional<sim::Meca500Emulator> meca;

  std::printf("dentibot-plant: Meca500 control port %s:%u, CAN bus unix:%s (ATI board base 0x%02X, drive node %u),\n"
              "  pots %s, foot switch %s; the dentist watches telemetry at %s\n",
              s.meca_address.c_str(), static_cast<unsigned>(port.port()), s.can_socket.c_str(),
              static_cast<unsigned>(s.ati_base), static_cast<unsigned>(s.drive_node), iio.deviceDir(),
              s.foot_switch.c_str(), o.dentist_telemetry.c_str());
  std::fflush(stdout);
  cli::onStopSignals(onSignal);

  timespec t0{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  const auto wallNs = [&] {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<hal::TimeNs>(t.tv_sec - t0.tv_sec) * 1'000'000'000 + (t.tv_nsec - t0.tv_nsec);
  };
  constexpr hal::TimeNs kStep = 1'000'000;  // 1 ms, the plant's step
  hal::TimeNs next = 0, next_status = 1'000'000'000, next_poll = 0;
  std::uint32_t adc_sequence = 0;
  int status = 0;
  bool started = false, ended_reported = false;
  double loop_start = 0.0, max_apical = 0.0, deepest = 0.0;
  struct Change {
    double t;
    fsm::ProcedureState from, to;
    fsm::Transition transition;
    double depth;
  };
  std::vector<Change> timeline;
  timeline.reserve(256);
  fsm::ProcedureState last_state = seen;
  while (g_stop == 0) {
    next += kStep;
    timespec wake{t0.tv_sec + static_cast<time_t>((t0.tv_nsec + next) / 1'000'000'000),
                  static_cast<long>((t0.tv_nsec + next) % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
    const hal::TimeNs now = wallNs();
    if (now - next > 100 * kStep) next = now;  // far behind (suspended): catch up, do not race
    if (port.poll()) {
      meca.emplace(port.client(), plant.arm(), pc.meca);
      if (!o.quiet) std::printf("  %8.2f s  Meca500: client %u connected\n", plant.time(), port.clientsServed());
    }
    can.poll();  // requests reach the board and the drive before this step
    clock.sleepUntil(now);  // the plant to the wall clock, in its own 1 ms steps
    const double t = plant.time();
    if (meca && port.hasClient()) {
      meca->step(t);
    } else if (meca) {
      meca.reset();  // the client went away: the robot stops
      plant.arm().command(control::JointVector::Zero(), t);
      if (!o.quiet) std::printf("  %8.2f s  Meca500: client gone, arm stopped\n", t);
    }
    drive.step(t);
    plant.setFileSpeedTarget(drive.speedRpm() / s.units_per_rpm * 2.0 * control::kPi / 60.0);
    drive.setLoadTorque(plant.contact().wrench_F.tau.z());
    can.poll();  // the board's and the drive's answers go out
    hal::AdcSample a;
    if (plant.adc().read(a) && a.health.sequence != adc_sequence) {
      adc_sequence = a.health.sequence;
      if (!iio.write(a.counts)) {
        std::fprintf(stderr, "dentibot-plant: writing the pots' IIO files failed: %s\n", std::strerror(errno));
        status = kExitServe;
        break;
      }
    }
    if (eyes.look()) seen = static_cast<fsm::ProcedureState>(eyes.latest().state);
    // The dentist: the hand on the handpiece every step, the foot every 10 ms.
    // Not before the controller is running (its telemetry is what the
    // dentist looks at).
    if (eyes.have()) {
      if (!started) {
        sim::DentistScript script = cfg.dentist;
        script.start_at += t;
        dentist.emplace(plant, clock, seen, script);
        plant.setPatientMotionStart(t);
        loop_start = t;
        if (!o.quiet) std::printf("  %8.2f s  the controller is running: the patient moves, the dentist watches\n", t);
      }
      started = true;
      dentist->guide();
      if (now >= next_poll) {
        next_poll = now + 10 * kStep;
        hal::OperatorInputSample op;
        if (dentist->poll(op) && op.event != hal::OperatorEvent::kNone) {
          const std::uint16_t code = s.keys[static_cast<std::size_t>(op.event)];
          if (!o.quiet) std::printf("  %8.2f s  the dentist presses %s\n", t, hal::toString(op.event));
          if (code == 0 || !foot.press(code)) {
            std::fprintf(stderr, "dentibot-plant: the foot switch has no key for %s (or its FIFO failed)\n",
                         hal::toString(op.event));
          }
        }
      }
    }
    if (started && seen != last_state) {
      if (!o.quiet) std::printf("  %8.2f s  the controller shows %s\n", t, fsm::toString(seen));
      if (timeline.size() < 256) {
        timeline.push_back(Change{t, last_state, seen, static_cast<fsm::Transition>(eyes.latest().transition),
                                  eyes.latest().depth_m});
      }
      last_state = seen;
    }
    if (now >= next_status) {
      next_status += 1'000'000'000;
      if (!o.quiet && !started) {
        std::printf("  %8.2f s  waiting for the controller (%s)\n", t,
                    port.hasClient() ? "the arm is connected" : "no Meca500 client yet");
      }
      std::fflush(stdout);
    }
    // Plant truth, as dentibot sim reports it.
    max_apical = std::fmax(max_apical, -plant.contact().wrench_F.f.z());
    if (cfg.canal != nullptr) {
      const control::Transform T_P_F = plant.trueToothInFile().inverse();
      deepest = std::fmax(deepest, control::insertionDepth(*cfg.canal, T_P_F.apply(control::Vec3(0, 0, plant.config().file.working_length))));
    }
    if (dentist && dentist->endedAt() >= 0 && !ended_reported) {
      ended_reported = true;
      std::printf("  %8.2f s  treatment ended by the dentist\n", t);
      std::fflush(stdout);
    }
    if (o.duration_s > 0 && t >= o.duration_s) break;
  }
  std::printf("state timeline (as the controller's telemetry showed it; s since its loop started):\n");
  for (const Change& c : timeline) {
    std::printf("  %8.2f s  %-16s -> %-16s  (%s, depth %.2f mm)\n", c.t - loop_start, fsm::toString(c.from),
                fsm::toString(c.to), fsm::toString(c.transition), c.depth * 1e3);
  }
  std::printf("plant truth: max apical force %.2f N; deepest tip %.2f mm; file %s\n", max_apical, deepest * 1e3,
              plant.shaping().fractured() ? "FRACTURED" : "intact");
  std::printf("dentibot-plant: stopped at %.2f s; Meca500 clients %u served, %u refused; %llu CAN frames from the "
              "clients; %u foot-switch presses; treatment %s\n",
              plant.time(), port.clientsServed(), port.clientsRefused(),
              static_cast<unsigned long long>(can.framesFromClients()), foot.presses(),
              dentist && dentist->endedAt() >= 0 ? "ended by the dentist" : "not ended");
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dentibot-plant: the simulated plant (arm, patient, pots, ATI board, handpiece drive, canal and file, dentist) as "
      "its own process on the wall clock, serving the robot's interfaces where the robot's configuration names them; "
      "`dentibot run` runs against it unchanged.\n"
      "Exit status: 0; 2 bad option or configuration; 3 an interface could not be served."};
  Options o;
  app.add_option("--config", o.config_path, "the robot's configuration naming the interfaces (config/plant.toml)")
      ->required();
  app.add_option("--dentist-telemetry", o.dentist_telemetry,
                 "where the simulated dentist receives the controller's telemetry (one of its [telemetry] destinations)")
      ->capture_default_str();
  app.add_option("--file", o.files, "the files of the treatment, one round each (S1,S2,F1,F2; default: one round)");
  app.add_option("--scenario", o.scenario, "the patient: alignment (the slanted circle of SPEC 11.3) | static")
      ->check(CLI::IsMember({"alignment", "static"}))
      ->capture_default_str();
  app.add_option("--speed", o.speed_mm_s, "mean patient speed, mm/s")->check(cli::Number(0.01, 50.0))->capture_default_str();
  cli::addSeed(app, o.seed);
  cli::addSensors(app, o.ideal);
  app.add_option("--duration", o.duration_s, "stop after this many seconds (0: at Ctrl-C or SIGTERM)")
      ->check(cli::Number(0, 1e6));
  app.add_flag("-q,--quiet", o.quiet, "no event lines; the summary at the end stays");
  return cli::runProgram(app, argc, argv, [&]() -> int {
    Served s;
    std::string why;
    if (!readServed(o.config_path, s, why)) {
      std::fprintf(stderr, "dentibot-plant: %s\n", why.c_str());
      return kExitUsage;
    }
    firmware::SimRunConfig cfg;
    cfg.procedure = true;
    cfg.seed = o.seed;
    cfg.sensors = o.ideal ? firmware::SensorRealism::kIdeal : firmware::SensorRealism::kRealistic;
    cfg.patient_speed = o.speed_mm_s * 1e-3;
    cfg.scenario = o.scenario == "static" ? firmware::Scenario::kStatic : firmware::Scenario::kAlignmentCircle;
    // The tooth where the controller's nominal geometry has it (the canal
    // entrance at the file's tip) when the configuration gives no
    // [geometry] of its own.
    cfg.insertion_depth = 0.0;
    static control::CanalModel canal;
    if (!s.canal_file.empty()) {
      char err[512];
      if (!firmware::loadCanalFile(s.canal_file.c_str(), canal, err, sizeof err)) {
        std::fprintf(stderr, "dentibot-plant: canal.file: %s\n", err);
        return kExitUsage;
      }
      cfg.canal = &canal;
    }
    if (!o.files.empty()) {
      cfg.dentist.file_count = 0;
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = o.files.find(',', start);
        const std::string name = o.files.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const sim::FileSize* f = sim::findFileSize(name.c_str());
        if (f == nullptr || cfg.dentist.file_count >= 6) {
          std::fprintf(stderr, "dentibot-plant: --file: \"%s\" is not a file size (SX, S1, S2, F1, F2, F3), or more than six\n",
                       name.c_str());
          return kExitUsage;
        }
        cfg.dentist.files[static_cast<std::size_t>(cfg.dentist.file_count++)] = f;
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      cfg.file_size = cfg.dentist.files[0];
      if (cfg.dentist.file_count == 1) cfg.dentist.file_count = 0;
    }
    return serve(o, s, cfg);
  });
}
