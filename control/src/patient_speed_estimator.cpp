#include "dentibot/control/patient_speed_estimator.h"

#include <algorithm>

namespace dentibot::control {

PatientSpeedEstimator::PatientSpeedEstimator(int window_samples)
    : window_(std::clamp(window_samples, 1, kCapacity - 1)) {}

void PatientSpeedEstimator::reset() {
  head_ = 0;
  count_ = 0;
}

void PatientSpeedEstimator::push(const Transform& T_G_P) {
  head_ = (head_ + 1) % kCapacity;
  ring_[static_cast<std::size_t>(head_)] = T_G_P;
  count_ = std::min(count_ + 1, kCapacity);
}

const Transform& PatientSpeedEstimator::at(int age) const {
  return ring_[static_cast<std::size_t>((head_ - age + kCapacity) % kCapacity)];
}

double PatientSpeedEstimator::linearSpeed(double dt) const {
  if (!valid()) return 0.0;
  return (at(0).t - at(window_).t).norm() / (window_ * dt);
}

double PatientSpeedEstimator::angularSpeed(double dt) const {
  if (!valid()) return 0.0;
  return rotationVector(at(0).R * at(window_).R.transpose()).norm() / (window_ * dt);
}

}  // namespace dentibot::control
