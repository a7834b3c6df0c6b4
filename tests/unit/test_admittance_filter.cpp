// Admittance filter: the two-stage implementation against a second
// formulation (the second-order difference equation of the Tustin transfer
// function, written out), and against the analytic continuous responses of
// k_a / (m_a s^2 + b_a s) to a step and a ramp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dentibot/control/admittance_filter.h"

using namespace dentibot::control;

namespace {
const AdmittanceAxisParams kX{0.4, 40.0, 0.8};  // published x axis
constexpr double kT = 0.05;
}  // namespace

TEST(AdmittanceFilter, EqualsSecondOrderDifferenceEquation) {
  // P/E = k T^2 (z+1)^2 / ((4m + 2bT) z^2 - 8m z + (4m - 2bT)):
  // (4m+2bT) p[k] = 8m p[k-1] - (4m-2bT) p[k-2] + k T^2 (e[k] + 2 e[k-1] + e[k-2]).
  const auto& a = kX;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  AdmittanceAxisState s;
  double p1 = 0, p2 = 0, e1 = 0, e2 = 0;
  for (int k = 0; k < 2000; ++k) {
    const double e = U(rng);
    s = admittanceAxisStep(a, kT, e, s);
    const double p = (8 * a.m_a * p1 - (4 * a.m_a - 2 * a.b_a * kT) * p2 + a.k_a * kT * kT * (e + 2 * e1 + e2)) /
                     (4 * a.m_a + 2 * a.b_a * kT);
    ASSERT_NEAR(s.p, p, 1e-12 * (1 + std::fabs(p))) << "k " << k;
    p2 = p1;
    p1 = p;
    e2 = e1;
    e1 = e;
  }
}

TEST(AdmittanceFilter, StepResponseAgainstContinuousSolution) {
  // p(t) = (k F / b) (t - tau (1 - exp(-t/tau))), tau = m / b = 0.01 s.
  // The first trapezoid averages the step with the zero before it, which acts
  // as a step half a period early: the sampled response approaches the
  // continuous one shifted by v_ss T / 2, and never strays more than v_ss T.
  const double F = 0.4, tau = kX.m_a / kX.b_a, v_ss = kX.k_a * F / kX.b_a;
  AdmittanceAxisState s;
  for (int k = 0; k <= 200; ++k) {
    s = admittanceAxisStep(kX, kT, F, s);
    const double t = k * kT;
    const double p_c = v_ss * (t - tau * (1 - std::exp(-t / tau)));
    EXPECT_LE(std::fabs(s.p - p_c), v_ss * kT) << "k " << k;
    if (k > 50) {
      EXPECT_NEAR(s.p - p_c, v_ss * kT / 2, 1e-9 * v_ss) << "k " << k;
      EXPECT_NEAR(s.v, v_ss, 1e-12);
    }
  }
}

TEST(AdmittanceFilter, RampResponseAgainstContinuousSolution) {
  // e = r t: p(t) = (k r / b) (t^2/2 - tau t + tau^2 (1 - exp(-t/tau))).
  // The trapezoids of the Tustin form integrate an input that is linear over
  // each period exactly, so once the transient of the discrete pole
  // (2m - bT)/(2m + bT) = -3/7 has died out the sampled response lies on the
  // continuous one; during the transient the difference stays below the
  // ramp's travel in one period at the steady velocity lag, (k r / b) T tau.
  const double r = 2.0, tau = kX.m_a / kX.b_a, g = kX.k_a * r / kX.b_a;
  AdmittanceAxisState s;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * kT;
    s = admittanceAxisStep(kX, kT, r * t, s);
    const double p_c = g * (t * t / 2 - tau * t + tau * tau * (1 - std::exp(-t / tau)));
    EXPECT_LE(std::fabs(s.p - p_c), g * kT * tau) << "k " << k;
    if (k > 50) {
      EXPECT_NEAR(s.p - p_c, 0.0, 1e-9 * g * kT * tau) << "k " << k;
    }
  }
}

TEST(AdmittanceFilter, ZeroInputHoldsPositionAndResetClears) {
  std::array<AdmittanceAxisParams, 6> params;
  params.fill(kX);
  params[5].k_a = 0.0;
  AdmittanceFilter f(params, kT);
  Vec6 in = Vec6::Constant(0.5);
  for (int k = 0; k < 20; ++k) f.step(in);
  EXPECT_EQ(f.displacement()[5], 0.0);  // k_a = 0: the axis never moves
  EXPECT_GT(f.displacement()[0], 0.0);
  // Input removed: velocity decays to 0 (pole (2m - bT)/(2m + bT) = -3/7), position holds.
  for (int k = 0; k < 60; ++k) f.step(Vec6::Zero());
  const Vec6 held = f.displacement();
  f.step(Vec6::Zero());
  EXPECT_NEAR(f.velocity()[0], 0.0, 1e-15);
  EXPECT_NEAR(f.displacement()[0], held[0], 1e-15);
  f.reset();
  EXPECT_EQ(f.displacement().norm(), 0.0);
  EXPECT_EQ(f.velocity().norm(), 0.0);
  // After reset the response is the response from rest again.
  AdmittanceAxisState s = admittanceAxisStep(kX, kT, 0.5, AdmittanceAxisState{});
  f.step(in);
  EXPECT_EQ(f.displacement()[0], s.p);
}
