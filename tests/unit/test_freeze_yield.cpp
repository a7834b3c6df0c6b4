// The frozen arm's yield to a growing load (control/freeze_yield.h): the
// yield law by hand; the loop's critical gain against the closed form for
// pure delays and against a second formulation, the loop run in time with
// the arm's lag integrated at 0.1 ms steps; the default gain against the
// file chain's stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "dentibot/control/freeze_yield.h"
#include "dentibot/firmware/controller_app.h"

using namespace dentibot;
using namespace dentibot::control;

TEST(FreezeYield, VelocityByHand) {
  FreezeYieldConfig c;
  c.force_threshold = 1.5;
  c.gain = 4e-3;
  c.max_speed = 15e-3;
  // Below the threshold the file stays where it was halted.
  EXPECT_TRUE(freezeYieldVelocity(c, Vec3(0.0, 0.0, -1.49)).isZero(0.0));
  EXPECT_TRUE(freezeYieldVelocity(c, Vec3(0.9, 1.2, 0.0)).isZero(0.0));  // |f| = 1.5
  // 3.5 N pushing the file back along -z: 4 mm/s per N over 2 N, along the force.
  const Vec3 v = freezeYieldVelocity(c, Vec3(0.0, 0.0, -3.5));
  EXPECT_NEAR(v.z(), -8e-3, 1e-15);
  EXPECT_EQ(v.x(), 0.0);
  EXPECT_EQ(v.y(), 0.0);
  // A 3-4-5 force of 5 N: 14 mm/s along it.
  const Vec3 w = freezeYieldVelocity(c, Vec3(3.0, 0.0, -4.0));
  EXPECT_NEAR(w.x(), 14e-3 * 0.6, 1e-15);
  EXPECT_NEAR(w.z(), -14e-3 * 0.8, 1e-15);
  // The canal pulling the file in (+z, towards the apex): only the lateral
  // part of the yield is kept (5 N: 14 mm/s along it, 0.6 of it along x).
  const Vec3 in = freezeYieldVelocity(c, Vec3(3.0, 0.0, 4.0));
  EXPECT_NEAR(in.x(), 14e-3 * 0.6, 1e-15);
  EXPECT_EQ(in.z(), 0.0);
  // Capped.
  EXPECT_NEAR(freezeYieldVelocity(c, Vec3(0.0, 10.0, 0.0)).y(), 15e-3, 1e-15);
  // Off, or a force that is not a number: nothing.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(freezeYieldVelocity(c, Vec3(nan, 0.0, -5.0)).isZero(0.0));
  c.enabled = false;
  EXPECT_TRUE(freezeYieldVelocity(c, Vec3(0.0, 0.0, -5.0)).isZero(0.0));
}

// Without the arm's lag the loop is x[n+1] = x[n] - K x[n-d] for d ticks
// of delay in all: stable up to K = 2 sin(pi / (2 (2d + 1))) (the root of
// z^(d+1) - z^d + K on the unit circle).
TEST(FreezeYield, CriticalGainWithoutLagByHand) {
  const double pi = std::acos(-1.0);
  for (int age = 0; age <= 2; ++age) {
    for (int transport = 0; transport <= 2; ++transport) {
      FreezeYieldLoop L;
      L.arm_lag = 1e-9;
      L.wrench_age_ticks = age;
      L.transport_ticks = transport;
      const int d = age + transport;
      const double expected = 2.0 * std::sin(pi / (2.0 * (2 * d + 1)));
      EXPECT_NEAR(criticalFreezeYieldLoopGain(L), expected, 1e-5) << "age " << age << ", transport " << transport;
    }
  }
}

namespace {

// The loop run in time from the file 1 mm into the contact: the arm's lag
// integrated by explicit Euler at 0.1 ms, the force sampled each tick and
// used wrench_age_ticks later, each command acting transport_ticks later.
// Returns the largest |x| over the last second over that of the first.
double growth(const FreezeYieldLoop& L, double K) {
  constexpr double dt = 1e-4;
  const int per_tick = static_cast<int>(std::lround(L.inner_period / dt));
  const double k = K / L.inner_period;  // with a gain of 1 m/s per N
  std::deque<double> forces(static_cast<std::size_t>(L.wrench_age_ticks), 0.0);
  std::deque<double> commands(static_cast<std::size_t>(L.transport_ticks), 0.0);
  double x = 1e-3, v = 0.0, u = 0.0, first = 0.0, last = 0.0;
  const long steps = std::lround(6.0 / dt);
  for (long i = 0; i < steps; ++i) {
    if (i % per_tick == 0) {
      forces.push_back(-k * x);
      const double f = forces.front();
      forces.pop_front();
      commands.push_back(f);  // the yield above its threshold: gain * f
      u = commands.front();
      commands.pop_front();
    }
    v += (u - v) / L.arm_lag * dt;
    x += v * dt;
    const double t = static_cast<double>(i) * dt;
    if (t < 1.0) first = std::fmax(first, std::fabs(x));
    if (t >= 5.0) last = std::fmax(last, std::fabs(x));
  }
  return last / first;
}

}  // namespace

TEST(FreezeYield, CriticalGainAgainstTheLoopRunInTime) {
  const FreezeYieldLoop L;  // the Meca500's 15 ms lag, one tick each way
  const double K = criticalFreezeYieldLoopGain(L);
  std::printf("critical yield loop gain per tick: %.4f (without the arm's lag: 0.618)\n", K);
  EXPECT_GT(K, 0.1);
  EXPECT_LT(K, 0.618);  // the lag only takes phase away
  EXPECT_LT(growth(L, 0.9 * K), 1e-2);
  EXPECT_GT(growth(L, 1.1 * K), 1.0);
}

// The default gain keeps a gain margin of two against the file chain's
// axial stiffness the plant assumes (10 N/mm, sim/file_cutting.h), and the
// speed cap is above the fastest jaw motion the campaign injects.
TEST(FreezeYield, DefaultGainHasAMarginOfTwo) {
  const firmware::ControllerConfig cfg;
  const FreezeYieldLoop L;
  const double K = 1e4 * cfg.freeze_yield.gain * cfg.params.inner_period;
  std::printf("default yield loop gain per tick at 10 N/mm: %.3f, critical %.3f\n", K, criticalFreezeYieldLoopGain(L));
  EXPECT_LE(K, 0.5 * criticalFreezeYieldLoopGain(L) + 1e-12);
  EXPECT_GE(cfg.freeze_yield.max_speed, 10e-3);
  EXPECT_LT(cfg.freeze_yield.force_threshold, cfg.supervisor.apical_force_limit - cfg.supervisor.apical_force_margin);
}
