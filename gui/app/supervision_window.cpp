#include "supervision_window.h"

#include <QHBoxLayout>
#include <QSplitter>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "dentibot/gui/supervision_status.h"

namespace dentibot::gui {

namespace {

constexpr double kChartSpan_s = 10.0;
constexpr int kSliderSteps_per_s = 100;

QString colourOf(Alarm::Level level) {
  switch (level) {
    case Alarm::Level::kCritical: return "#ff5a50";
    case Alarm::Level::kWarning: return "#f0a830";
    case Alarm::Level::kNotice: return "#a0a0a8";
  }
  return "#ffffff";
}

QLabel* makeLabel(QWidget* parent, int point_size_delta = 0, bool bold = false) {
  auto* l = new QLabel(parent);
  QFont f = l->font();
  f.setPointSize(f.pointSize() + point_size_delta);
  f.setBold(bold);
  l->setFont(f);
  l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return l;
}

}  // namespace

SupervisionWindow::SupervisionWindow(const SceneGeometry& geometry, vtkSmartPointer<vtkPolyData> canal_mesh_mm,
                                     const QString& feed_name)
    : geometry_(geometry), feed_name_(feed_name) {
  renderer_.setGeometry(geometry, canal_mesh_mm);
  renderer_.resetCameras();
  setWindowTitle("DentiBot supervision - " + feed_name);
  auto* split = new QSplitter(this);
  view_ = new SceneView(renderer_, split);
  auto* panel = new QWidget(split);
  panel->setMinimumWidth(380);
  panel->setStyleSheet("QWidget { background: #1c1c20; color: #e0e0e0; }");
  auto* col = new QVBoxLayout(panel);
  feed_ = makeLabel(panel, 1, true);
  feed_->setWordWrap(true);
  feed_->setMargin(6);
  state_ = makeLabel(panel, 8, true);
  verdict_ = makeLabel(panel, 2, true);
  depth_ = new QProgressBar(panel);
  depth_->setTextVisible(false);
  depth_text_ = makeLabel(panel, 1);
  error_ = makeLabel(panel);
  error_->setWordWrap(true);
  handpiece_ = makeLabel(panel);
  handpiece_->setWordWrap(true);
  force_ = new StripChart("apical force", "N", kChartSpan_s, panel);
  torque_ = new StripChart("axial torque", "mN*m", kChartSpan_s, panel);
  alarms_ = new QListWidget(panel);
  alarms_->setMinimumHeight(110);
  source_ = makeLabel(panel, -1);
  source_->setWordWrap(true);
  source_->setText("geometry: " + QString::fromStdString(geometry.source) +
                   (geometry.has_canal ? QString(" - canal %1, %2 mm").arg(geometry.canal.name).arg(geometry.canal.length_mm, 0, 'f', 2)
                                       : QString(" - no canal model (--canal)")));
  col->addWidget(feed_);
  col->addWidget(state_);
  col->addWidget(verdict_);
  col->addWidget(depth_text_);
  col->addWidget(depth_);
  col->addWidget(error_);
  col->addWidget(handpiece_);
  col->addWidget(force_, 1);
  col->addWidget(torque_, 1);
  col->addWidget(new QLabel("alarms", panel));
  col->addWidget(alarms_, 1);
  col->addWidget(source_);
  split->addWidget(view_);
  split->addWidget(panel);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 1);

  auto* central = new QWidget(this);
  auto* rows = new QVBoxLayout(central);
  rows->setContentsMargins(0, 0, 0, 0);
  rows->addWidget(split, 1);
  auto* bar = new QWidget(central);
  auto* bar_row = new QHBoxLayout(bar);
  play_ = new QPushButton("play", bar);
  slider_ = new QSlider(Qt::Horizontal, bar);
  time_ = new QLabel(bar);
  bar_row->addWidget(play_);
  bar_row->addWidget(slider_, 1);
  bar_row->addWidget(time_);
  bar->setVisible(false);
  rows->addWidget(bar);
  setCentralWidget(central);

  state_->setText("-");
  verdict_->setText("-");
  depth_text_->setText("depth -");
  feed_->setText("NO FEED - " + feed_name);
  feed_->setStyleSheet("background: #505058; color: white;");

  // The 3-D views at most 30 times a second, when something changed.
  connect(&render_timer_, &QTimer::timeout, this, [this] { view_->renderIfDirty(); });
  render_timer_.start(33);
}

void SupervisionWindow::showRecord(const Record& r, double t_s) {
  const ScenePose pose = scenePose(geometry_, r);
  renderer_.show(pose);
  view_->markDirty();
  const SupervisionStatus s = supervisionStatus(r);
  state_->setText(QString::fromStdString(s.state));
  const bool frozen = s.verdict == "freeze";
  verdict_->setText(QString("verdict %1%2").arg(QString::fromStdString(s.verdict),
                                                s.reason == "none" ? QString() : " (" + QString::fromStdString(s.reason) + ")"));
  verdict_->setStyleSheet(frozen ? "color: #ff5a50;" : s.verdict == "hrc" ? "color: #f0a830;" : "color: #80e080;");
  if (s.canal_length_mm > 0.0) {
    depth_text_->setText(QString("depth %1 mm of %2 mm").arg(s.depth_mm, 0, 'f', 2).arg(s.canal_length_mm, 0, 'f', 2));
    depth_->setRange(0, static_cast<int>(std::lround(s.canal_length_mm * 100)));
    depth_->setValue(std::clamp(static_cast<int>(std::lround(s.depth_mm * 100)), 0, depth_->maximum()));
  } else {
    depth_text_->setText(QString("depth %1 mm (no canal model)").arg(s.depth_mm, 0, 'f', 2));
    depth_->setRange(0, 1);
    depth_->setValue(0);
  }
  error_->setText(QString("tracking error: lateral %1 mm, axial %2 mm, rotation %3 deg")
                      .arg(s.lateral_error_mm, 0, 'f', 3)
                      .arg(s.axial_error_mm, 0, 'f', 3)
                      .arg(s.rotation_error_deg, 0, 'f', 2));
  handpiece_->setText(
      (r.flags & firmware::telemetry::kHandpieceRead) != 0
          ? QString("handpiece  command %1 rpm, drive %2 rpm %3 mN*m")
                .arg(r.spin_command_rpm, 0, 'f', 0)
                .arg(r.handpiece_speed_rpm, 0, 'f', 0)
                .arg(r.handpiece_torque_Nm * 1e3, 0, 'f', 2)
          : QString("handpiece  command %1 rpm, drive not reporting").arg(r.spin_command_rpm, 0, 'f', 0));
  force_->setLimit(s.force_limit_N, kS2WarningFraction);
  torque_->setLimit(s.torque_limit_Nm * 1e3, kS2WarningFraction);
  if (timeline_ == nullptr) {
    force_->add(t_s, s.apical_force_N);
    torque_->add(t_s, s.axial_torque_Nm * 1e3);
  }
  record_alarms_ = s.alarms;
  setAlarms(record_alarms_, feed_alarms_);
  if (first_pose_ && pose.tooth_known) {
    first_pose_ = false;
    renderer_.resetCameras();
  }
}

void SupervisionWindow::setAlarms(const std::vector<Alarm>& alarms, const QStringList& extra) {
  alarms_->clear();
  for (const QString& e : extra) {
    auto* item = new QListWidgetItem(e, alarms_);
    item->setForeground(QColor(colourOf(Alarm::Level::kCritical)));
  }
  for (const Alarm& a : alarms) {
    auto* item = new QListWidgetItem(QString::fromStdString(a.text), alarms_);
    item->setForeground(QColor(colourOf(a.level)));
  }
}

void SupervisionWindow::showFeed(FeedState state, double age_s, double stale_after_s, std::uint64_t lost) {
  QStringList extra;
  switch (state) {
    case FeedState::kNoFeed:
      feed_->setText("NO FEED - listening on " + feed_name_ + ", nothing received");
      feed_->setStyleSheet("background: #505058; color: white;");
      view_->setStale("NO FEED");
      extra << "no telemetry received on " + feed_name_;
      break;
    case FeedState::kLive:
      feed_->setText(QString("LIVE %1 - newest record %2 ms old").arg(feed_name_).arg(age_s * 1e3, 0, 'f', 0));
      feed_->setStyleSheet("background: #246b2e; color: white;");
      view_->setStale(QString());
      state_->setStyleSheet(QString());
      break;
    case FeedState::kStale:
      feed_->setText(QString("STALE - no record for %1 s (bound %2 ms); what is shown is the last record received")
                         .arg(age_s, 0, 'f', 2)
                         .arg(stale_after_s * 1e3, 0, 'f', 0));
      feed_->setStyleSheet("background: #b02a20; color: white;");
      view_->setStale(QString("STALE: no telemetry for %1 s").arg(age_s, 0, 'f', 1));
      // The last record's words stay, greyed: they are not the present.
      state_->setStyleSheet("color: #8a8a8a;");
      verdict_->setStyleSheet("color: #8a8a8a;");
      extra << QString("telemetry stale for %1 s").arg(age_s, 0, 'f', 2);
      break;
  }
  if (lost > 0) extra << QString("%1 telemetry records lost on the way").arg(lost);
  if (extra != feed_alarms_) {
    feed_alarms_ = extra;
    setAlarms(record_alarms_, feed_alarms_);
  }
}

void SupervisionWindow::attachReplay(const ReplayTimeline& timeline) {
  timeline_ = &timeline;
  slider_->parentWidget()->setVisible(true);
  slider_->setRange(0, static_cast<int>(std::lround(timeline.duration() * kSliderSteps_per_s)));
  connect(slider_, &QSlider::valueChanged, this, [this](int v) {
    const double t = static_cast<double>(v) / kSliderSteps_per_s;
    if (std::fabs(t - replay_t_) > 0.5 / kSliderSteps_per_s) seek(t);
  });
  connect(play_, &QPushButton::clicked, this, [this] {
    if (play_timer_.isActive()) {
      play_timer_.stop();
      play_->setText("play");
    } else {
      if (replay_t_ >= timeline_->duration()) seek(0.0);
      play_timer_.start(20);
      play_->setText("pause");
    }
  });
  // Playback at the run's own pace, on the wall clock.
  connect(&play_timer_, &QTimer::timeout, this, [this] {
    const double t = std::min(replay_t_ + 0.02, timeline_->duration());
    seek(t);
    if (t >= timeline_->duration()) {
      play_timer_.stop();
      play_->setText("play");
    }
  });
  feed_->setStyleSheet("background: #23508a; color: white;");
  QStringList extra;
  if (!timeline.warning.empty()) extra << QString::fromStdString(timeline.warning);
  feed_alarms_ = extra;
  seek(0.0);
}

void SupervisionWindow::refillCharts(double t_s) {
  force_->clear();
  torque_->clear();
  const std::size_t end = timeline_->indexAt(t_s);
  const std::size_t begin = timeline_->indexAt(t_s - kChartSpan_s);
  const std::size_t step = std::max<std::size_t>(1, (end - begin) / 800);
  for (std::size_t i = begin; i <= end; i += step) {
    const SupervisionStatus s = supervisionStatus(timeline_->records[i]);
    force_->add(timeline_->timeOf(i), s.apical_force_N);
    torque_->add(timeline_->timeOf(i), s.axial_torque_Nm * 1e3);
  }
}

void SupervisionWindow::seek(double t_s) {
  if (timeline_ == nullptr) return;
  replay_t_ = std::clamp(t_s, 0.0, timeline_->duration());
  const std::size_t i = timeline_->indexAt(replay_t_);
  const Record& r = timeline_->records[i];
  showRecord(r, timeline_->timeOf(i));
  refillCharts(replay_t_);
  feed_->setText(QString("REPLAY %1 - t %2 s of %3 s, tick %4")
                     .arg(feed_name_)
                     .arg(replay_t_, 0, 'f', 2)
                     .arg(timeline_->duration(), 0, 'f', 2)
                     .arg(r.tick));
  time_->setText(QString("%1 / %2 s").arg(replay_t_, 0, 'f', 2).arg(timeline_->duration(), 0, 'f', 2));
  const QSignalBlocker block(slider_);
  slider_->setValue(static_cast<int>(std::lround(replay_t_ * kSliderSteps_per_s)));
}

QImage SupervisionWindow::capture(ShotFacts& facts) {
  view_->markDirty();
  view_->renderIfDirty();
  const QImage image = grab().toImage();
  facts.state_label = state_->text();
  facts.verdict_label = verdict_->text();
  facts.depth_label = depth_text_->text();
  facts.feed_label = feed_->text();
  const QPoint at = view_->mapTo(this, QPoint(0, 0));
  auto shifted = [&](PixelBox b) {
    if (b.valid) {
      b.x0 += at.x();
      b.x1 += at.x();
      b.y0 += at.y();
      b.y1 += at.y();
    }
    return b;
  };
  facts.canal = shifted(renderer_.canalBox());
  facts.file = shifted(renderer_.fileBox());
  facts.canal_view = shifted(PixelBox{true, view_->width() / 2, 0, view_->width() - 1, view_->height() - 1});
  return image;
}

}  // namespace dentibot::gui
