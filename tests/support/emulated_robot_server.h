// The robot's side of the Meca500's control port for tests over real TCP:
// the emulator (sim/) on a simulated arm, served by a thread in real time on
// the loopback interface; one client.
#pragma once

#include <atomic>
#include <thread>

#include "dentibot/drivers/tcp_message_channel.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/sim/arm_plant.h"
#include "dentibot/sim/meca500_emulator.h"

namespace dentibot::test_support {

// Activation and homing shortened so that tests need not wait seconds.
inline sim::Meca500EmulatorConfig quickRobot() {
  sim::Meca500EmulatorConfig ec;
  ec.activation_time = 0.05;
  ec.homing_time = 0.1;
  return ec;
}

// The robot's side: accepts one client, then steps the arm and the
// emulator every millisecond of real time until told to hang up.
class EmulatedRobotServer {
 public:
  explicit EmulatedRobotServer(const sim::Meca500EmulatorConfig& config = quickRobot()) : config_(config) {
    ok_ = listener_.listenOn("127.0.0.1", 0);
    if (ok_) thread_ = std::thread([this] { serve(); });
  }
  ~EmulatedRobotServer() {
    stop_ = true;
    hang_up = true;
    if (thread_.joinable()) thread_.join();
  }
  bool ok() const { return ok_; }
  std::uint16_t port() const { return listener_.port(); }
  // Drops the current client; the server then waits for the next one (a
  // robot whose network came back).
  std::atomic<bool> hang_up{false};
  std::atomic<bool> inject_error{false};
  std::atomic<bool> served{false};
  std::atomic<int> clients{0};
  // The next client finds the robot deactivated (it was power-cycled).
  std::atomic<bool> next_deactivated{false};
  std::atomic<int> activations{0};  // ActivateRobot commands received, all clients

 private:
  void serve() {
    sim::ArmPlant arm(sim::ArmPlantConfig{}, control::JointVector::Zero());
    firmware::MonotonicClock clock;
    const hal::TimeNs t0 = clock.now();
    double t_prev = 0.0;
    while (!stop_) {
      const int fd = listener_.accept(100'000'000);
      if (fd < 0) continue;
      hang_up = false;
      drivers::TcpMessageChannel channel(fd);
      sim::Meca500EmulatorConfig cfg = config_;
      if (next_deactivated.exchange(false)) cfg.start_activated_and_homed = false;
      sim::Meca500Emulator robot(channel, arm, cfg);
      ++clients;
      served = true;
      hal::TimeNs wake = clock.now();
      while (!hang_up && channel.connected()) {
        wake += 1'000'000;
        clock.sleepUntil(wake);
        const double t = static_cast<double>(clock.now() - t0) * 1e-9;
        arm.step(t_prev, t - t_prev);
        t_prev = t;
        if (inject_error.exchange(false)) robot.injectError(t);
        robot.step(t);
        if (robot.lastCommandIs("ActivateRobot") && !counted_) {
          ++activations;
          counted_ = true;
        } else if (!robot.lastCommandIs("ActivateRobot")) {
          counted_ = false;
        }
      }
      channel.close();
    }
  }
  drivers::TcpListener listener_;
  std::thread thread_;
  bool ok_ = false;
  bool counted_ = false;
  std::atomic<bool> stop_{false};
  sim::Meca500EmulatorConfig config_;
};

}  // namespace dentibot::test_support
