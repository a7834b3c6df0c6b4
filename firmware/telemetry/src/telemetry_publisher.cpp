#include "dentibot/firmware/telemetry_publisher.h"

#include <chrono>

#include "dentibot/firmware/background_thread.h"

namespace dentibot::firmware {

bool TelemetryPublisher::open(const std::vector<TelemetryDestination>& destinations, std::string& why) {
  streams_.clear();
  for (const TelemetryDestination& d : destinations) {
    auto s = std::make_unique<Stream>();
    s->to = d;
    if (s->to.every == 0) s->to.every = 1;
    char err[160];
    if (!s->socket.open(d.endpoint, err, sizeof err)) {
      why = std::string("telemetry destination ") + d.endpoint.host + ":" + std::to_string(d.endpoint.port) + ": " + err;
      streams_.clear();
      return false;
    }
    streams_.push_back(std::move(s));
  }
  return true;
}

void TelemetryPublisher::publish(const ControllerRecord& record, std::uint64_t dropped) {
  if (streams_.empty()) return;
  telemetry::Record r = telemetry::fromController(record, constants_);
  r.dropped = static_cast<std::uint32_t>(dropped > 0xFFFFFFFFu ? 0xFFFFFFFFu : dropped);
  std::uint8_t datagram[telemetry::kRecordSize];
  for (const auto& s : streams_) {
    if (record.tick % s->to.every != 0) continue;
    r.every = s->to.every;
    r.sequence = s->sequence++;
    const std::size_t n = telemetry::encode(r, datagram, sizeof datagram);
    (void)s->socket.send(datagram, n);  // counted by the socket; a drop never waits
  }
}

TelemetryStreamCounters TelemetryPublisher::counters(std::size_t stream) const {
  const drivers::UdpSender& u = streams_[stream]->socket;
  return TelemetryStreamCounters{u.sent(), u.dropped(), u.failed(), u.lastErrno()};
}

void TelemetrySender::start(int rt_cpu) {
  stop_ = false;
  thread_ = std::thread([this, rt_cpu] { run(rt_cpu); });
}

void TelemetrySender::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void TelemetrySender::run(int rt_cpu) {
  leaveRealTime(rt_cpu);
  ControllerRecord r;
  for (;;) {
    const bool stopping = stop_.load();
    while (ring_.pop(r)) {
      publisher_.publish(r, ring_.dropped());
      drained_.fetch_add(1, std::memory_order_relaxed);
    }
    if (stopping) return;  // drained once more after the stop was asked
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace dentibot::firmware
