// dentibot-canmon live on the wire-level bench's virtual bus (unix:PATH, one
// struct can_frame per SEQPACKET record, as SocketCAN delivers them): the
// program decodes what arrives, writes the candump -L log and sends nothing.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct RawFrame {
  std::uint32_t id;
  std::uint8_t len, pad[3];
  std::uint8_t data[8];
};

std::string readAll(int fd, int timeout_ms) {
  std::string out;
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) break;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace

TEST(CanmonLive, DecodesTheVirtualBusAndWritesALogThatReadsBackTheSame) {
  char dir_tmpl[] = "/tmp/dentibot-canmon-XXXXXX";
  const std::string dir = mkdtemp(dir_tmpl);
  const std::string bus_path = dir + "/bus", log_path = dir + "/live.log";
  const int listener = socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", bus_path.c_str());
  ASSERT_EQ(bind(listener, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(listener, 1), 0);

  int out_pipe[2];
  ASSERT_EQ(pipe(out_pipe), 0);
  const std::string iface = "unix:" + bus_path;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(out_pipe[1], STDERR_FILENO);
    close(out_pipe[0]);
    execl(DENTIBOT_CANMON, DENTIBOT_CANMON, iface.c_str(), "--lines", "--count", "4", "-w", log_path.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out_pipe[1]);
  pollfd lp{listener, POLLIN, 0};
  ASSERT_EQ(poll(&lp, 1, 10'000), 1) << "the monitor never connected";
  const int peer = accept(listener, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  // An ATI gauge request and its two responses, then a TPDO1 of node 1.
  const RawFrame frames[] = {
      {0x200, 0, {}, {}},
      {0x200, 8, {}, {0x00, 0x00, 0x00, 0x64, 0xFF, 0x9C, 0x00, 0x00}},
      {0x201, 6, {}, {0x00, 0x01, 0xFF, 0xFE, 0x7D, 0x00}},
      {0x181, 8, {}, {0x27, 0x00, 0xE8, 0x03, 0x00, 0x00, 0xF4, 0x01}},
  };
  for (const RawFrame& f : frames) {
    ASSERT_EQ(send(peer, &f, sizeof f, MSG_NOSIGNAL), static_cast<ssize_t>(sizeof f));
    usleep(2000);
  }
  const std::string out = readAll(out_pipe[0], 10'000);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_NE(out.find("200#  ATI read gauges (request)"), std::string::npos) << out;
  EXPECT_NE(out.find("201#0001FFFE7D00  ATI sample: status ok  sg [100 1 -100 -2 0 32000]"), std::string::npos) << out;
  EXPECT_NE(out.find("TPDO1 statusword 0x0027 (operation-enabled), 1000.0 rpm"), std::string::npos) << out;
  EXPECT_NE(out.find("frames 4 in"), std::string::npos) << out;

  // It listens only: nothing came back on the bus.
  RawFrame back{};
  EXPECT_LE(recv(peer, &back, sizeof back, MSG_DONTWAIT), 0);

  // The log reads back to the same decoding.
  std::ifstream log(log_path);
  std::stringstream ss;
  ss << log.rdbuf();
  const std::string text = ss.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
  EXPECT_NE(text.find(" vcan0 200#00000064FF9C0000\n"), std::string::npos) << text;
  EXPECT_NE(text.find(" vcan0 181#2700E8030000F401\n"), std::string::npos) << text;

  close(peer);
  close(listener);
  close(out_pipe[0]);
  std::remove(log_path.c_str());
  std::remove(bus_path.c_str());
  rmdir(dir.c_str());
}
