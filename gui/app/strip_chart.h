// A strip chart of one quantity against its S2 limit: the last `span_s`
// seconds, the limit as a red line, the warning level as a dashed one.
#pragma once

#include <QString>
#include <QWidget>
#include <deque>

namespace dentibot::gui {

class StripChart : public QWidget {
 public:
  StripChart(const QString& title, const QString& unit, double span_s, QWidget* parent = nullptr);
  void clear() { samples_.clear(); update(); }
  // Appends a sample (t in seconds, increasing); older than span_s are dropped.
  void add(double t_s, double value);
  void setLimit(double limit, double warning_fraction);
  double latest() const { return samples_.empty() ? 0.0 : samples_.back().second; }
  QSize sizeHint() const override { return {360, 120}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QString title_, unit_;
  double span_s_;
  double limit_ = 0.0, warning_ = 0.0;
  std::deque<std::pair<double, double>> samples_;
};

}  // namespace dentibot::gui
