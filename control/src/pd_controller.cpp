#include "dentibot/control/pd_controller.h"

namespace dentibot::control {

Vec6 pdStep(const std::array<PdAxisGains, 6>& gains, double period, const Vec6& error, PdState& state) {
  Vec6 u;
  for (int i = 0; i < 6; ++i) {
    const auto& g = gains[static_cast<std::size_t>(i)];
    const double de = state.primed ? (error[i] - state.e_prev[i]) / period : 0.0;
    u[i] = g.k_p * error[i] + g.k_d * de;
  }
  state.e_prev = error;
  state.primed = true;
  return u;
}

}  // namespace dentibot::control
