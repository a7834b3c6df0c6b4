#include "dentibot/control/admittance_filter.h"

namespace dentibot::control {

AdmittanceAxisState admittanceAxisStep(const AdmittanceAxisParams& k, double T, double e,
                                       const AdmittanceAxisState& s) {
  AdmittanceAxisState n;
  n.e_prev = e;
  if (k.k_a == 0.0) return n;
  // (2m + bT) v(k) = k_a T (e(k) + e(k-1)) + (2m - bT) v(k-1)
  n.v = (k.k_a * T * (e + s.e_prev) + (2.0 * k.m_a - k.b_a * T) * s.v) / (2.0 * k.m_a + k.b_a * T);
  // p(k) = p(k-1) + T/2 (v(k) + v(k-1))
  n.p = s.p + 0.5 * T * (n.v + s.v);
  return n;
}

AdmittanceFilter::AdmittanceFilter(const std::array<AdmittanceAxisParams, 6>& params, double period)
    : params_(params), period_(period) {}

void AdmittanceFilter::step(const Vec6& input) {
  for (std::size_t i = 0; i < 6; ++i) {
    state_[i] = admittanceAxisStep(params_[i], period_, input[static_cast<int>(i)], state_[i]);
  }
}

void AdmittanceFilter::reset() { state_ = {}; }

void AdmittanceFilter::resetAxis(int axis) {
  if (axis >= 0 && axis < 6) state_[static_cast<std::size_t>(axis)] = AdmittanceAxisState{};
}

Vec6 AdmittanceFilter::displacement() const {
  Vec6 p;
  for (int i = 0; i < 6; ++i) p[i] = state_[static_cast<std::size_t>(i)].p;
  return p;
}

Vec6 AdmittanceFilter::velocity() const {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = state_[static_cast<std::size_t>(i)].v;
  return v;
}

}  // namespace dentibot::control
