#include "dentibot/control/freeze_yield.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dentibot/control/loop_stability.h"

namespace dentibot::control {

Vec3 freezeYieldVelocity(const FreezeYieldConfig& config, const Vec3& f_F) {
  if (!config.enabled || !f_F.allFinite()) return Vec3::Zero();
  const double magnitude = f_F.norm();
  const double excess = magnitude - config.force_threshold;
  if (!(excess > 0.0) || !(magnitude > 0.0)) return Vec3::Zero();
  const double speed = std::fmin(config.gain * excess, config.max_speed);
  Vec3 v = f_F * (speed / magnitude);
  v.z() = std::fmin(v.z(), 0.0);  // never towards the apex
  return v;
}

namespace {

constexpr int kMaxDelay = 4;
constexpr int kStates = 2 + 2 * kMaxDelay;
using State = Eigen::Matrix<double, kStates, 1>;
using Map = Eigen::Matrix<double, kStates, kStates>;

// State: 0 x (the file at the contact, m), 1 the arm's velocity, 2.. the
// forces sampled and not yet used (oldest first), 2 + kMaxDelay.. the
// velocity commands in transport (oldest first).
State oneTick(const FreezeYieldLoop& L, double stiffness, const State& s0) {
  State s = s0;
  const int age = std::clamp(L.wrench_age_ticks, 0, kMaxDelay);
  const int delay = std::clamp(L.transport_ticks, 0, kMaxDelay);
  for (int i = age; i < kMaxDelay; ++i) s[2 + i] = 0.0;  // slots the delays do not use
  for (int i = delay; i < kMaxDelay; ++i) s[2 + kMaxDelay + i] = 0.0;
  const double x = s[0];
  // The force this tick's command sees: sampled `age` ticks ago.
  const double f_now = -stiffness * x;
  double f_used = f_now;
  if (age > 0) {
    f_used = s[2];
    for (int i = 0; i + 1 < age; ++i) s[2 + i] = s[3 + i];
    s[2 + age - 1] = f_now;
  }
  // Linear above the threshold: the threshold at 0, no speed cap.
  FreezeYieldConfig lin;
  lin.force_threshold = 0.0;
  lin.gain = 1.0;
  lin.max_speed = std::numeric_limits<double>::infinity();
  const double command = freezeYieldVelocity(lin, Vec3(f_used, 0.0, 0.0)).x();
  double u = command;  // acts over this tick when there is no transport
  if (delay > 0) {
    const int c0 = 2 + kMaxDelay;
    u = s[c0];
    for (int i = 0; i + 1 < delay; ++i) s[c0 + i] = s[c0 + 1 + i];
    s[c0 + delay - 1] = command;
  }
  const double h = L.inner_period, a = std::exp(-h / L.arm_lag);
  const double v = s[1];
  s[1] = u + (v - u) * a;
  s[0] = x + u * h + (v - u) * L.arm_lag * (1.0 - a);
  return s;
}

}  // namespace

double freezeYieldSpectralRadius(const FreezeYieldLoop& loop, double loop_gain) {
  // gain 1 m/s per N: the stiffness carries K.
  const double stiffness = loop_gain / loop.inner_period;
  Map M;
  for (int j = 0; j < kStates; ++j) M.col(j) = oneTick(loop, stiffness, State::Unit(j));
  return spectralRadius(M);
}

double criticalFreezeYieldLoopGain(const FreezeYieldLoop& loop, double k_max) {
  return firstUnstableGain([&loop](double k) { return freezeYieldSpectralRadius(loop, k); }, k_max);
}

}  // namespace dentibot::control
