#include "dentibot/control/lateral_force_loop.h"

#include <algorithm>
#include <cmath>

#include "dentibot/control/admittance_filter.h"
#include "dentibot/control/loop_stability.h"
#include "dentibot/control/pd_controller.h"

namespace dentibot::control {
namespace {

constexpr int kMaxTransport = 4;
constexpr int kStates = 7 + kMaxTransport;
using State = Eigen::Matrix<double, kStates, 1>;
using Map = Eigen::Matrix<double, kStates, kStates>;

// State: 0 x (file at the contact, m), 1 the arm's velocity, 2 the force
// sampled at the last tick, 3-5 the admittance (v, p, e_prev), 6 the P(D)
// loop's previous error, 7.. the velocity commands in transport (oldest
// first).
State onePeriod(const LateralForceLoop& L, double stiffness, const State& s0) {
  State s = s0;
  const int delay = std::clamp(L.transport_ticks, 1, kMaxTransport);
  for (int i = delay; i < kMaxTransport; ++i) s[7 + i] = 0.0;  // slots the delay does not use
  const int ticks = std::max(1, static_cast<int>(std::lround(L.outer_period / L.inner_period)));
  const double h = L.inner_period, a = std::exp(-h / L.arm_lag);
  std::array<PdAxisGains, 6> gains{};
  gains[0] = L.pd;
  for (int k = 0; k < ticks; ++k) {
    const double x = s[0];
    if (k == 0) {  // the outer loop on the force sampled one tick before
      AdmittanceAxisState adm;
      adm.v = s[3];
      adm.p = s[4];
      adm.e_prev = s[5];
      adm = admittanceAxisStep(L.admittance, L.outer_period, s[2], adm);
      s[3] = adm.v;
      s[4] = adm.p;
      s[5] = adm.e_prev;
    }
    s[2] = -stiffness * x;  // the wall's push on the file, sampled this tick
    PdState pd;
    pd.primed = true;
    pd.e_prev[0] = s[6];
    Vec6 e = Vec6::Zero();
    e[0] = s[4] - x;  // towards the admittance's offset
    const double command = pdStep(gains, h, e, pd)[0];
    s[6] = e[0];
    // The oldest command in transport acts over this tick.
    const double u = s[7];
    for (int i = 0; i + 1 < delay; ++i) s[7 + i] = s[8 + i];
    s[7 + delay - 1] = command;
    const double v = s[1];
    s[1] = u + (v - u) * a;
    s[0] = x + u * h + (v - u) * L.arm_lag * (1.0 - a);
  }
  return s;
}

}  // namespace

LateralForceLoop LateralForceLoop::published() {
  const ControlParameters p = ControlParameters::published();
  LateralForceLoop L;
  L.admittance = p.admittance[0];
  L.pd = p.pd[0];
  L.outer_period = p.outer_period;
  L.inner_period = p.inner_period;
  return L;
}

double lateralLoopSpectralRadius(const LateralForceLoop& loop, double g) {
  const double stiffness = g * loop.admittance.b_a / (loop.admittance.k_a * loop.outer_period);
  Map M;
  for (int j = 0; j < kStates; ++j) M.col(j) = onePeriod(loop, stiffness, State::Unit(j));
  return spectralRadius(M);
}

double criticalLoopGain(const LateralForceLoop& loop, double g_max) {
  return firstUnstableGain([&loop](double g) { return lateralLoopSpectralRadius(loop, g); }, g_max);
}

}  // namespace dentibot::control
