#include "scene_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QResizeEvent>
#include <QWheelEvent>
#include <cmath>

namespace dentibot::gui {

SceneView::SceneView(SceneRenderer& renderer, QWidget* parent) : QWidget(parent), renderer_(renderer) {
  setMinimumSize(480, 360);
  setAttribute(Qt::WA_OpaquePaintEvent);
}

void SceneView::renderIfDirty() {
  if (!dirty_ && !image_.isNull()) return;
  if (renderer_.width() != width() || renderer_.height() != height()) renderer_.resize(width(), height());
  renderer_.render(rgb_);
  image_ = QImage(rgb_.data(), renderer_.width(), renderer_.height(), renderer_.width() * 3, QImage::Format_RGB888);
  dirty_ = false;
  update();
}

void SceneView::setStale(const QString& why) {
  if (why == stale_) return;
  stale_ = why;
  update();
}

void SceneView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  if (image_.isNull()) {
    p.fillRect(rect(), Qt::black);
    return;
  }
  p.drawImage(0, 0, image_);
  // The two views' names.
  p.setPen(QColor(220, 220, 220));
  p.drawText(QRect(8, 6, width() / 2 - 16, 20), Qt::AlignLeft, "arm, handpiece and file in {G}");
  p.drawText(QRect(width() / 2 + 8, 6, width() / 2 - 16, 20), Qt::AlignLeft, "canal and file in {P}");
  p.setPen(QColor(90, 90, 95));
  p.drawLine(width() / 2, 0, width() / 2, height());
  if (!stale_.isEmpty()) {
    p.fillRect(rect(), QColor(60, 60, 60, 170));
    QFont f = font();
    f.setPointSize(f.pointSize() * 2);
    f.setBold(true);
    p.setFont(f);
    p.setPen(QColor(255, 90, 80));
    p.drawText(rect(), Qt::AlignCenter, stale_);
  }
}

void SceneView::resizeEvent(QResizeEvent*) { dirty_ = true; }

void SceneView::mousePressEvent(QMouseEvent* e) {
  last_ = e->position().toPoint();
  dragging_ = renderer_.viewAt(last_.x(), last_.y());
}

void SceneView::mouseMoveEvent(QMouseEvent* e) {
  if (!(e->buttons() & Qt::LeftButton)) return;
  const QPoint now = e->position().toPoint();
  const QPoint d = now - last_;
  last_ = now;
  renderer_.orbit(dragging_, -0.4 * d.x(), 0.4 * d.y());
  dirty_ = true;
}

void SceneView::mouseDoubleClickEvent(QMouseEvent*) {
  renderer_.resetCameras();
  dirty_ = true;
}

void SceneView::wheelEvent(QWheelEvent* e) {
  const QPoint at = e->position().toPoint();
  renderer_.zoom(renderer_.viewAt(at.x(), at.y()), std::pow(1.1, e->angleDelta().y() / 120.0));
  dirty_ = true;
}

}  // namespace dentibot::gui
