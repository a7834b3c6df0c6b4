// `dentibot run`, the robot's program, against emulated devices on real
// descriptors: the Meca500 emulator on loopback TCP, the ATI board and the
// CiA 402 drive emulators on a Unix SEQPACKET virtual CAN bus, the pots as a
// sysfs-like IIO tree, the foot switch as a FIFO. The program is the one
// installed on the robot, run unchanged with a configuration naming these.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <net/if.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <set>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/firmware/telemetry_record.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/sim/ati_board.h"
#include "dentibot/sim/cia402_drive_emulator.h"
#include "emulated_robot_server.h"
#include "udp_receiver.h"

using namespace dentibot;
namespace fs = std::filesystem;

namespace {

// A CAN bus shared by the program's sockets and the emulated devices: every
// frame reaches every other participant (as on a wire).
class VirtualCanHub {
 public:
  class Port final : public hal::CanBus {
   public:
    explicit Port(VirtualCanHub& hub) : hub_(hub) {}
    hal::CanIoResult send(const hal::CanFrame& f) override {
      hub_.broadcast(f, -1, this);
      return hal::CanIoResult::kOk;
    }
    hal::CanIoResult receive(hal::CanFrame& f, hal::TimeNs) override {
      if (queue_.empty()) return hal::CanIoResult::kWouldBlock;
      f = queue_.front();
      queue_.pop_front();
      return hal::CanIoResult::kOk;
    }
    hal::CanBusCounters counters() const override { return {}; }
    std::deque<hal::CanFrame> queue_;

   private:
    VirtualCanHub& hub_;
  };

  VirtualCanHub(const std::string& path, bool with_ati) : path_(path), with_ati_(with_ati) {
    listen_fd_ = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    ok_ = bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && listen(listen_fd_, 8) == 0;
    if (ok_) thread_ = std::thread([this] { run(); });
  }
  ~VirtualCanHub() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    for (int fd : clients_) close(fd);
    close(listen_fd_);
    unlink(path_.c_str());
  }
  bool ok() const { return ok_; }

 private:
  void broadcast(const hal::CanFrame& f, int from_fd, const Port* from_port) {
    struct {
      std::uint32_t id;
      std::uint8_t len, pad[3];
      std::uint8_t data[8];
    } raw{};
    raw.id = f.id;
    raw.len = f.len;
    std::memcpy(raw.data, f.data, 8);
    for (int fd : clients_)
      if (fd != from_fd) (void)::send(fd, &raw, sizeof raw, MSG_DONTWAIT | MSG_NOSIGNAL);
    for (Port* p : {&ati_port_, &drive_port_})
      if (p != from_port) p->queue_.push_back(f);
  }
  void run() {
    sim::AtiBoard board(ati_port_, sim::AtiBoardConfig{});
    sim::Cia402DriveEmulator drive(drive_port_, sim::Cia402DriveConfig{});
    const auto t0 = std::chrono::steady_clock::now();
    while (!stop_) {
      const int c = accept(listen_fd_, nullptr, nullptr);
      if (c >= 0) clients_.push_back(c);
      for (int fd : std::vector<int>(clients_)) {
        std::uint8_t buf[16];
        while (recv(fd, buf, sizeof buf, MSG_DONTWAIT) == 16) {
          hal::CanFrame f;
          std::memcpy(&f.id, buf, 4);
          f.len = buf[4];
          std::memcpy(f.data, buf + 8, 8);
          broadcast(f, fd, nullptr);
        }
      }
      if (with_ati_) {
        board.process();
      } else {
        ati_port_.queue_.clear();
      }
      drive.step(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  std::string path_;
  bool with_ati_;
  int listen_fd_ = -1;
  bool ok_ = false;
  std::vector<int> clients_;
  Port ati_port_{*this}, drive_port_{*this};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The ATI board and the drive emulators on a kernel CAN interface (vcan0 in
// the qemu guest of tests/vcan): each on its own AF_CAN socket, filtered to
// the ids it answers, as separate nodes on a wire are.
class KernelCanEmulators {
 public:
  explicit KernelCanEmulators(const char* interface) : board_bus_(clock_), drive_bus_(clock_) {
    drivers::SocketCanConfig b;
    drivers::setCanInterface(b, interface);
    b.filters[0] = {0x200, 0x7F0};  // the board's ids (base 0x20)
    b.filter_count = 1;
    drivers::SocketCanConfig d;
    drivers::setCanInterface(d, interface);
    d.filters[0] = {0x000, 0x7FF};  // NMT
    d.filters[1] = {0x230, 0x7FF};  // RPDO1 (configured id)
    d.filters[2] = {0x601, 0x7FF};  // SDO requests to node 1
    d.filter_count = 3;
    char why[256];
    ok_ = board_bus_.open(b, why, sizeof why) && drive_bus_.open(d, why, sizeof why);
    if (!ok_) std::fprintf(stderr, "kernel CAN emulators: %s\n", why);
    if (ok_) thread_ = std::thread([this] { run(); });
  }
  ~KernelCanEmulators() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  bool ok() const { return ok_; }

 private:
  void run() {
    sim::AtiBoard board(board_bus_, sim::AtiBoardConfig{});
    sim::Cia402DriveEmulator drive(drive_bus_, sim::Cia402DriveConfig{});
    const auto t0 = std::chrono::steady_clock::now();
    while (!stop_) {
      board.process();
      drive.step(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  firmware::MonotonicClock clock_;
  drivers::SocketCanBus board_bus_, drive_bus_;
  bool ok_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct BenchOptions {
  bool with_ati = true;
  std::string kernel_can;  // empty: the Unix-socket virtual bus; else an AF_CAN interface
  bool real_time = false;  // [rt] as on the robot (refuse unless every step succeeds)
  double homing_time = -1.0;        // s; < 0: the arm starts activated and homed
  double bring_up_timeout_s = -1.0;  // < 0: the configuration's default
};

struct Bench {
  fs::path dir;
  int fifo_writer = -1;
  std::unique_ptr<test_support::EmulatedRobotServer> robot;
  std::unique_ptr<VirtualCanHub> hub;
  std::unique_ptr<KernelCanEmulators> kernel_can;

  bool ok() const { return robot->ok() && (hub ? hub->ok() : kernel_can->ok()); }

  explicit Bench(bool with_ati = true) : Bench(BenchOptions{with_ati, "", false}) {}
  explicit Bench(const BenchOptions& o) {
    char tmpl[] = "/tmp/dentibot-robot-XXXXXX";
    dir = mkdtemp(tmpl);
    // The pots: 12-bit ADC, 3.3 V; every string at its nominal length (mid-stroke: 2048 counts).
    const fs::path dev = dir / "iio" / "iio:device0";
    fs::create_directories(dev);
    std::ofstream(dev / "name") << "dentibot-plant-adc\n";
    std::ofstream(dev / "in_voltage_scale") << "0.805860806\n";
    for (int i = 0; i < 6; ++i) std::ofstream(dev / ("in_voltage" + std::to_string(i) + "_raw")) << "2048\n";
    mkfifo((dir / "foot").c_str(), 0600);
    fifo_writer = open((dir / "foot").c_str(), O_RDWR | O_NONBLOCK);  // the switch stays plugged in
    auto cfg = test_support::quickRobot();
    cfg.start_activated_and_homed = o.homing_time < 0.0;
    if (o.homing_time >= 0.0) cfg.homing_time = o.homing_time;
    robot = std::make_unique<test_support::EmulatedRobotServer>(cfg);
    std::string interface;
    if (o.kernel_can.empty()) {
      hub = std::make_unique<VirtualCanHub>((dir / "can.sock").string(), o.with_ati);
      interface = "unix:" + (dir / "can.sock").string();
    } else {
      kernel_can = std::make_unique<KernelCanEmulators>(o.kernel_can.c_str());
      interface = o.kernel_can;
    }
    const char* rt = o.real_time ? "[rt]\nlock_memory = true\npriority = 80\ncpu = 0\ncpu_dma_latency_us = 0\n"
                                   "on_failure = \"refuse\"\n"
                                 : "[rt]\nlock_memory = false\npriority = 0\ncpu_dma_latency_us = -1\n"
                                   "on_failure = \"degraded\"\n";
    std::ofstream(dir / "robot.toml") << (o.bring_up_timeout_s > 0.0  // a root key, before the tables
                                              ? "bring_up_timeout_s = " + std::to_string(o.bring_up_timeout_s) + "\n"
                                              : std::string())
                                      << "[devices.can]\ninterface = \"" << interface << "\"\n"
                                      << "[devices.ati]\nbase_id = 0x20\n"
                                      << "[devices.meca500]\naddress = \"127.0.0.1\"\nport = " << robot->port() << "\n"
                                      << "[devices.pots]\niio_device = \"dentibot-plant-adc\"\nsysfs_root = \""
                                      << (dir / "iio").string() << "\"\n"
                                      << "fixed_length_mm = [45.72, 62.56, 51.71, 50.90, 59.69, 65.13]\n"
                                      << "mm_per_volt = [11.51515, 11.51515, 11.51515, 11.51515, 11.51515, 11.51515]\n"
                                      << "[devices.handpiece]\nnode_id = 1\nrpdo1_cob_id = 0x230\nheartbeat_ms = 200\ntpdo_timeout_ms = 500\n"
                                      << "[devices.foot_switch]\npath = \"" << (dir / "foot").string()
                                      << "\"\nstart = \"KEY_A\"\nstop = \"KEY_S\"\nacknowledge = \"KEY_F1\"\n"
                                      << "[canal]\nfile = \"" << DENTIBOT_SOURCE_DIR << "/config/canals/A1.canal\"\n"
                                      << "[gravity]\nmode = \"given\"\nmass_kg = 0.01\ncentroid_mm = [0, 0, 0]\n"
                                      // The pots here are files that do not follow the arm: any motion of
                                      // the arm (the admittance drifting on the sensor's offset) reads as
                                      // the patient turning with it, and S3 froze about one run in six.
                                      // S3 is tested against the plant, whose strings do follow.
                                      << "[limits]\npatient_speed_check = false\n"
                                      << rt;
  }
  ~Bench() {
    hub.reset();
    kernel_can.reset();
    robot.reset();
    if (fifo_writer >= 0) close(fifo_writer);
    fs::remove_all(dir);
  }
};

struct ProgramRun {
  int status = -1;
  std::string out;
  double seconds = 0;
};

// The program running, its output on a pipe.
struct Spawned {
  pid_t pid = -1;
  int out = -1;
  std::chrono::steady_clock::time_point t0;
};

Spawned spawnDentibot(const std::string& args) {
  int pipefd[2];
  EXPECT_EQ(pipe(pipefd), 0);
  Spawned s;
  s.t0 = std::chrono::steady_clock::now();
  s.pid = fork();
  if (s.pid == 0) {
    dup2(pipefd[1], 1);
    dup2(pipefd[1], 2);
    // Nothing of the test's (its emulators' sockets) is handed down: the
    // program starts with what a shell would give it.
    close_range(3, ~0U, 0);
    // The program itself (no shell between: the signal must reach it).
    std::vector<std::string> words{DENTIBOT};
    std::size_t start = 0;
    while (start < args.size()) {
      const std::size_t sp = args.find(' ', start);
      words.push_back(args.substr(start, sp == std::string::npos ? std::string::npos : sp - start));
      if (sp == std::string::npos) break;
      start = sp + 1;
    }
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    execv(DENTIBOT, argv.data());
    _exit(127);
  }
  close(pipefd[1]);
  s.out = pipefd[0];
  return s;
}

// Reads the output to the end and waits for the program.
ProgramRun finish(Spawned& s) {
  ProgramRun r;
  char buf[4096];
  ssize_t n = 0;
  while ((n = read(s.out, buf, sizeof buf)) > 0) r.out.append(buf, static_cast<std::size_t>(n));
  close(s.out);
  int st = 0;
  waitpid(s.pid, &st, 0);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  return r;
}

// Runs the program; with interrupt_after_s > 0 sends it SIGINT then.
ProgramRun runDentibot(const std::string& args, double interrupt_after_s = 0) {
  Spawned s = spawnDentibot(args);
  if (interrupt_after_s > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(interrupt_after_s));
    kill(s.pid, SIGINT);
  }
  return finish(s);
}

}  // namespace

TEST(RobotRun, BringsUpEveryDeviceAndReleasesThem) {
  Bench b;
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string() + " --bring-up-only");
  EXPECT_EQ(r.status, 0) << r.out;
  for (const char* line : {"CAN bus      ok", "pot ADC      ok", "foot switch  ok", "arm          ok", "F/T sensor   ok",
                           "handpiece    ok", "string pots  ok", "bring-up complete", "file stopped, arm at rest"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
}

TEST(RobotRun, EachDeviceHasTheWholeBringUpBound) {
  // The arm homes for 1.5 s against a bring-up bound of 1 s (homing has its
  // own longer bound): the force sensor, which comes next, still gets its
  // second. With one deadline for all devices it found the time used up
  // and failed at once ("no answer in state reset"), as it did in the qemu
  // guest on a loaded machine.
  BenchOptions o;
  o.homing_time = 1.5;
  o.bring_up_timeout_s = 1.0;
  Bench b(o);
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string() + " --bring-up-only");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("bring-up (each device within 1.0 s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("arm          ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("F/T sensor   ok"), std::string::npos) << r.out;
  EXPECT_GT(r.seconds, 1.5);  // the homing took its time
}

TEST(RobotRun, RunsTheProcedureAndStopsOnSigint) {
  Bench b;
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string(), 3.0);
  EXPECT_NE(r.out.find("running the procedure at 100 Hz"), std::string::npos) << r.out;
  // Every device still up and never refusing a command when the signal came.
  EXPECT_NE(r.out.find("devices at the stop: arm run, handpiece drive run, F/T sensor run; 0 commands refused"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("watchdog not tripped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("file stopped, arm at rest"), std::string::npos) << r.out;
  // This machine is not real-time and the tests share it: a wake-up more
  // than a period late is a timing fault, a feed late by more than two ticks
  // is stale, and either freezes (exit 1), as it must. No device may fail.
  if (r.status == 1) {
    EXPECT_TRUE(r.out.find("verdict at the stop: freeze (timing-fault)") != std::string::npos ||
                r.out.find("verdict at the stop: freeze (stale-") != std::string::npos)
        << r.out;
  } else {
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("ok     none"), std::string::npos) << r.out;
  }
  for (const char* reason : {"arm-error", "wrench-device", "ptm-device", "ptm-solver", "ptm-implausible", "command-refused",
                             "operator-input-lost", "non-finite"}) {
    EXPECT_EQ(r.out.find(reason), std::string::npos) << reason << "\n" << r.out;
  }
}

TEST(RobotRun, RecordsABlackBoxThatReplaysBitForBit) {
  Bench b;
  ASSERT_TRUE(b.ok());
  const fs::path bb = b.dir / "records" / "blackbox";  // created by the run
  std::ofstream(b.dir / "robot.toml", std::ios::app) << "[blackbox]\ndirectory = \"" << bb.string()
                                                     << "\"\nfsync_period_s = 0.5\n";
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string(), 3.0);
  ASSERT_NE(r.out.find("black box: " + bb.string() + "/dentibot-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" lost\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", 0 lost"), std::string::npos) << r.out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(bb)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].extension(), ".dbbx");
  // The core rerun on what the drivers returned, on this machine's clock
  // readings, gives every output again.
  const ProgramRun replay = runDentibot("replay " + files[0].string());
  EXPECT_EQ(replay.status, 0) << replay.out;
  EXPECT_NE(replay.out.find("reproduced bit for bit"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("recorded by dentibot run --config " + (b.dir / "robot.toml").string()), std::string::npos)
      << replay.out;
}

TEST(RobotRun, ABlackBoxThatCannotBeCreatedStopsTheRunSafely) {
  Bench b;
  ASSERT_TRUE(b.ok());
  std::ofstream(b.dir / "robot.toml", std::ios::app) << "[blackbox]\ndirectory = \"/proc/dentibot-blackbox\"\n";
  // (Interrupted after 6 s should it run on: it must not.)
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string(), 6.0);
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("dentibot run: black box: cannot create the directory /proc/dentibot-blackbox"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("devices left safe"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("running the procedure"), std::string::npos) << r.out;
}

// The process's sockets as the kernel lists them: for each socket inode of
// /proc/PID/fd, its table (tcp, tcp6, udp, udp6, unix) and state.
struct ProcessSocket {
  std::string table;
  std::string local, remote;
  unsigned state = 0;      // TCP states: 0x0A listen; UDP: 0x01 connected, 0x07 not
  unsigned long flags = 0;  // unix: 0x10000 accepting connections
};

std::vector<ProcessSocket> socketsOf(pid_t pid) {
  std::set<std::string> inodes;
  const fs::path fd_dir = "/proc/" + std::to_string(pid) + "/fd";
  for (const auto& e : fs::directory_iterator(fd_dir)) {
    std::error_code ec;
    const std::string target = fs::read_symlink(e.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::vector<ProcessSocket> out;
  for (const char* table : {"tcp", "tcp6", "udp", "udp6"}) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/net/" + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string sl, local, remote, st, queues, timer, retr, uid, timeout, inode;
      f >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode;
      if (inodes.count(inode) != 0) out.push_back({table, local, remote, static_cast<unsigned>(std::stoul(st, nullptr, 16)), 0});
    }
  }
  std::ifstream in("/proc/" + std::to_string(pid) + "/net/unix");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string num, refs, proto, flags, type, st, inode;
    f >> num >> refs >> proto >> flags >> type >> st >> inode;
    if (inodes.count(inode) != 0) out.push_back({"unix", "", "", static_cast<unsigned>(std::stoul(st, nullptr, 16)), std::stoul(flags, nullptr, 16)});
  }
  return out;
}

TEST(RobotRun, TelemetryIsOutboundOnlyAndTheProgramListensNowhere) {
  Bench b;
  ASSERT_TRUE(b.ok());
  test_support::LoopbackUdpReceiver rx;
  ASSERT_TRUE(rx.ok());
  const unsigned port = rx.port();
  std::ofstream(b.dir / "robot.toml", std::ios::app) << "[telemetry]\ndestinations = [\"127.0.0.1:" << port << "\"]\n";
  Spawned s = spawnDentibot("run --config " + (b.dir / "robot.toml").string());
  // Wait for the first record: the loop is running, every device is open.
  const bool got = rx.waitReadable(10'000);
  std::vector<ProcessSocket> sockets;
  if (got) sockets = socketsOf(s.pid);
  kill(s.pid, SIGINT);
  const ProgramRun r = finish(s);
  ASSERT_TRUE(got) << r.out;
  const auto datagrams = rx.drain(100);
  ASSERT_FALSE(datagrams.empty());
  firmware::telemetry::Record rec;
  EXPECT_EQ(firmware::telemetry::decode(datagrams[0].data(), datagrams[0].size(), rec),
            firmware::telemetry::DecodeStatus::kOk);
  EXPECT_NE(r.out.find("telemetry to 127.0.0.1:" + std::to_string(port) + ", every 1 tick(s)"), std::string::npos) << r.out;
  int tcp = 0, udp = 0, unix_sockets = 0;
  for (const ProcessSocket& k : sockets) {
    if (k.table.rfind("tcp", 0) == 0) {
      ++tcp;
      EXPECT_NE(k.state, 0x0Au) << "a listening TCP socket at " << k.local;
    } else if (k.table.rfind("udp", 0) == 0) {
      ++udp;
      // Connected to its destination (state 1, a remote port): the kernel
      // hands it datagrams from that peer only, and the program never reads.
      EXPECT_EQ(k.state, 0x01u) << "an unconnected UDP socket at " << k.local;
      EXPECT_EQ(k.remote.substr(k.remote.find(':') + 1), [&] {
        char hex[8];
        std::snprintf(hex, sizeof hex, "%04X", port);
        return std::string(hex);
      }());
    } else {
      ++unix_sockets;
      EXPECT_EQ(k.flags & 0x10000u, 0u) << "a listening Unix socket";
    }
  }
  // The sockets the program has to have were all seen: the Meca500's TCP
  // connection, the telemetry's UDP socket, the virtual CAN bus's.
  EXPECT_EQ(tcp, 1);
  EXPECT_EQ(udp, 1);
  EXPECT_GE(unix_sockets, 1);
}

TEST(RobotRun, AnAbsentForceSensorIsNamedWithinFiveSeconds) {
  Bench b(false);  // the CAN bus is there, the ATI board is not
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string());
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("bring-up failed: ATI NETCANOEM (base id 0x20)"), std::string::npos) << r.out;
  // The driver re-initialises the silent board over and over: the step it is
  // in at the deadline is the first (set-calibration) or the reset before it.
  EXPECT_NE(r.out.find("no answer in state "), std::string::npos) << r.out;
  EXPECT_LT(r.seconds, 6.0);
  EXPECT_NE(r.out.find("arm at rest"), std::string::npos) << r.out;  // the arm was up: left at rest
}

// On a kernel with CAN (the qemu guest of tests/vcan): the program's ATI and
// CiA 402 drivers talk to the emulators across vcan0 through AF_CAN sockets.
TEST(RobotRunOnKernelCan, BringsUpTheBoardAndTheDriveAcrossVcan) {
  if (if_nametoindex("vcan0") == 0) GTEST_SKIP() << "no vcan0 on this kernel (tests/vcan runs this in a qemu guest)";
  Bench b(BenchOptions{true, "vcan0", false});
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string() + " --bring-up-only");
  EXPECT_EQ(r.status, 0) << r.out;
  for (const char* line : {"CAN bus      ok", "F/T sensor   ok", "handpiece    ok", "bring-up complete"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
}

// On a PREEMPT_RT kernel, as root: the RT set-up of `dentibot run` succeeds
// with the robot's policy (refuse unless every step works).
TEST(RobotRunOnPreemptRt, TheRealTimeSetUpSucceeds) {
  std::ifstream rt_flag("/sys/kernel/realtime");
  int realtime = 0;
  if (!(rt_flag >> realtime) || realtime != 1) GTEST_SKIP() << "not a PREEMPT_RT kernel (tests/vcan boots one in qemu)";
  if (geteuid() != 0) GTEST_SKIP() << "needs root for SCHED_FIFO and mlockall";
  const bool vcan = if_nametoindex("vcan0") != 0;
  Bench b(BenchOptions{true, vcan ? "vcan0" : "", true});
  ASSERT_TRUE(b.ok());
  const ProgramRun r = runDentibot("run --config " + (b.dir / "robot.toml").string() + " --bring-up-only");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("(PREEMPT_RT)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("memory locked, stack pre-faulted, SCHED_FIFO set, affinity set, cpu_dma_latency held"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("bring-up complete"), std::string::npos) << r.out;
}
