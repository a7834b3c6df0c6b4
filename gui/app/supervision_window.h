// The supervision window (SPEC 10, docs/gui.md): the 3-D views, and beside
// them the feed's status, the procedure state, the supervisor's verdict and
// reason, the insertion depth against the canal length, apical force and
// axial torque against the S2 limits, the tracking error and the alarms.
// In a replay, a time slider and play/pause. It only ever receives.
#pragma once

#include <QLabel>
#include <QListWidget>
#include <QMainWindow>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QTimer>
#include <memory>

#include <vtkPolyData.h>

#include "dentibot/gui/feed_watch.h"
#include "dentibot/gui/replay_timeline.h"
#include "dentibot/gui/scene.h"
#include "dentibot/gui/supervision_status.h"
#include "scene_renderer.h"
#include "scene_view.h"
#include "strip_chart.h"

namespace dentibot::gui {

// What a screenshot shows, for the headless checks (window pixels).
struct ShotFacts {
  QString state_label, verdict_label, depth_label, feed_label;
  PixelBox canal, file;  // in the window's image
  PixelBox canal_view;   // the canal view's whole rectangle
};

class SupervisionWindow : public QMainWindow {
 public:
  SupervisionWindow(const SceneGeometry& geometry, vtkSmartPointer<vtkPolyData> canal_mesh_mm,
                    const QString& feed_name);

  // A record to show, at t_s of the run.
  void showRecord(const Record& record, double t_s);
  // The live feed's state (called every FeedWatch::kCheckPeriod_s).
  void showFeed(FeedState state, double age_s, double stale_after_s, std::uint64_t lost);
  // Replay: the slider and play/pause over the timeline (kept by the caller).
  void attachReplay(const ReplayTimeline& timeline);
  void seek(double t_s);
  // Renders at once and grabs the window.
  QImage capture(ShotFacts& facts);

 private:
  void refillCharts(double t_s);
  void setAlarms(const std::vector<Alarm>& alarms, const QStringList& extra);

  SceneGeometry geometry_;
  SceneRenderer renderer_;
  SceneView* view_ = nullptr;
  QString feed_name_;
  QLabel *feed_ = nullptr, *state_ = nullptr, *verdict_ = nullptr, *depth_text_ = nullptr, *error_ = nullptr,
         *handpiece_ = nullptr, *source_ = nullptr, *time_ = nullptr;
  QProgressBar* depth_ = nullptr;
  StripChart *force_ = nullptr, *torque_ = nullptr;
  QListWidget* alarms_ = nullptr;
  QSlider* slider_ = nullptr;
  QPushButton* play_ = nullptr;
  QTimer render_timer_, play_timer_;
  const ReplayTimeline* timeline_ = nullptr;
  double replay_t_ = 0.0;
  QStringList feed_alarms_;
  std::vector<Alarm> record_alarms_;
  bool first_pose_ = true;
};

}  // namespace dentibot::gui
