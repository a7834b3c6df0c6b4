#include "strip_chart.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>

namespace dentibot::gui {

StripChart::StripChart(const QString& title, const QString& unit, double span_s, QWidget* parent)
    : QWidget(parent), title_(title), unit_(unit), span_s_(span_s) {
  setMinimumHeight(100);
}

void StripChart::add(double t_s, double value) {
  if (!samples_.empty() && t_s < samples_.back().first) samples_.clear();  // a jump back: a new run, or a seek
  samples_.emplace_back(t_s, value);
  while (!samples_.empty() && samples_.front().first < t_s - span_s_) samples_.pop_front();
  update();
}

void StripChart::setLimit(double limit, double warning_fraction) {
  limit_ = limit;
  warning_ = limit * warning_fraction;
  update();
}

void StripChart::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), QColor(28, 28, 32));
  const QRectF plot(44, 18, width() - 52, height() - 30);
  double top = std::max(limit_ * 1.25, 1e-9);
  for (const auto& s : samples_) top = std::max(top, s.second * 1.1);
  const double bottom = 0.0;
  const double t1 = samples_.empty() ? span_s_ : samples_.back().first, t0 = t1 - span_s_;
  auto X = [&](double t) { return plot.left() + (t - t0) / span_s_ * plot.width(); };
  auto Y = [&](double v) { return plot.bottom() - (std::clamp(v, bottom, top) - bottom) / (top - bottom) * plot.height(); };
  p.setPen(QColor(200, 200, 200));
  p.drawText(QRectF(4, 0, width() - 8, 16), Qt::AlignLeft,
             QString("%1 (%2): %3").arg(title_, unit_).arg(latest(), 0, 'f', 2));
  p.setPen(QColor(70, 70, 78));
  p.drawRect(plot);
  p.setPen(QColor(150, 150, 150));
  p.drawText(QRectF(0, plot.top() - 6, 40, 12), Qt::AlignRight, QString::number(top, 'f', 1));
  p.drawText(QRectF(0, plot.bottom() - 6, 40, 12), Qt::AlignRight, "0");
  if (limit_ > 0.0) {
    p.setPen(QPen(QColor(230, 60, 50), 1.5));
    p.drawLine(QPointF(plot.left(), Y(limit_)), QPointF(plot.right(), Y(limit_)));
    p.drawText(QRectF(plot.right() - 120, Y(limit_) - 14, 118, 12), Qt::AlignRight,
               QString("S2 %1").arg(limit_, 0, 'f', 1));
    p.setPen(QPen(QColor(230, 160, 40), 1.0, Qt::DashLine));
    p.drawLine(QPointF(plot.left(), Y(warning_)), QPointF(plot.right(), Y(warning_)));
  }
  if (samples_.size() < 2) return;
  QPainterPath path;
  path.moveTo(X(samples_.front().first), Y(samples_.front().second));
  for (const auto& s : samples_) path.lineTo(X(s.first), Y(s.second));
  p.setPen(QPen(QColor(120, 200, 255), 1.5));
  p.drawPath(path);
}

}  // namespace dentibot::gui
