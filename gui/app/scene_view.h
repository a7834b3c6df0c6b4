// The Qt widget that shows the SceneRenderer's image: drag with the left
// button to turn a view's camera, the wheel to zoom, double-click to reset.
// When the feed is stale the picture is greyed and says so across it.
#pragma once

#include <QImage>
#include <QString>
#include <QWidget>
#include <vector>

#include "scene_renderer.h"

namespace dentibot::gui {

class SceneView : public QWidget {
 public:
  explicit SceneView(SceneRenderer& renderer, QWidget* parent = nullptr);
  // Renders now if anything changed since the last frame.
  void renderIfDirty();
  void markDirty() { dirty_ = true; }
  // Non-empty: the picture is not live; the text says why.
  void setStale(const QString& why);
  QSize sizeHint() const override { return {900, 700}; }

 protected:
  void paintEvent(QPaintEvent*) override;
  void resizeEvent(QResizeEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseDoubleClickEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;

 private:
  SceneRenderer& renderer_;
  std::vector<std::uint8_t> rgb_;
  QImage image_;
  bool dirty_ = true;
  QString stale_;
  QPoint last_;
  SceneRenderer::View dragging_ = SceneRenderer::kArmView;
};

}  // namespace dentibot::gui
