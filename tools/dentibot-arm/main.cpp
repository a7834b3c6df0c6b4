// dentibot-arm: the bench tool for a Meca500 (or its emulator) over its
// control port: status, activate, home, jog one joint, deactivate. It speaks
// the text protocol with the drivers' codec and TCP transport, one command
// at a time, and prints every reply it waits for.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "dentibot/cli/options.h"
#include "dentibot/drivers/meca500_protocol.h"
#include "dentibot/drivers/tcp_message_channel.h"
#include "dentibot/firmware/monotonic_clock.h"

using namespace dentibot;
namespace meca = dentibot::drivers::meca;

namespace {

constexpr int kExitRobot = 3;  // no connection, no reply, or the robot refused

class Arm {
 public:
  bool connect(const std::string& host, std::uint16_t port, double timeout_s) {
    if (!channel_.connectTo(host.c_str(), port, static_cast<hal::TimeNs>(timeout_s * 1e9))) {
      std::fprintf(stderr, "dentibot-arm: no connection to %s:%u (address, cable, robot powered?)\n", host.c_str(), unsigned(port));
      return false;
    }
    meca::Reply r;
    if (!waitFor({meca::kConnected, meca::kAnotherClient}, 2.0, r)) return false;
    if (r.code == meca::kAnotherClient) {
      std::fprintf(stderr, "dentibot-arm: the robot refused the connection: another client holds the control port\n");
      return false;
    }
    return true;
  }

  bool send(const char* name, const double* args = nullptr, int n = 0) {
    char buf[160];
    const std::size_t len = args == nullptr ? meca::formatCommand(buf, sizeof buf, name)
                                            : meca::formatCommand(buf, sizeof buf, name, args, n);
    if (len == 0 || channel_.send(buf, len) != hal::ChannelResult::kOk) {
      std::fprintf(stderr, "dentibot-arm: cannot send %s\n", name);
      return false;
    }
    return true;
  }

  // Waits for one of the codes (or any error reply), printing every reply.
  bool waitFor(std::initializer_list<std::uint16_t> codes, double timeout_s, meca::Reply& out) {
    const hal::TimeNs deadline = clock_.now() + static_cast<hal::TimeNs>(timeout_s * 1e9);
    for (;;) {
      std::size_t len = 0;
      const hal::ChannelResult rc = channel_.receive(rx_, sizeof rx_, len, deadline);
      if (rc == hal::ChannelResult::kTimeout) {
        std::fprintf(stderr, "dentibot-arm: no reply within %.1f s\n", timeout_s);
        return false;
      }
      if (rc != hal::ChannelResult::kOk) {
        std::fprintf(stderr, "dentibot-arm: the connection closed\n");
        return false;
      }
      meca::Reply r;
      if (!meca::parseReply(rx_, len, r)) continue;
      if (r.code >= 2200 && r.code < 2300) continue;  // monitoring records
      std::printf("  < [%04u][%.*s]\n", unsigned(r.code), static_cast<int>(r.payload_length), r.payload);
      for (std::uint16_t c : codes) {
        if (r.code == c) {
          out = r;
          return true;
        }
      }
      if (meca::isCommandError(r.code) || meca::isStatusError(r.code)) {
        std::fprintf(stderr, "dentibot-arm: the robot refused: [%04u][%.*s]\n", unsigned(r.code),
                     static_cast<int>(r.payload_length), r.payload);
        return false;
      }
    }
  }

  bool status(meca::StatusRobot& s) {
    meca::Reply r;
    return send("GetStatusRobot") && waitFor({meca::kStatusRobot}, 2.0, r) && meca::parseStatusRobot(r, s);
  }

  bool joints(double* q) {
    meca::Reply r;
    int n = 0;
    return send("GetJoints") && waitFor({meca::kJoints}, 2.0, r) && meca::parseNumbers(r.payload, r.payload_length, q, 6, n) &&
           n == 6;
  }

  firmware::MonotonicClock& clock() { return clock_; }

 private:
  firmware::MonotonicClock clock_;
  drivers::TcpMessageChannel channel_;
  char rx_[512];
};

int run(Arm& arm, const std::string& cmd, int joint, double speed, double seconds) {
  meca::Reply r;
  if (cmd == "status") {
    meca::StatusRobot s;
    double q[6];
    if (!arm.status(s) || !arm.joints(q)) return kExitRobot;
    std::printf("activated %s, homed %s, in error %s, paused %s, simulation %s\n", s.activated ? "yes" : "no",
                s.homed ? "yes" : "no", s.error ? "yes" : "no", s.paused ? "yes" : "no", s.simulation ? "yes" : "no");
    std::printf("joints_deg %.3f %.3f %.3f %.3f %.3f %.3f\n", q[0], q[1], q[2], q[3], q[4], q[5]);
    return 0;
  }
  if (cmd == "activate") return arm.send("ActivateRobot") && arm.waitFor({meca::kMotorsActivated}, 10.0, r) ? 0 : kExitRobot;
  if (cmd == "home") return arm.send("Home") && arm.waitFor({meca::kHomingDone}, 30.0, r) ? 0 : kExitRobot;
  if (cmd == "deactivate") return arm.send("DeactivateRobot") && arm.waitFor({meca::kMotorsDeactivated}, 10.0, r) ? 0 : kExitRobot;
  // jog: the robot must be ready; velocity streamed every 10 ms, then zero.
  meca::StatusRobot s;
  double q0[6], q1[6];
  if (!arm.status(s)) return kExitRobot;
  if (!s.activated || !s.homed || s.error) {
    std::fprintf(stderr, "dentibot-arm: jog needs an activated, homed robot without error (activate, home first)\n");
    return kExitRobot;
  }
  if (!arm.joints(q0)) return kExitRobot;
  const double timeout = 0.05;
  if (!arm.send("SetVelTimeout", &timeout, 1)) return kExitRobot;
  double w[6] = {0, 0, 0, 0, 0, 0};
  w[joint - 1] = speed;
  const hal::TimeNs t0 = arm.clock().now();
  hal::TimeNs next = t0;
  while (arm.clock().now() - t0 < static_cast<hal::TimeNs>(seconds * 1e9)) {
    if (!arm.send("MoveJointsVel", w, 6)) return kExitRobot;
    next += 10'000'000;
    (void)arm.clock().sleepUntil(next);
  }
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  if (!arm.send("MoveJointsVel", zero, 6)) return kExitRobot;
  (void)arm.clock().sleepUntil(arm.clock().now() + 200'000'000);  // at rest
  if (!arm.joints(q1)) return kExitRobot;
  std::printf("joint %d moved %.3f deg (commanded %.3f deg/s for %.2f s = %.3f deg)\n", joint, q1[joint - 1] - q0[joint - 1],
              speed, seconds, speed * seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dentibot-arm: a Meca500 on the bench (or its emulator) over the control port", "dentibot-arm"};
  std::string host, cmd;
  int port = 10000;
  int joint = 1;
  double speed = 0, seconds = 0, timeout = 2.0;
  app.add_option("--host", host, "the robot's IPv4 address")->required();
  app.add_option("--port", port, "control port")->check(cli::Integer(1, 65535))->capture_default_str();
  app.add_option("--connect-timeout", timeout, "seconds")->check(cli::Number(0.05, 30))->capture_default_str();
  app.require_subcommand(1);
  app.add_subcommand("status", "activation, homing, error and the joints");
  app.add_subcommand("activate", "ActivateRobot");
  app.add_subcommand("home", "Home");
  app.add_subcommand("deactivate", "DeactivateRobot");
  CLI::App* jog = app.add_subcommand("jog", "move one joint at a speed for a time (velocity streaming, 10 ms)");
  jog->add_option("J", joint, "joint 1-6")->required()->check(cli::Integer(1, 6));
  jog->add_option("DEG_S", speed, "speed, deg/s")->required()->check(cli::Number(-30, 30));
  jog->add_option("SECONDS", seconds, "duration")->required()->check(cli::Number(0.01, 10));
  app.footer("Exit status: 0 done, 2 bad usage, 3 no connection, no reply or refused by the robot.");
  return cli::runProgram(app, argc, argv, [&]() -> int {
    cmd = app.get_subcommands().front()->get_name();
    Arm arm;
    if (!arm.connect(host, static_cast<std::uint16_t>(port), timeout)) return kExitRobot;
    return run(arm, cmd, joint, speed, seconds);
  });
}
