// hal::CanBus on Linux. One transport, three kinds of file descriptor, all
// carrying one struct can_frame (16 bytes) per read/write:
//   "can0", "vcan0"  an AF_CAN raw socket bound to the named interface, with
//                    the receive filters set in the kernel (CAN_RAW_FILTER),
//                    error frames subscribed (CAN_RAW_ERR_FILTER), the
//                    kernel's receive stamp (SO_TIMESTAMPNS) and its drop
//                    counter (SO_RXQ_OVFL);
//   "unix:PATH"      a Unix SOCK_SEQPACKET socket connected to PATH: the
//                    virtual bus of the wire-level bench;
//   adopt(fd)        any such descriptor (tests use a socketpair).
// Every received frame is stamped on the executive's clock when the
// transport reads it (CanFrame::stamp_ns); the kernel's wall-clock stamp is
// kept beside it (device_stamp_ns) for diagnosis only. Filters are applied
// in user space too, so every kind of descriptor filters alike. Error
// frames update the bus state and counters and are handed to the caller
// only when deliver_error_frames is set (the bench monitor). Non-blocking
// I/O with ppoll() deadlines. When the interface goes down or away the bus
// reports kClosed and re-opens it at most every reopen_interval_ns.
// No heap after open(); no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/drivers/can_error_frame.h"
#include "dentibot/hal/can_bus.h"
#include "dentibot/hal/clock.h"

namespace dentibot::drivers {

// Matches when (frame id & mask) == (id & mask), as struct can_filter; id
// and mask include the EFF/RTR flag bits.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};
constexpr std::size_t kMaxCanFilters = 8;

struct SocketCanConfig {
  std::array<char, 108> interface{};  // "can0", "vcan0" or "unix:/path"
  std::array<CanFilter, kMaxCanFilters> filters{};
  std::size_t filter_count = 0;       // 0: every frame
  bool deliver_error_frames = false;
  hal::TimeNs write_timeout_ns = 1'000'000;
  hal::TimeNs reopen_interval_ns = 100'000'000;
};
// Copies name into config.interface; false when it does not fit.
bool setCanInterface(SocketCanConfig& config, const char* name);

class SocketCanBus final : public hal::CanBus {
 public:
  explicit SocketCanBus(const hal::Clock& clock) : clock_(clock) {}
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // Opens the configured interface. On failure error names the interface
  // and the reason (errno text), and the bus stays closed.
  bool open(const SocketCanConfig& config, char* error, std::size_t capacity);
  // Takes ownership of a descriptor carrying can_frame records.
  void adopt(int fd, const SocketCanConfig& config);
  void close();
  bool isOpen() const { return fd_ >= 0; }

  hal::CanIoResult send(const hal::CanFrame& frame) override;
  hal::CanIoResult receive(hal::CanFrame& frame, hal::TimeNs deadline_ns) override;
  hal::CanBusCounters counters() const override { return counters_; }

  canerr::BusState busState() const { return bus_state_; }
  const canerr::ErrorFrameInfo& lastError() const { return last_error_; }
  std::uint32_t malformedRecords() const { return malformed_; }
  std::uint32_t filteredOut() const { return filtered_; }

 private:
  bool openFd(char* error, std::size_t capacity);
  bool accepts(std::uint32_t id) const;
  void lost(hal::TimeNs now);
  bool maybeReopen(hal::TimeNs now);
  bool waitFor(short events, hal::TimeNs deadline_ns);

  const hal::Clock& clock_;
  SocketCanConfig cfg_;
  int fd_ = -1;
  bool af_can_ = false;
  bool reopenable_ = false;
  hal::TimeNs next_reopen_ns_ = 0;
  hal::CanBusCounters counters_;
  canerr::BusState bus_state_ = canerr::BusState::kErrorActive;
  canerr::ErrorFrameInfo last_error_;
  std::uint32_t malformed_ = 0;
  std::uint32_t filtered_ = 0;
};

}  // namespace dentibot::drivers
