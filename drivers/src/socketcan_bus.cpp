#include "dentibot/drivers/socketcan_bus.h"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace dentibot::drivers {

// The codec's constants are the kernel's.
static_assert(canerr::kTxTimeout == CAN_ERR_TX_TIMEOUT && canerr::kLostArbitration == CAN_ERR_LOSTARB &&
              canerr::kController == CAN_ERR_CRTL && canerr::kProtocol == CAN_ERR_PROT &&
              canerr::kTransceiver == CAN_ERR_TRX && canerr::kNoAck == CAN_ERR_ACK && canerr::kBusOff == CAN_ERR_BUSOFF &&
              canerr::kBusError == CAN_ERR_BUSERROR && canerr::kRestarted == CAN_ERR_RESTARTED);
static_assert(canerr::kRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW && canerr::kTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW &&
              canerr::kRxWarning == CAN_ERR_CRTL_RX_WARNING && canerr::kTxWarning == CAN_ERR_CRTL_TX_WARNING &&
              canerr::kRxPassive == CAN_ERR_CRTL_RX_PASSIVE && canerr::kTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              canerr::kActive == CAN_ERR_CRTL_ACTIVE);
static_assert(hal::CanFrame::kEffFlag == CAN_EFF_FLAG && hal::CanFrame::kRtrFlag == CAN_RTR_FLAG &&
              hal::CanFrame::kErrFlag == CAN_ERR_FLAG);
static_assert(sizeof(can_frame) == 16);

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

namespace {

void setError(char* error, std::size_t capacity, const char* interface, const char* what, int err) {
  if (error == nullptr || capacity == 0) return;
  std::snprintf(error, capacity, "CAN interface %s: %s: %s", interface, what, std::strerror(err));
}

bool setNonBlocking(int fd) {
  const int flags = fcntl(fd, F_GETFL, 0);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

bool startsWith(const char* s, const char* prefix) { return std::strncmp(s, prefix, std::strlen(prefix)) == 0; }

}  // namespace

bool setCanInterface(SocketCanConfig& config, const char* name) {
  const std::size_t n = std::strlen(name);
  if (n == 0 || n >= config.interface.size()) return false;
  std::memcpy(config.interface.data(), name, n + 1);
  return true;
}

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SocketCanBus::adopt(int fd, const SocketCanConfig& config) {
  close();
  cfg_ = config;
  fd_ = fd;
  af_can_ = false;
  reopenable_ = false;
  (void)setNonBlocking(fd_);
}

bool SocketCanBus::open(const SocketCanConfig& config, char* error, std::size_t capacity) {
  close();
  cfg_ = config;
  cfg_.interface.back() = '\0';
  reopenable_ = true;
  return openFd(error, capacity);
}

bool SocketCanBus::openFd(char* error, std::size_t capacity) {
  const char* name = cfg_.interface.data();
  if (startsWith(name, "unix:")) {
    const char* path = name + 5;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (std::strlen(path) == 0 || std::strlen(path) >= sizeof addr.sun_path) {
      setError(error, capacity, name, "socket path empty or too long", EINVAL);
      return false;
    }
    std::memcpy(addr.sun_path, path, std::strlen(path) + 1);
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      setError(error, capacity, name, "socket(AF_UNIX, SOCK_SEQPACKET)", errno);
      return false;
    }
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || !setNonBlocking(fd)) {
      setError(error, capacity, name, "connect", errno);
      ::close(fd);
      return false;
    }
    fd_ = fd;
    af_can_ = false;
    return true;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    setError(error, capacity, name, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", errno);
    return false;
  }
  ifreq ifr{};
  if (std::strlen(name) >= sizeof ifr.ifr_name) {
    setError(error, capacity, name, "interface name too long", ENAMETOOLONG);
    ::close(fd);
    return false;
  }
  std::memcpy(ifr.ifr_name, name, std::strlen(name) + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    setError(error, capacity, name, "no such interface (SIOCGIFINDEX)", errno);
    ::close(fd);
    return false;
  }
  // Kernel filters, error classes, stamps and the drop counter.
  std::array<can_filter, kMaxCanFilters> kf{};
  for (std::size_t i = 0; i < cfg_.filter_count && i < kf.size(); ++i) {
    kf[i].can_id = cfg_.filters[i].id;
    kf[i].can_mask = cfg_.filters[i].mask;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int one = 1;
  if ((cfg_.filter_count > 0 &&
       setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(),
                  static_cast<socklen_t>(sizeof(can_filter) * cfg_.filter_count)) != 0) ||
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0) {
    setError(error, capacity, name, "setsockopt", errno);
    ::close(fd);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || !setNonBlocking(fd)) {
    setError(error, capacity, name, "bind", errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  af_can_ = true;
  bus_state_ = canerr::BusState::kErrorActive;
  return true;
}

bool SocketCanBus::accepts(std::uint32_t id) const {
  if (cfg_.filter_count == 0) return true;
  for (std::size_t i = 0; i < cfg_.filter_count && i < cfg_.filters.size(); ++i) {
    const CanFilter& f = cfg_.filters[i];
    if ((id & f.mask) == (f.id & f.mask)) return true;
  }
  return false;
}

void SocketCanBus::lost(hal::TimeNs now) {
  close();
  next_reopen_ns_ = now + cfg_.reopen_interval_ns;
}

bool SocketCanBus::maybeReopen(hal::TimeNs now) {
  if (fd_ >= 0) return true;
  if (!reopenable_ || now < next_reopen_ns_) return false;
  next_reopen_ns_ = now + cfg_.reopen_interval_ns;
  if (!openFd(nullptr, 0)) return false;
  ++counters_.reopens;
  return true;
}

bool SocketCanBus::waitFor(short events, hal::TimeNs deadline_ns) {
  const hal::TimeNs now = clock_.now();
  if (deadline_ns <= now) return false;
  const hal::TimeNs wait = deadline_ns - now;
  timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
  pollfd p{fd_, events, 0};
  const int rc = ::ppoll(&p, 1, &ts, nullptr);
  return rc > 0;
}

hal::CanIoResult SocketCanBus::send(const hal::CanFrame& frame) {
  const hal::TimeNs now = clock_.now();
  if (!maybeReopen(now)) return hal::CanIoResult::kClosed;
  if (frame.len > 8) {
    ++counters_.tx_failures;
    return hal::CanIoResult::kBusError;
  }
  can_frame cf{};
  cf.can_id = frame.id;
  cf.can_dlc = frame.len;
  std::memcpy(cf.data, frame.data, frame.len);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.tx_frames;
      return hal::CanIoResult::kOk;
    }
    if (n < 0 && (errno == EAGAIN || errno == ENOBUFS) && attempt == 0 &&
        waitFor(POLLOUT, now + cfg_.write_timeout_ns)) {
      continue;
    }
    ++counters_.tx_failures;
    if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) return hal::CanIoResult::kWouldBlock;
    if (n < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO || errno == EPIPE || errno == ECONNRESET ||
                  errno == ENOTCONN)) {
      lost(now);
      return hal::CanIoResult::kClosed;
    }
    return hal::CanIoResult::kBusError;
  }
  return hal::CanIoResult::kBusError;
}

hal::CanIoResult SocketCanBus::receive(hal::CanFrame& frame, hal::TimeNs deadline_ns) {
  if (!maybeReopen(clock_.now())) return hal::CanIoResult::kClosed;
  for (;;) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    const hal::TimeNs now = clock_.now();
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        if (waitFor(POLLIN, deadline_ns)) continue;
        return deadline_ns > 0 ? hal::CanIoResult::kTimeout : hal::CanIoResult::kWouldBlock;
      }
      lost(now);
      return hal::CanIoResult::kClosed;
    }
    if (n == 0) {  // the peer of a socketpair or a Unix socket closed
      lost(now);
      return hal::CanIoResult::kClosed;
    }
    if (n != static_cast<ssize_t>(sizeof cf) || (msg.msg_flags & MSG_TRUNC) != 0 || cf.can_dlc > 8) {
      ++malformed_;  // a truncated or over-long record is no frame
      continue;
    }
    hal::CanFrame f;
    f.id = cf.can_id;
    f.len = cf.can_dlc;
    std::memcpy(f.data, cf.data, f.len);
    f.stamp_ns = now;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        f.device_stamp_ns = static_cast<hal::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.rx_overflows = dropped;  // cumulative in the kernel
      }
    }
    if ((f.id & hal::CanFrame::kErrFlag) != 0) {
      ++counters_.error_frames;
      last_error_ = canerr::decode(f);
      bus_state_ = canerr::nextBusState(bus_state_, last_error_);
      if (!cfg_.deliver_error_frames) continue;
      frame = f;
      return hal::CanIoResult::kOk;
    }
    if (!accepts(f.id)) {
      ++filtered_;
      continue;
    }
    ++counters_.rx_frames;
    frame = f;
    return hal::CanIoResult::kOk;
  }
}

}  // namespace dentibot::drivers
