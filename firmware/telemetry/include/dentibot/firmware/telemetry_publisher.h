// Sends the controller's published records as telemetry datagrams
// (telemetry_record.h) to the configured destinations, each at its own rate
// (every tick, or every N-th). Runs outside the control loop: in the robot
// a non-real-time thread drains the controller's ring into it
// (TelemetrySender), in the simulator the run loop hands it each record.
// Outbound only: connected send-only UDP sockets, never read.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dentibot/drivers/udp_sender.h"
#include "dentibot/firmware/telemetry_record.h"
#include "dentibot/firmware/telemetry_ring.h"

namespace dentibot::firmware {

struct TelemetryDestination {
  drivers::UdpEndpoint endpoint;
  std::uint16_t every = 1;  // one record every `every` ticks
};

struct TelemetryStreamCounters {
  std::uint64_t sent = 0, dropped = 0, failed = 0;
  int last_errno = 0;
};

class TelemetryPublisher {
 public:
  explicit TelemetryPublisher(const telemetry::RunConstants& constants = {}) : constants_(constants) {}
  void setConstants(const telemetry::RunConstants& constants) { constants_ = constants; }

  // Opens one socket per destination; false naming the first that failed.
  bool open(const std::vector<TelemetryDestination>& destinations, std::string& why);
  bool active() const { return !streams_.empty(); }
  // One record; `dropped`: the records the controller could not queue so far.
  void publish(const ControllerRecord& record, std::uint64_t dropped);

  std::size_t streamCount() const { return streams_.size(); }
  TelemetryStreamCounters counters(std::size_t stream) const;
  const drivers::UdpEndpoint& endpoint(std::size_t stream) const { return streams_[stream]->to.endpoint; }
  std::uint16_t localPort(std::size_t stream) const { return streams_[stream]->socket.localPort(); }

 private:
  struct Stream {
    TelemetryDestination to;
    drivers::UdpSender socket;
    std::uint64_t sequence = 0;
  };
  telemetry::RunConstants constants_;
  std::vector<std::unique_ptr<Stream>> streams_;
};

// The robot's sender: a thread at normal (non-real-time) priority, kept off
// the control loop's CPU, that drains the controller's ring into the
// publisher every few milliseconds. The ring is its only contact with the
// loop, so sending never delays a tick.
class TelemetrySender {
 public:
  using Ring = SpscRing<ControllerRecord, 256>;
  TelemetrySender(Ring& ring, TelemetryPublisher& publisher) : ring_(ring), publisher_(publisher) {}
  ~TelemetrySender() { stop(); }
  // rt_cpu: the control loop's CPU (-1: none pinned).
  void start(int rt_cpu);
  void stop();
  std::uint64_t drained() const { return drained_.load(std::memory_order_relaxed); }

 private:
  void run(int rt_cpu);
  Ring& ring_;
  TelemetryPublisher& publisher_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> drained_{0};
  std::thread thread_;
};

}  // namespace dentibot::firmware
