#include "telemetry_feed.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdarg>
#include <cstdio>

#include "dentibot/control/ptm.h"
#include "dentibot/control/spatial.h"
#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/fsm/safety_supervisor.h"

namespace dentibot::tools::telemetry_feed {

namespace telemetry = firmware::telemetry;

namespace {

constexpr std::uint64_t kRestartBack = 1000;  // further back than this: the sender started again

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return n < 0 ? std::string() : std::string(buf, static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n) : sizeof buf - 1);
}

std::string age(std::int64_t ns) { return ns < 0 ? std::string("never") : format("%.1f ms", static_cast<double>(ns) * 1e-6); }

const char* stateName(std::uint8_t v) { return fsm::toString(static_cast<fsm::ProcedureState>(v)); }
const char* verdictName(std::uint8_t v) { return fsm::toString(static_cast<fsm::SafetyVerdict>(v)); }
const char* reasonName(std::uint8_t v) { return fsm::toString(static_cast<fsm::SafetyReason>(v)); }
const char* transitionName(std::uint8_t v) { return fsm::toString(static_cast<fsm::Transition>(v)); }

}  // namespace

int openReceiveSocket(const char* host, std::uint16_t port, std::string& why) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, std::strcmp(host, "localhost") == 0 ? "127.0.0.1" : host, &a.sin_addr) != 1) {
    why = std::string(host) + ": not a numeric IPv4 address";
    return -1;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return -1;
  }
  if (bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    why = "cannot listen on " + std::string(host) + ":" + std::to_string(port) + ": " + std::strerror(errno);
    close(fd);
    return -1;
  }
  return fd;
}

StreamStats* FeedMonitor::streamFor(std::uint16_t every) {
  for (StreamStats& s : streams_) {
    if (s.every == every) return &s;
  }
  for (StreamStats& s : streams_) {
    if (s.every == 0) {
      s.every = every;
      return &s;
    }
  }
  return nullptr;
}

const StreamStats* FeedMonitor::stream(std::uint16_t every) const {
  for (const StreamStats& s : streams_) {
    if (s.every == every && every != 0) return &s;
  }
  return nullptr;
}

std::size_t FeedMonitor::streamCount() const {
  std::size_t n = 0;
  for (const StreamStats& s : streams_) n += s.every != 0 ? 1 : 0;
  return n;
}

std::uint64_t FeedMonitor::rejectedTotal() const {
  std::uint64_t n = 0;
  for (std::uint64_t r : rejected_) n += r;
  return n;
}

DecodeStatus FeedMonitor::feed(const std::uint8_t* data, std::size_t size, double arrival_s) {
  Record r;
  const DecodeStatus status = telemetry::decode(data, size, r);
  if (status != DecodeStatus::kOk) {
    ++rejected_[static_cast<std::size_t>(status)];
    return status;
  }
  StreamStats* st = streamFor(r.every == 0 ? 1 : r.every);
  if (st == nullptr) {  // more streams than slots: still shown, not followed
    latest_ = r;
    have_ = true;
    latest_arrival_s_ = arrival_s;
    return status;
  }
  const std::uint64_t s = r.sequence;
  bool newest = false;
  if (st->received == 0 && st->duplicated == 0) {
    st->next = s + 1;
    st->seen_below = 1;
    ++st->received;
    newest = true;
  } else if (s >= st->next) {
    const std::uint64_t gap = s - st->next;
    st->lost += gap;
    st->seen_below = gap + 1 >= 64 ? 1 : (st->seen_below << (gap + 1)) | 1;
    st->next = s + 1;
    ++st->received;
    newest = true;
  } else {
    const std::uint64_t back = st->next - 1 - s;
    if (back >= 64) {
      if (back > kRestartBack) {
        ++st->restarts;
        st->next = s + 1;
        st->seen_below = 1;
        newest = true;
      } else {
        ++st->reordered;  // too far back to tell a duplicate: counted as late
        if (st->lost > 0) --st->lost;
      }
      ++st->received;
    } else if ((st->seen_below >> back) & 1u) {
      ++st->duplicated;
    } else {
      st->seen_below |= std::uint64_t{1} << back;
      ++st->reordered;
      if (st->lost > 0) --st->lost;
      ++st->received;
    }
  }
  if (newest) {
    latest_ = r;
    have_ = true;
    latest_arrival_s_ = arrival_s;
  }
  return status;
}

std::string FeedMonitor::view(double now_s) const {
  if (!have_) {
    std::string v = "no record received yet\n";
    if (rejectedTotal() > 0) v += format("%llu datagrams rejected\n", static_cast<unsigned long long>(rejectedTotal()));
    return v;
  }
  const Record& r = latest_;
  std::string v;
  v += format("record %llu of stream 1/%u (tick %llu, t %.2f s), %.2f s ago, version %u.%u\n",
              static_cast<unsigned long long>(r.sequence), static_cast<unsigned>(r.every),
              static_cast<unsigned long long>(r.tick), static_cast<double>(r.t_ns) * 1e-9, now_s - latest_arrival_s_,
              static_cast<unsigned>(r.version_major), static_cast<unsigned>(r.version_minor));
  v += format("state      %-18s verdict %s (%s)%s\n", stateName(r.state), verdictName(r.verdict), reasonName(r.reason),
              r.transition != 0 ? (std::string("  transition ") + transitionName(r.transition)).c_str() : "");
  v += format("depth      %6.2f mm of %.2f mm%s    desired force %.2f N\n", r.depth_m * 1e3, r.canal_length_m * 1e3,
              (r.flags & telemetry::kApexWarning) != 0 ? "  APEX WARNING" : "", r.desired_force_N);
  const double apical = -r.wrench_F[2];
  const double torque = std::fabs(r.wrench_F[5]);
  v += format("force      apical %5.2f N of %.2f N (S2)   axial torque %5.2f of %.2f mN*m (S2)\n", apical,
              r.force_limit_N, torque * 1e3, r.torque_limit_Nm * 1e3);
  const double e_t = std::sqrt(r.error[0] * r.error[0] + r.error[1] * r.error[1] + r.error[2] * r.error[2]);
  const double e_r = std::sqrt(r.error[3] * r.error[3] + r.error[4] * r.error[4] + r.error[5] * r.error[5]);
  v += format("tracking   %.3f mm  %.3f deg   PTM %s (%u iterations)%s\n", e_t * 1e3, control::radToDeg(e_r),
              control::toString(static_cast<control::PtmStatus>(r.ptm_status)), static_cast<unsigned>(r.ptm_iterations),
              (r.flags & telemetry::kPoseValid) != 0 ? "" : ", no pose yet");
  v += format("handpiece  command %.0f rpm   drive %s\n", r.spin_command_rpm,
              (r.flags & telemetry::kHandpieceRead) != 0
                  ? format("%.0f rpm %.2f mN*m", r.handpiece_speed_rpm, r.handpiece_torque_Nm * 1e3).c_str()
                  : "not reporting");
  v += format("data ages  arm %s  pots %s  wrench %s   wake-up %.3f ms  tick %.3f ms\n", age(r.arm_age_ns).c_str(),
              age(r.pots_age_ns).c_str(), age(r.wrench_age_ns).c_str(), static_cast<double>(r.wake_latency_ns) * 1e-6,
              static_cast<double>(r.tick_work_ns) * 1e-6);
  v += summary();
  return v;
}

std::string FeedMonitor::summary() const {
  std::string v;
  for (const StreamStats& s : streams_) {
    if (s.every == 0) continue;
    v += format("stream 1/%u: %llu received, %llu lost, %llu reordered, %llu duplicated%s\n",
                static_cast<unsigned>(s.every), static_cast<unsigned long long>(s.received),
                static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.reordered),
                static_cast<unsigned long long>(s.duplicated),
                s.restarts > 0 ? format(", sender restarted %llu times", static_cast<unsigned long long>(s.restarts)).c_str()
                               : "");
  }
  if (have_) {
    v += format("controller: %u records dropped before sending\n", static_cast<unsigned>(latest_.dropped));
  }
  for (std::size_t i = 1; i < rejected_.size(); ++i) {
    if (rejected_[i] > 0) {
      v += format("rejected: %llu datagrams (%s)\n", static_cast<unsigned long long>(rejected_[i]),
                  telemetry::toString(static_cast<DecodeStatus>(i)));
    }
  }
  return v;
}

std::string FeedMonitor::csvHeader() {
  return "sequence,every,tick,t_s,state,transition,verdict,reason,depth_mm,canal_length_mm,desired_force_N,"
         "f_x_N,f_y_N,f_z_N,tau_x_mNm,tau_y_mNm,tau_z_mNm,"
         "q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,"
         "p_x_mm,p_y_mm,p_z_mm,p_rx_deg,p_ry_deg,p_rz_deg,"
         "e_x_mm,e_y_mm,e_z_mm,e_rx_deg,e_ry_deg,e_rz_deg,"
         "spin_command_rpm,handpiece_rpm,handpiece_torque_mNm,force_limit_N,torque_limit_mNm,"
         "arm_age_ms,pots_age_ms,wrench_age_ms,wake_latency_ms,tick_work_ms,ptm_status,ptm_iterations,"
         "pose_valid,apex_warning,rate_limited,handpiece_read,dropped";
}

std::string FeedMonitor::csvRow(const Record& r) {
  std::string row = format("%llu,%u,%llu,%.6f,%s,%s,%s,%s,%.4f,%.4f,%.4f", static_cast<unsigned long long>(r.sequence),
                           static_cast<unsigned>(r.every), static_cast<unsigned long long>(r.tick),
                           static_cast<double>(r.t_ns) * 1e-9, stateName(r.state), transitionName(r.transition),
                           verdictName(r.verdict), reasonName(r.reason), r.depth_m * 1e3, r.canal_length_m * 1e3,
                           r.desired_force_N);
  for (int i = 0; i < 6; ++i) row += format(",%.5f", i < 3 ? r.wrench_F[static_cast<std::size_t>(i)] : r.wrench_F[static_cast<std::size_t>(i)] * 1e3);
  for (double q : r.q_rad) row += format(",%.6f", control::radToDeg(q));
  for (const auto* v : {&r.T_F_P, &r.error}) {
    for (int i = 0; i < 6; ++i) {
      const double x = (*v)[static_cast<std::size_t>(i)];
      row += format(",%.5f", i < 3 ? x * 1e3 : control::radToDeg(x));
    }
  }
  auto ms = [](std::int64_t ns) { return ns < 0 ? -1.0 : static_cast<double>(ns) * 1e-6; };
  row += format(",%.1f,%.1f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%s,%u,%d,%d,%d,%d,%u", r.spin_command_rpm,
                r.handpiece_speed_rpm, r.handpiece_torque_Nm * 1e3, r.force_limit_N, r.torque_limit_Nm * 1e3,
                ms(r.arm_age_ns), ms(r.pots_age_ns), ms(r.wrench_age_ns), ms(r.wake_latency_ns), ms(r.tick_work_ns),
                control::toString(static_cast<control::PtmStatus>(r.ptm_status)), static_cast<unsigned>(r.ptm_iterations),
                (r.flags & telemetry::kPoseValid) != 0, (r.flags & telemetry::kApexWarning) != 0,
                (r.flags & telemetry::kRateLimited) != 0, (r.flags & telemetry::kHandpieceRead) != 0,
                static_cast<unsigned>(r.dropped));
  return row;
}

}  // namespace dentibot::tools::telemetry_feed
