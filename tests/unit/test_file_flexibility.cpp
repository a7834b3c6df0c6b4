// File flexibility model against hand-computed cantilever values
// (E = 80 GPa, d = 0.6 mm: I = 6.3617e-15 m^4, EI = 5.0894e-4 N*m^2).
#include <gtest/gtest.h>

#include "dentibot/control/file_flexibility.h"

using namespace dentibot::control;

TEST(FileFlexibility, EndLoadIsTheClassicCantilever) {
  const FileFlexibilityParams p;
  // 0.1 N at the tip of a 16 mm file: F l^3 / (3 E I) = 0.26827 mm.
  const FileDeflection d = fileDeflection(p, Wrench{Vec3(0.1, 0, 0), Vec3(0, 0.1 * 0.016, 0)});
  EXPECT_TRUE(d.active_x);
  EXPECT_NEAR(d.lever_x, 0.016, 1e-15);
  EXPECT_NEAR(d.delta_x, 2.6827e-4, 1e-8);
}

TEST(FileFlexibility, MidLeverByHand) {
  const FileFlexibilityParams p;
  // f = 0.1 N, l_a = 8 mm: 0.1 * 0.008^2 * (0.048 - 0.008) / (6 * 5.0894e-4) = 8.3835e-5 m.
  const FileDeflection d = fileDeflection(p, Wrench{Vec3(0, 0.1, 0), Vec3(-0.1 * 0.008, 0, 0)});
  EXPECT_TRUE(d.active_y);
  EXPECT_FALSE(d.active_x);
  EXPECT_NEAR(d.lever_y, 0.008, 1e-15);
  EXPECT_NEAR(d.delta_y, 8.3835e-5, 1e-9);
  EXPECT_EQ(d.delta_x, 0.0);
}

TEST(FileFlexibility, SignFollowsForce) {
  const FileFlexibilityParams p;
  const FileDeflection d = fileDeflection(p, Wrench{Vec3(-0.1, 0, 0), Vec3(0, -0.1 * 0.016, 0)});
  EXPECT_NEAR(d.delta_x, -2.6827e-4, 1e-8);
}

TEST(FileFlexibility, LeverIsClampedToTheFileLength) {
  const FileFlexibilityParams p;
  // A moment that implies a 30 mm lever on a 16 mm file: clamped to 16 mm.
  const FileDeflection d = fileDeflection(p, Wrench{Vec3(0.1, 0, 0), Vec3(0, 0.1 * 0.030, 0)});
  EXPECT_NEAR(d.lever_x, 0.016, 1e-15);
  EXPECT_NEAR(d.delta_x, 2.6827e-4, 1e-8);
  // A negative lever (load behind the clamp) gives no deflection.
  const FileDeflection n = fileDeflection(p, Wrench{Vec3(0.1, 0, 0), Vec3(0, -0.001, 0)});
  EXPECT_EQ(n.lever_x, 0.0);
  EXPECT_EQ(n.delta_x, 0.0);
}

TEST(FileFlexibility, InactiveAtOrBelowThreshold) {
  const FileFlexibilityParams p;
  const FileDeflection d = fileDeflection(p, Wrench{Vec3(0.03, -0.029, 5.0), Vec3(0.0003, 0.0005, 0)});
  EXPECT_FALSE(d.active_x);
  EXPECT_FALSE(d.active_y);
  EXPECT_EQ(d.delta_x, 0.0);
  EXPECT_EQ(d.delta_y, 0.0);
  const FileDeflection a = fileDeflection(p, Wrench{Vec3(0.031, 0, 0), Vec3(0, 0.031 * 0.016, 0)});
  EXPECT_TRUE(a.active_x);
}

TEST(FileFlexibility, DepthScheduledLateralGainKeepsTheLoopGainBounded) {
  // Hand values: E I = 80e9 * pi (0.6e-3)^4 / 64 = 5.089e-4 N m^2.
  const FileFlexibilityParams p;
  const double EI = 80e9 * kPi * std::pow(0.6e-3, 4) / 64.0;
  EXPECT_NEAR(entranceContactStiffness(p, 9.5e-3), 3.0 * EI / std::pow(6.5e-3, 3), 1e-9);
  EXPECT_NEAR(entranceContactStiffness(p, 0.0), 3.0 * EI / std::pow(16e-3, 3), 1e-9);
  EXPECT_NEAR(entranceContactStiffness(p, 20e-3), 3.0 * EI / 1e-9, 1e-3);  // l_e floored at 1 mm
  // The published lateral admittance: k_a 0.8, b_a 40, T 0.05 s.
  // 2 mm deep: k = 556 N/m, loop gain 0.02 * 556 * 0.05 = 0.56 < 1: unchanged.
  EXPECT_EQ(depthScheduledAdmittanceGain(p, 0.8, 40.0, 0.05, 2e-3, 1.0), 0.8);
  // 9.5 mm deep: k = 5558 N/m, loop gain 5.56: k_a scaled to 0.8 / 5.56.
  const double k = 3.0 * EI / std::pow(6.5e-3, 3);
  EXPECT_NEAR(depthScheduledAdmittanceGain(p, 0.8, 40.0, 0.05, 9.5e-3, 1.0), 0.8 / (0.8 / 40.0 * k * 0.05), 1e-12);
  EXPECT_NEAR(depthScheduledAdmittanceGain(p, 0.8, 40.0, 0.05, 9.5e-3, 1.0) / 40.0 * k * 0.05, 1.0, 1e-12);
  // Off, or above the entrance: the published gain.
  EXPECT_EQ(depthScheduledAdmittanceGain(p, 0.8, 40.0, 0.05, 9.5e-3, 0.0), 0.8);
  EXPECT_EQ(depthScheduledAdmittanceGain(p, 0.8, 40.0, 0.05, -1e-3, 1.0), 0.8);
}
