// Gravity compensation: identification from synthetic no-contact readings
// quantised at the sensor's resolution, compensation, and the move to {F}.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dentibot/control/gravity_compensation.h"

using namespace dentibot::control;

namespace {

constexpr double kForceRes = 0.01;      // N (ATI Mini40, SPEC 2)
constexpr double kTorqueRes = 0.25e-3;  // N*m

double quantise(double x, double step) { return std::round(x / step) * step; }

GravityParams truth() {
  GravityParams p;
  p.w_G = Vec3(0.0, 0.0, -0.40 * 9.81);
  p.mount_angle = degToRad(17.0);
  p.force_bias_S = Vec3(0.35, -0.22, 1.10);
  p.torque_bias_S = Vec3(4e-3, -2.5e-3, 1e-3);
  p.centroid_S = Vec3(0.0012, -0.0008, 0.046);
  p.R_R_S_nominal = rotZ(degToRad(30.0));
  return p;
}

Wrench reading(const GravityParams& p, const Mat3& R_G_R, const Wrench& contact_S) {
  const Vec3 gS = (R_G_R * p.R_R_S()).transpose() * p.w_G;
  Wrench w;
  w.f = gS + p.force_bias_S + contact_S.f;
  w.tau = p.centroid_S.cross(gS) + p.torque_bias_S + contact_S.tau;
  w.f = w.f.unaryExpr([](double x) { return quantise(x, kForceRes); });
  w.tau = w.tau.unaryExpr([](double x) { return quantise(x, kTorqueRes); });
  return w;
}

std::vector<GravitySample> samples(const GravityParams& p, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<GravitySample> s;
  for (int j = 0; j < n; ++j) {
    const Mat3 R = rotationFromEuler(1.2 * U(rng), 1.2 * U(rng), kPi * U(rng));
    s.push_back(GravitySample{R, reading(p, R, Wrench{})});
  }
  return s;
}

}  // namespace

TEST(GravityCompensation, IdentifiesWeightAngleBiasAndCentroid) {
  const GravityParams p = truth();
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const auto s = samples(p, 24, seed);
    const GravityIdentification id = identifyGravity(s, p.R_R_S_nominal);
    ASSERT_TRUE(id.ok()) << toString(id.status);
    // Bounds: one resolution step on forces; the angle and the centroid to
    // the resolution divided by the weight (what one step of force or torque
    // resolves on a 3.9 N load).
    const double W = p.w_G.norm();
    EXPECT_LT((id.params.w_G - p.w_G).norm(), kForceRes);
    EXPECT_LT(std::fabs(id.params.mount_angle - p.mount_angle), kForceRes / W);
    EXPECT_LT((id.params.force_bias_S - p.force_bias_S).norm(), kForceRes);
    EXPECT_LT((id.params.centroid_S - p.centroid_S).norm(), kTorqueRes / W);
    EXPECT_LT((id.params.torque_bias_S - p.torque_bias_S).norm(), kTorqueRes);
    // Residuals are quantisation noise: about step / sqrt(12).
    EXPECT_LT(id.rms_force_residual, kForceRes);
    EXPECT_LT(id.rms_torque_residual, kTorqueRes);
  }
}

TEST(GravityCompensation, LargeMountingAngleStillFound) {
  GravityParams p = truth();
  p.mount_angle = degToRad(-140.0);
  const GravityIdentification id = identifyGravity(samples(p, 16, 99), p.R_R_S_nominal);
  ASSERT_TRUE(id.ok());
  EXPECT_NEAR(id.params.mount_angle, p.mount_angle, 1e-2);
}

TEST(GravityCompensation, CompensatedReadingIsTheContactWrench) {
  const GravityParams p = truth();
  const GravityIdentification id = identifyGravity(samples(p, 24, 5), p.R_R_S_nominal);
  ASSERT_TRUE(id.ok());
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int n = 0; n < 50; ++n) {
    const Mat3 R = rotationFromEuler(U(rng), U(rng), 3 * U(rng));
    const Wrench contact{Vec3(0.2 * U(rng), 0.2 * U(rng), 0.5 * U(rng)), Vec3(2e-3 * U(rng), 2e-3 * U(rng), 5e-3 * U(rng))};
    const Wrench c = compensateGravity(id.params, reading(p, R, contact), R);
    EXPECT_LT((c.f - contact.f).norm(), 2 * kForceRes);
    EXPECT_LT((c.tau - contact.tau).norm(), 2 * kTorqueRes);
  }
}

TEST(GravityCompensation, RejectsSinglePose) {
  const GravityParams p = truth();
  std::vector<GravitySample> s(8, GravitySample{Mat3::Identity(), reading(p, Mat3::Identity(), Wrench{})});
  EXPECT_EQ(identifyGravity(s, p.R_R_S_nominal).status, GravityIdStatus::kDegenerate);
  EXPECT_EQ(identifyGravity(std::span(s).first(2), p.R_R_S_nominal).status, GravityIdStatus::kTooFewSamples);
}

TEST(GravityCompensation, WrenchToFileByHand) {
  // {S} 50 mm behind {F} along z, same orientation: a 1 N force along x at S
  // is a moment of -0.05 N*m about y at F.
  const Transform T_F_S = Transform::fromParts(Mat3::Identity(), Vec3(0, 0, -0.05));
  const Wrench w = wrenchToFrame(Wrench{Vec3(1, 0, 0), Vec3(0, 0, 0.002)}, T_F_S);
  EXPECT_LT((w.f - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((w.tau - Vec3(0, -0.05, 0.002)).norm(), 1e-15);
  // Rotated by 90 deg about z: x force appears along y.
  const Transform T2 = Transform::fromParts(rotZ(kPi / 2), Vec3::Zero());
  const Wrench w2 = wrenchToFrame(Wrench{Vec3(1, 0, 0), Vec3(1, 0, 0)}, T2);
  EXPECT_LT((w2.f - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((w2.tau - Vec3(0, 1, 0)).norm(), 1e-15);
}
