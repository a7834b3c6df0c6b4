// dentibot-gui: the supervision GUI on the separate PC (SPEC 10,
// docs/gui.md). It shows the canal, the arm, the handpiece and the file,
// the procedure state, the verdict, the insertion depth, force and torque
// against S2, the tracking error and the alarms, from the controller's
// telemetry, live or replayed from a black box. It never sends anything.
//   dentibot-gui --listen 127.0.0.1:7600 --canal A1     beside `dentibot sim --real-time --telemetry 127.0.0.1:7600`
//   dentibot-gui --replay run.dbbx                      a black box, with a time slider
//   dentibot-gui --replay run.dbbx --screenshots DIR --at 5,20   PNGs and DIR/shots.csv, then exit
// Exit status: 0; 2 bad option or input; 3 the socket, a file or the display failed.
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <QApplication>
#include <vtkPolyData.h>
#include <QSocketNotifier>
#include <QTimer>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dentibot/cli/options.h"
#include "dentibot/drivers/udp_sender.h"
#include "dentibot/firmware/canal_file.h"
#include "dentibot/firmware/robot/robot_config.h"
#include "dentibot/gui/feed_watch.h"
#include "dentibot/gui/replay_timeline.h"
#include "dentibot/sim/canal_model.h"
#include "line_file_writer.h"
#include "supervision_window.h"
#include "telemetry_feed.h"

namespace {

using namespace dentibot;

constexpr int kExitUsage = 2;
constexpr int kExitDevice = 3;

double monotonicSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Options {
  std::string replay, listen, canal, mesh, config, shots_dir, status_log;
  std::vector<double> at_s;
  double stale_after_ms = gui::FeedWatch::kDefaultStaleAfter_s * 1e3;
  double for_s = 0.0;
  int width = 1500, height = 860;
};

int fail(int status, const std::string& what) {
  std::fprintf(stderr, "dentibot-gui: %s\n", what.c_str());
  return status;
}

// The live geometry: a robot configuration's, else the nominal one; the
// canal from --canal (a pre-clinical model's name or a model file).
bool liveGeometry(const Options& o, gui::SceneGeometry& g, std::string& why) {
  g = gui::nominalSceneGeometry();
  if (!o.config.empty()) {
    auto config = std::make_unique<firmware::robot::RobotConfig>();
    firmware::robot::ConfigProblems problems;
    if (!firmware::robot::loadRobotConfig(o.config.c_str(), *config, problems)) {
      why = "--config " + o.config + ":";
      for (const std::string& m : problems.messages) why += "\n  " + m;
      return false;
    }
    config->controller.canal = config->canal_file.empty() ? nullptr : &config->canal;
    g = gui::sceneGeometryFrom(config->controller, o.config);
  }
  if (!o.canal.empty()) {
    if (const control::CanalModel* named = sim::findCanalModel(o.canal.c_str()); named != nullptr) {
      g.canal = *named;
    } else {
      char err[256];
      if (access(o.canal.c_str(), F_OK) != 0) {
        why = "--canal " + o.canal + ": neither a pre-clinical model (A1-A5, B1-B5) nor a file";
        return false;
      }
      if (!firmware::loadCanalFile(o.canal.c_str(), g.canal, err, sizeof err)) {
        why = "--canal: " + std::string(err);
        return false;
      }
    }
    g.has_canal = true;
  }
  return true;
}

// Screenshots into DIR (PNG) listed in DIR/shots.csv with what each shows:
// the labels, where the canal and the file are drawn, their colours.
class ShotWriter {
 public:
  explicit ShotWriter(const std::string& dir) : dir_(dir), csv_("dentibot-gui", "screenshot list") {}

  // 0, or the exit status.
  int open() {
    if (!csv_.open(dir_ + "/shots.csv")) return errno == EEXIST ? kExitUsage : kExitDevice;
    if (!csv_.write("t_s,tick,png,state_label,verdict_label,depth_label,canal_x0,canal_y0,canal_x1,canal_y1,"
                    "file_x0,file_y0,file_x1,file_y1,canal_rgb,file_rgb,background_rgb,view_x0,view_y0,view_x1,view_y1,"
                    "feed_label")) {
      return kExitDevice;
    }
    return 0;
  }

  int take(gui::SupervisionWindow& w, double t, std::uint64_t tick) {
    gui::ShotFacts f;
    const QImage image = w.capture(f);
    char name[64];
    std::snprintf(name, sizeof name, "shot-%07.2f.png", t);
    const std::string png = dir_ + "/" + name;
    if (access(png.c_str(), F_OK) == 0) return fail(kExitUsage, png + " exists already (a screenshot is never overwritten)");
    if (!image.save(QString::fromStdString(png), "PNG")) return fail(kExitDevice, png + ": could not be written");
    char row[1400];
    std::snprintf(row, sizeof row, "%.3f,%llu,%s,%s,\"%s\",\"%s\",%s,%s,%s,%s,%s,%s,\"%s\"", t,
                  static_cast<unsigned long long>(tick), name, f.state_label.toStdString().c_str(),
                  f.verdict_label.toStdString().c_str(), f.depth_label.toStdString().c_str(), box(f.canal).c_str(),
                  box(f.file).c_str(), rgb(gui::SceneColours::kCanal).c_str(), rgb(gui::SceneColours::kFile).c_str(),
                  rgb(gui::SceneColours::kBackground).c_str(), box(f.canal_view).c_str(),
                  f.feed_label.toStdString().c_str());
    if (!csv_.write(row)) return kExitDevice;
    std::printf("screenshot %s at t %.2f s: state %s, %s; %s\n", png.c_str(), t, f.state_label.toStdString().c_str(),
                f.depth_label.toStdString().c_str(), f.feed_label.toStdString().c_str());
    return 0;
  }

  int close() {
    if (!csv_.close()) return kExitDevice;
    std::printf("screenshot list %s/shots.csv\n", dir_.c_str());
    return 0;
  }

 private:
  static std::string rgb(const std::array<double, 3>& c) {
    char b[16];
    std::snprintf(b, sizeof b, "%02x%02x%02x", static_cast<int>(std::lround(c[0] * 255)),
                  static_cast<int>(std::lround(c[1] * 255)), static_cast<int>(std::lround(c[2] * 255)));
    return b;
  }
  static std::string box(const gui::PixelBox& b) {
    char s[96];
    if (b.valid) {
      std::snprintf(s, sizeof s, "%d,%d,%d,%d", b.x0, b.y0, b.x1, b.y1);
    } else {
      std::snprintf(s, sizeof s, "-1,-1,-1,-1");
    }
    return s;
  }
  std::string dir_;
  tools::LineFileWriter csv_;
};

// Screenshots of a replay at the given times of the run.
int takeReplayShots(gui::SupervisionWindow& w, const gui::ReplayTimeline& timeline, const Options& o) {
  ShotWriter shots(o.shots_dir);
  if (const int rc = shots.open(); rc != 0) return rc;
  for (double t : o.at_s) {
    w.seek(t);
    QApplication::processEvents();
    if (const int rc = shots.take(w, t, timeline.records[timeline.indexAt(t)].tick); rc != 0) return rc;
  }
  return shots.close();
}

int run(const Options& o, int argc, char** argv) {
  if (o.replay.empty() == o.listen.empty()) return fail(kExitUsage, "give one of --replay FILE and --listen ADDR:PORT");
  if (!o.replay.empty() && (!o.canal.empty() || !o.config.empty())) {
    return fail(kExitUsage, "--canal and --config are for --listen; a replay takes its geometry and canal from the black box");
  }
  if (o.shots_dir.empty() != o.at_s.empty()) return fail(kExitUsage, "--screenshots DIR and --at T[,T...] go together");
  if (!o.status_log.empty() && o.listen.empty()) return fail(kExitUsage, "--status-log is for --listen");
  if (!o.listen.empty() && !std::is_sorted(o.at_s.begin(), o.at_s.end())) {
    return fail(kExitUsage, "--at: live screenshots are taken in order; give the times increasing");
  }
  drivers::UdpEndpoint at;
  if (!o.listen.empty()) {
    char err[160];
    if (!drivers::parseUdpEndpoint(o.listen.c_str(), at, err, sizeof err)) return fail(kExitUsage, "--listen: " + std::string(err));
  }
  vtkSmartPointer<vtkPolyData> mesh;
  if (!o.mesh.empty()) {
    std::string why;
    if (access(o.mesh.c_str(), R_OK) != 0) return fail(kExitUsage, "--mesh " + o.mesh + ": " + std::strerror(errno));
    mesh = gui::readCanalMesh(o.mesh, why);
    if (mesh == nullptr) return fail(kExitUsage, "--mesh: " + why);
  }
  // Everything read before the window opens.
  gui::ReplayTimeline timeline;
  gui::SceneGeometry geometry;
  std::string why;
  if (!o.replay.empty()) {
    std::fprintf(stderr, "dentibot-gui: replaying %s ...\n", o.replay.c_str());
    if (!gui::loadReplayTimeline(o.replay, timeline, why, [](std::uint64_t n) {
          if (n % 10000 == 0) std::fprintf(stderr, "  %llu ticks\n", static_cast<unsigned long long>(n));
        })) {
      return fail(kExitUsage, why);
    }
    geometry = timeline.geometry;
    std::fprintf(stderr, "dentibot-gui: %zu ticks, %.2f s%s%s\n", timeline.records.size(), timeline.duration(),
                 timeline.warning.empty() ? "" : "; ", timeline.warning.c_str());
    for (double t : o.at_s) {
      if (t > timeline.duration() + 1e-9) {
        char msg[160];
        std::snprintf(msg, sizeof msg, "--at %.2f: after the run's end (%.2f s)", t, timeline.duration());
        return fail(kExitUsage, msg);
      }
    }
  } else if (!liveGeometry(o, geometry, why)) {
    return fail(kExitUsage, why);
  }
  if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
    return fail(kExitUsage, "no display (DISPLAY is not set): run it on a desktop, or headless under xvfb-run -a");
  }
  if (!o.shots_dir.empty() && access(o.shots_dir.c_str(), W_OK) != 0) {
    return fail(kExitUsage, "--screenshots " + o.shots_dir + ": " + std::strerror(errno));
  }

  QApplication app(argc, argv);
  gui::SupervisionWindow window(geometry, mesh, QString::fromStdString(o.replay.empty() ? o.listen : o.replay));
  window.resize(o.width, o.height);
  window.show();
  if (!o.replay.empty()) {
    window.attachReplay(timeline);
    if (!o.shots_dir.empty()) {
      QApplication::processEvents();
      return takeReplayShots(window, timeline, o);
    }
    return QApplication::exec();
  }

  // Live: the socket, the feed's sequence, and its freshness every 20 ms.
  const int fd = tools::telemetry_feed::openReceiveSocket(at.host, at.port, why);
  if (fd < 0) return fail(kExitDevice, why);
  tools::telemetry_feed::FeedMonitor monitor;
  gui::FeedWatch watch(o.stale_after_ms * 1e-3);
  tools::LineFileWriter log("dentibot-gui", "status log");
  if (!o.status_log.empty()) {
    if (!log.open(o.status_log)) return errno == EEXIST ? kExitUsage : kExitDevice;
    if (!log.write("monotonic_s,event,feed_state,age_s,records")) return kExitDevice;
  }
  auto logLine = [&](double t, const char* event, const char* state, double age, std::uint64_t records) {
    char line[160];
    std::snprintf(line, sizeof line, "%.6f,%s,%s,%.6f,%llu", t, event, state, age, static_cast<unsigned long long>(records));
    return log.write(line);
  };
  int status = 0;
  const double start = monotonicSeconds();
  QSocketNotifier notifier(fd, QSocketNotifier::Read);
  QObject::connect(&notifier, &QSocketNotifier::activated, [&] {
    for (;;) {
      std::uint8_t buf[2048];
      const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
        std::fprintf(stderr, "dentibot-gui: receive on %s: %s\n", o.listen.c_str(), std::strerror(errno));
        status = kExitDevice;
        QApplication::quit();
        return;
      }
      const double now = monotonicSeconds();
      if (monitor.feed(buf, static_cast<std::size_t>(n), now) == tools::telemetry_feed::DecodeStatus::kOk) {
        watch.onRecord(now);
        window.showRecord(monitor.latest(), static_cast<double>(monitor.latest().t_ns) * 1e-9);
      }
    }
  });
  gui::FeedState shown = gui::FeedState::kNoFeed;
  bool log_failed = false;
  // Live screenshots at --at seconds after the start.
  ShotWriter shots(o.shots_dir);
  std::size_t next_shot = 0;
  if (!o.shots_dir.empty()) {
    if (const int rc = shots.open(); rc != 0) {
      close(fd);
      return rc;
    }
  }
  QTimer check;
  QObject::connect(&check, &QTimer::timeout, [&] {
    const double now = monotonicSeconds();
    const gui::FeedState s = watch.state(now);
    std::uint64_t lost = 0;
    for (std::size_t i = 0; i < monitor.streamCount(); ++i) lost += monitor.streamAt(i).lost;
    window.showFeed(s, watch.age(now), watch.staleAfter(), lost);
    if (log.isOpen() && s != shown && !logLine(now, "flagged", gui::toString(s), watch.age(now), watch.records())) {
      log_failed = true;
    }
    shown = s;
    if (next_shot < o.at_s.size() && now - start >= o.at_s[next_shot]) {
      if (const int rc = shots.take(window, o.at_s[next_shot], monitor.haveRecord() ? monitor.latest().tick : 0); rc != 0) {
        status = rc;
        QApplication::quit();
      }
      ++next_shot;
    }
    if (o.for_s > 0.0 && now - start >= o.for_s) QApplication::quit();
  });
  check.start(static_cast<int>(gui::FeedWatch::kCheckPeriod_s * 1e3));
  window.showFeed(gui::FeedState::kNoFeed, -1.0, watch.staleAfter(), 0);
  const int rc = QApplication::exec();
  close(fd);
  if (!o.shots_dir.empty()) {
    if (next_shot < o.at_s.size()) std::fprintf(stderr, "dentibot-gui: the window closed before the screenshot at %.2f s\n", o.at_s[next_shot]);
    if (shots.close() != 0 && status == 0) status = kExitDevice;
  }
  if (log.isOpen()) {
    // The newest record's arrival, for judging how soon STALE was flagged.
    const double now = monotonicSeconds();
    if (watch.records() > 0 && !logLine(now - watch.age(now), "last-record", "-", 0.0, watch.records())) log_failed = true;
    if (!log.close() || log_failed) return kExitDevice;
  }
  std::printf("%s", monitor.summary().c_str());
  return status != 0 ? status : rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dentibot-gui: the supervision GUI (docs/gui.md); it only receives"};
  Options o;
  app.add_option("--replay", o.replay, "a black box (dentibot run/sim --blackbox), replayed with a time slider")
      ->check(CLI::ExistingFile);
  app.add_option("--listen", o.listen, "receive the live telemetry on ADDR:PORT (dentibot sim --telemetry, [telemetry])");
  app.add_option("--canal", o.canal, "live: the canal model, a pre-clinical model's name (A1-A5, B1-B5) or a dentibot-canal model file");
  app.add_option("--config", o.config, "live: the robot's configuration, for the arm's and the file's geometry (default: nominal)");
  app.add_option("--mesh", o.mesh, "the canal's surface to draw: a dentibot-canal mesh (.stl, .vtp, .vtk) in {P}, mm");
  app.add_option("--stale-after-ms", o.stale_after_ms, "live: a feed silent this long is shown as STALE")
      ->check(dentibot::cli::Number(20, 1000));
  app.add_option("--screenshots", o.shots_dir, "write PNG screenshots and shots.csv into DIR (a replay then exits)");
  app.add_option("--at", o.at_s, "the screenshots' times (comma-separated): seconds of the run (replay), since the start (live)")
      ->delimiter(',')
      ->check(dentibot::cli::Number(0, 1e6));
  app.add_option("--status-log", o.status_log, "live: log each change of the feed's state with its monotonic time (CSV)");
  app.add_option("--for", o.for_s, "live: quit after S seconds (0: when the window is closed)")
      ->check(dentibot::cli::Number(0, 1e6));
  app.add_option("--width", o.width, "window width, pixels")->check(dentibot::cli::Integer(640, 8000));
  app.add_option("--height", o.height, "window height, pixels")->check(dentibot::cli::Integer(480, 8000));
  return dentibot::cli::runProgram(app, argc, argv, [&] { return run(o, argc, argv); });
}
