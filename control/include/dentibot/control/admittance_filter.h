// Admittance filter of the outer loop (SPEC 7): per axis
//     C(s) = k_a / (m_a s^2 + b_a s)        (force error -> displacement)
// discretised with the bilinear (Tustin) transform at the outer-loop period T.
// Implemented as two Tustin stages that multiply to exactly the Tustin form of
// C(s):
//     velocity   V(z)/E(z) = k_a T (z+1) / (2 m_a (z-1) + b_a T (z+1))
//     position   P(z)/V(z) = T (z+1) / (2 (z-1))
// i.e. P(z)/E(z) = k_a T^2 (z+1)^2 / (4 m_a (z-1)^2 + 2 b_a T (z^2-1)).
// The published formula has k_a T in the numerator; the T^2 form above is
// the one that keeps the published gains' behaviour (docs/control-gains.md).
// The velocity output drives HRC mode (PD bypassed). An axis with k_a = 0
// outputs 0 (the file-spin axis theta).
//
// Units per axis: input N (or N*m), velocity m/s (rad/s), position m (rad).
#pragma once

#include <array>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct AdmittanceAxisParams {
  double m_a;  // kg (kg*m^2 for rotations)
  double b_a;  // N*s/m (N*m*s/rad)
  double k_a;  // dimensionless
};

struct AdmittanceAxisState {
  double e_prev = 0.0;
  double v = 0.0;
  double p = 0.0;
};

// One Tustin step of one axis; returns the updated state.
AdmittanceAxisState admittanceAxisStep(const AdmittanceAxisParams& params, double period, double input,
                                       const AdmittanceAxisState& state);

class AdmittanceFilter {
 public:
  AdmittanceFilter(const std::array<AdmittanceAxisParams, 6>& params, double period);

  // Advance one outer-loop period with the per-axis input (xi_d - xi_com).
  void step(const Vec6& input);
  void reset();
  // Reset one axis (e.g. when an axis changes role).
  void resetAxis(int axis);

  Vec6 displacement() const;  // p_adm
  Vec6 velocity() const;      // dp_adm/dt
  double period() const { return period_; }
  const std::array<AdmittanceAxisParams, 6>& params() const { return params_; }

 private:
  std::array<AdmittanceAxisParams, 6> params_;
  double period_;
  std::array<AdmittanceAxisState, 6> state_{};
};

}  // namespace dentibot::control
