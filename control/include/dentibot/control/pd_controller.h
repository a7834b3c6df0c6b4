// Discrete PD position controller of the inner loop, per axis:
//     u(k) = k_p e(k) + k_d (e(k) - e(k-1)) / T
// The first step after a reset has no derivative term (no e(k-1) yet).
//
// Units: e in m (rad), u in m/s (rad/s); k_p in 1/s, k_d dimensionless.
#pragma once

#include <array>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct PdAxisGains {
  double k_p;  // 1/s
  double k_d;  // dimensionless ((m/s) per (m/s))
};

struct PdState {
  Vec6 e_prev = Vec6::Zero();
  bool primed = false;
};

Vec6 pdStep(const std::array<PdAxisGains, 6>& gains, double period, const Vec6& error, PdState& state);

}  // namespace dentibot::control
