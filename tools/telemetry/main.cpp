// dentibot-telemetry: receives the controller's telemetry records (UDP,
// docs/telemetry.md) from `dentibot run` or `dentibot sim --telemetry`,
// shows a compact refreshing view (state, verdict, depth, force and torque
// against the S2 limits, tracking error, data ages), follows each stream's
// sequence (lost, reordered, duplicated records) and writes CSV.
//   dentibot-telemetry                         listen on 0.0.0.0:7600, the view
//   dentibot-telemetry --listen 127.0.0.1:7601 --csv run.csv --duration 60
// Exit status: 0; 1 nothing was received; 2 bad option; 3 the socket or the
// CSV file failed.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "dentibot/cli/options.h"
#include "dentibot/drivers/udp_sender.h"
#include "line_file_writer.h"
#include "dentibot/cli/stop_signals.h"
#include "telemetry_feed.h"

namespace {

using namespace dentibot;

constexpr int kExitNothing = 1;
constexpr int kExitUsage = 2;
constexpr int kExitDevice = 3;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

double monotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Options {
  std::string listen = "0.0.0.0:7600";
  std::string csv_path;
  double duration_s = 0.0;
  std::uint64_t count = 0;
  bool quiet = false;
  double refresh_ms = 250.0;
};

int receive(const Options& o, const drivers::UdpEndpoint& at) {
  std::string why;
  const int fd = tools::telemetry_feed::openReceiveSocket(at.host, at.port, why);
  if (fd < 0) {
    std::fprintf(stderr, "dentibot-telemetry: %s\n", why.c_str());
    return kExitDevice;
  }
  tools::LineFileWriter csv("dentibot-telemetry", "CSV");
  if (!o.csv_path.empty()) {
    if (!csv.open(o.csv_path)) {
      close(fd);
      return errno == EEXIST ? kExitUsage : kExitDevice;
    }
    if (!csv.write(tools::telemetry_feed::FeedMonitor::csvHeader())) {
      close(fd);
      return kExitDevice;
    }
  }
  cli::onStopSignals(onSignal);

  const bool screen = !o.quiet && isatty(STDOUT_FILENO) == 1;
  if (!screen) std::fprintf(stderr, "dentibot-telemetry: listening on %s (Ctrl-C for the summary)\n", o.listen.c_str());
  tools::telemetry_feed::FeedMonitor monitor;
  const double start = monotonicSeconds();
  double next_refresh = start + o.refresh_ms * 1e-3;
  std::uint64_t records = 0;
  int status = 0;
  while (g_stop == 0) {
    const double now = monotonicSeconds();
    if (o.duration_s > 0 && now - start >= o.duration_s) break;
    double wait = next_refresh - now;
    if (o.duration_s > 0 && start + o.duration_s - now < wait) wait = start + o.duration_s - now;
    pollfd p{fd, POLLIN, 0};
    const int pr = poll(&p, 1, wait > 0 ? static_cast<int>(wait * 1e3) + 1 : 0);
    if (pr < 0 && errno != EINTR) {
      std::fprintf(stderr, "dentibot-telemetry: poll: %s\n", std::strerror(errno));
      status = kExitDevice;
      break;
    }
    if (pr > 0) {
      std::uint8_t buf[2048];
      const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n < 0 && errno != EAGAIN && errno != EINTR) {
        std::fprintf(stderr, "dentibot-telemetry: receive: %s\n", std::strerror(errno));
        status = kExitDevice;
        break;
      }
      if (n >= 0) {
        const auto rc = monitor.feed(buf, static_cast<std::size_t>(n), monotonicSeconds());
        if (rc == tools::telemetry_feed::DecodeStatus::kOk) {
          ++records;
          if (!csv.write(tools::telemetry_feed::FeedMonitor::csvRow(monitor.latest()))) {
            status = kExitDevice;
            break;
          }
          if (o.count != 0 && records >= o.count) break;
        }
      }
    }
    if (monotonicSeconds() >= next_refresh) {
      next_refresh += o.refresh_ms * 1e-3;
      if (screen) {
        std::printf("\033[H\033[2Jdentibot-telemetry  %s\n%s", o.listen.c_str(), monitor.view(monotonicSeconds()).c_str());
        std::fflush(stdout);
      }
    }
  }
  close(fd);
  if (!csv.close() && status == 0) status = kExitDevice;
  std::printf("%s%s", monitor.haveRecord() ? "" : "no record received\n", monitor.summary().c_str());
  if (status == 0 && !monitor.haveRecord()) status = kExitNothing;
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dentibot-telemetry: the controller's telemetry feed (UDP records of docs/telemetry.md from dentibot run or "
      "dentibot sim --telemetry): a compact refreshing view, lost/reordered/duplicated records per stream, CSV.\n"
      "Exit status: 0; 1 no record received; 2 bad option or an existing CSV; 3 socket or CSV write failure."};
  Options o;
  app.add_option("--listen", o.listen, "receive at ADDR:PORT (numeric IPv4 or localhost)")->capture_default_str();
  app.add_option("--csv", o.csv_path, "write every record received to this CSV (never over an existing file)");
  app.add_option("--duration", o.duration_s, "stop after this many seconds (0: until Ctrl-C)")->check(cli::Number(0, 1e7));
  app.add_option("--count", o.count, "stop after this many records (0: no limit)")->check(cli::Integer(0, 1'000'000'000'000LL));
  app.add_flag("-q,--quiet", o.quiet, "no refreshing view; the summary at the end stays");
  app.add_option("--refresh-ms", o.refresh_ms, "the view's refresh period")->check(cli::Number(50, 60'000))->capture_default_str();
  return cli::runProgram(app, argc, argv, [&]() -> int {
    drivers::UdpEndpoint at;
    char why[160];
    if (!drivers::parseUdpEndpoint(o.listen.c_str(), at, why, sizeof why)) {
      std::fprintf(stderr, "dentibot-telemetry: --listen: %s\n", why);
      return kExitUsage;
    }
    return receive(o, at);
  });
}
