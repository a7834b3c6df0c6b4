// The SocketCAN transport over real file descriptors: a socketpair
// (AF_UNIX, SOCK_SEQPACKET keeps one can_frame per read/write, as CAN_RAW)
// and a Unix SEQPACKET socket (the virtual bus of the wire-level bench).
// The AF_CAN part needs a kernel with CAN; here it must fail cleanly, naming
// the interface (the emulated-kernel suite exercises it for real).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <thread>

#include "dentibot/drivers/can_error_frame.h"
#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/firmware/monotonic_clock.h"

using namespace dentibot;
using drivers::SocketCanBus;
using drivers::SocketCanConfig;

namespace {

struct Pair {
  int fd[2] = {-1, -1};
  Pair() { EXPECT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fd), 0); }
  ~Pair() {
    if (fd[1] >= 0) close(fd[1]);
  }
};

void writeRaw(int fd, std::uint32_t id, std::initializer_list<std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = static_cast<std::uint8_t>(data.size());
  std::size_t i = 0;
  for (std::uint8_t b : data) f.data[i++] = b;
  ASSERT_EQ(write(fd, &f, sizeof f), static_cast<ssize_t>(sizeof f));
}

}  // namespace

TEST(SocketCanBus, ReceivesOneFrameARecordStampedOnTheMonotonicClock) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  const hal::TimeNs before = clock.now();
  writeRaw(p.fd[1], 0x201, {0x00, 0x00, 0x00, 0x64, 0xFF, 0x9C, 0x00, 0x00});
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  EXPECT_EQ(f.id, 0x201U);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[3], 0x64);
  EXPECT_EQ(f.data[5], 0x9C);
  EXPECT_GE(f.stamp_ns, before);
  EXPECT_LE(f.stamp_ns, clock.now());
  EXPECT_EQ(f.device_stamp_ns, 0);  // no kernel stamp on a socketpair
  EXPECT_EQ(bus.counters().rx_frames, 1U);
  EXPECT_EQ(bus.receive(f, 0), hal::CanIoResult::kWouldBlock);
}

TEST(SocketCanBus, SendsTheLinuxCanFrameLayout) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  hal::CanFrame f;
  f.id = 0x123 | hal::CanFrame::kEffFlag;
  f.len = 3;
  f.data[0] = 0xDE;
  f.data[1] = 0xAD;
  f.data[2] = 0x01;
  ASSERT_EQ(bus.send(f), hal::CanIoResult::kOk);
  std::uint8_t raw[32];
  ASSERT_EQ(read(p.fd[1], raw, sizeof raw), 16);
  // struct can_frame: can_id (host order u32), can_dlc, 3 pad bytes, data[8].
  std::uint32_t id = 0;
  std::memcpy(&id, raw, 4);
  EXPECT_EQ(id, 0x80000123U);
  EXPECT_EQ(raw[4], 3);
  EXPECT_EQ(raw[8], 0xDE);
  EXPECT_EQ(raw[9], 0xAD);
  EXPECT_EQ(raw[10], 0x01);
  hal::CanFrame bad;
  bad.len = 9;
  EXPECT_EQ(bus.send(bad), hal::CanIoResult::kBusError);
}

TEST(SocketCanBus, FiltersOtherIdsOut) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanConfig cfg;
  cfg.filters[0] = {0x200, 0x7F0 | hal::CanFrame::kEffFlag};  // 0x200..0x20F, standard ids only
  cfg.filter_count = 1;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], cfg);
  writeRaw(p.fd[1], 0x181, {1});
  writeRaw(p.fd[1], 0x205 | CAN_EFF_FLAG, {2});
  writeRaw(p.fd[1], 0x20F, {3});
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  EXPECT_EQ(f.id, 0x20FU);
  EXPECT_EQ(f.data[0], 3);
  EXPECT_EQ(bus.filteredOut(), 2U);
}

TEST(SocketCanBus, ErrorFramesFollowTheBusStateAndReachOnlyAMonitor) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  writeRaw(p.fd[1], CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_PASSIVE, 0, 0, 0, 0, 0, 0});
  writeRaw(p.fd[1], 0x100, {7});
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  EXPECT_EQ(f.id, 0x100U);  // the error frame was consumed by the transport
  EXPECT_EQ(bus.busState(), drivers::canerr::BusState::kErrorPassive);
  EXPECT_EQ(bus.counters().error_frames, 1U);
  writeRaw(p.fd[1], CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(bus.receive(f, clock.now() + 20'000'000), hal::CanIoResult::kTimeout);
  EXPECT_EQ(bus.busState(), drivers::canerr::BusState::kOff);
  writeRaw(p.fd[1], CAN_ERR_FLAG | CAN_ERR_RESTARTED, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(bus.receive(f, clock.now() + 20'000'000), hal::CanIoResult::kTimeout);
  EXPECT_EQ(bus.busState(), drivers::canerr::BusState::kErrorActive);

  SocketCanConfig monitor;
  monitor.deliver_error_frames = true;
  Pair q;
  SocketCanBus mon(clock);
  mon.adopt(q.fd[0], monitor);
  writeRaw(q.fd[1], CAN_ERR_FLAG | CAN_ERR_LOSTARB | CAN_ERR_CNT, {3, 0, 0, 0, 0, 0, 12, 130});
  ASSERT_EQ(mon.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  const auto info = drivers::canerr::decode(f);
  char text[128];
  EXPECT_STREQ(drivers::canerr::describe(info, text, sizeof text), "lost-arbitration bit 3,tec 12 rec 130");
}

TEST(SocketCanBus, ATruncatedRecordIsNoFrame) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  std::uint8_t shortrec[10] = {0x01, 0x02};
  ASSERT_EQ(write(p.fd[1], shortrec, sizeof shortrec), 10);
  can_frame toolong{};
  toolong.can_id = 0x55;
  toolong.can_dlc = 12;
  ASSERT_EQ(write(p.fd[1], &toolong, sizeof toolong), 16);
  writeRaw(p.fd[1], 0x42, {9});
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  EXPECT_EQ(f.id, 0x42U);
  EXPECT_EQ(bus.malformedRecords(), 2U);
}

TEST(SocketCanBus, ReceiveWaitsUntilItsDeadlineAndNoLonger) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  hal::CanFrame f;
  const hal::TimeNs t0 = clock.now();
  EXPECT_EQ(bus.receive(f, t0 + 20'000'000), hal::CanIoResult::kTimeout);
  EXPECT_GE(clock.now() - t0, 20'000'000);
  std::thread writer([&] {
    usleep(10'000);
    writeRaw(p.fd[1], 0x77, {1});
  });
  EXPECT_EQ(bus.receive(f, clock.now() + 2'000'000'000), hal::CanIoResult::kOk);
  writer.join();
  EXPECT_EQ(f.id, 0x77U);
}

TEST(SocketCanBus, APeerThatClosesIsClosed) {
  firmware::MonotonicClock clock;
  Pair p;
  SocketCanBus bus(clock);
  bus.adopt(p.fd[0], SocketCanConfig{});
  close(p.fd[1]);
  p.fd[1] = -1;
  hal::CanFrame f;
  EXPECT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kClosed);
  EXPECT_FALSE(bus.isOpen());
  EXPECT_EQ(bus.send(f), hal::CanIoResult::kClosed);  // an adopted descriptor is not re-opened
}

TEST(SocketCanBus, AUnixVirtualBusIsOpenedByPathAndReopenedAfterItsServerComesBack) {
  firmware::MonotonicClock clock;
  const std::string path = "/tmp/dentibot-test-vbus-" + std::to_string(getpid());
  unlink(path.c_str());
  const auto listenOn = [&] {
    const int s = socket(AF_UNIX, SOCK_SEQPACKET, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strcpy(a.sun_path, path.c_str());
    EXPECT_EQ(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(listen(s, 2), 0);
    return s;
  };
  int server = listenOn();
  SocketCanConfig cfg;
  ASSERT_TRUE(drivers::setCanInterface(cfg, ("unix:" + path).c_str()));
  cfg.reopen_interval_ns = 10'000'000;
  SocketCanBus bus(clock);
  char err[256] = {};
  ASSERT_TRUE(bus.open(cfg, err, sizeof err)) << err;
  int peer = accept(server, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  writeRaw(peer, 0x80, {});
  hal::CanFrame f;
  ASSERT_EQ(bus.receive(f, clock.now() + 100'000'000), hal::CanIoResult::kOk);
  EXPECT_EQ(f.id, 0x80U);
  EXPECT_EQ(f.len, 0);
  // The bus process goes away and comes back.
  close(peer);
  close(server);
  unlink(path.c_str());
  EXPECT_EQ(bus.receive(f, clock.now() + 50'000'000), hal::CanIoResult::kClosed);
  server = listenOn();
  usleep(20'000);
  hal::CanFrame out;
  out.id = 0x601;
  out.len = 1;
  EXPECT_EQ(bus.send(out), hal::CanIoResult::kOk);
  EXPECT_EQ(bus.counters().reopens, 1U);
  peer = accept(server, nullptr, nullptr);
  can_frame raw{};
  ASSERT_EQ(read(peer, &raw, sizeof raw), 16);
  EXPECT_EQ(raw.can_id, 0x601U);
  close(peer);
  close(server);
  unlink(path.c_str());
}

TEST(SocketCanBus, AnAbsentInterfaceFailsNamingIt) {
  firmware::MonotonicClock clock;
  SocketCanConfig cfg;
  ASSERT_TRUE(drivers::setCanInterface(cfg, "dbnocan7"));
  SocketCanBus bus(clock);
  char err[256] = {};
  EXPECT_FALSE(bus.open(cfg, err, sizeof err));
  // This machine's kernel has no CAN (EAFNOSUPPORT); one with CAN has no
  // such interface (ENODEV). Either way the message names it.
  EXPECT_NE(std::strstr(err, "CAN interface dbnocan7"), nullptr) << err;
  EXPECT_FALSE(bus.isOpen());
}
