// The alpha-beta tracker of the tooth's pose: hand-derived first steps, no
// lag on a constant velocity (translation and rotation), and the noise
// reduction against the closed-form steady-state variance ratio.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dentibot/control/patient_pose_filter.h"

using namespace dentibot::control;

namespace {
Transform poseAt(double t, const Vec3& v, const Vec3& w) {
  return Transform::fromParts(rotationFromVector(w * t) * rotX(0.2), Vec3(0.01, -0.02, 0.3) + v * t);
}
}  // namespace

TEST(PatientPoseFilter, FirstStepsByHand) {
  PatientPoseFilterConfig cfg;
  cfg.theta = 0.8;  // alpha 0.36, beta 0.04
  PatientPoseFilter f(cfg);
  const double dt = 0.01;
  const Transform T0 = Transform::fromParts(Mat3::Identity(), Vec3(0.1, 0.2, 0.3));
  EXPECT_TRUE(f.update(T0, dt).t.isApprox(T0.t));  // the first one initialises, at rest
  // A 1 mm step along x and a 0.01 rad turn about z.
  const Transform T1 = Transform::fromParts(rotZ(0.01), T0.t + Vec3(1e-3, 0, 0));
  f.update(T1, dt);
  EXPECT_NEAR(f.pose().t.x() - 0.1, 0.36e-3, 1e-15);  // x = x0 + alpha * 1 mm
  EXPECT_NEAR(f.linearVelocity().x(), 0.04 * 1e-3 / dt, 1e-12);  // v = beta / dt * 1 mm
  EXPECT_NEAR(rotationVector(f.pose().R).z(), 0.36 * 0.01, 1e-12);
  EXPECT_NEAR(f.angularVelocity().z(), 0.04 * 0.01 / dt, 1e-12);
  // Second step, same measurement: predict with v, correct with the residual.
  const double x_pred = 0.36e-3 + 0.04e-3;
  const double r = 1e-3 - x_pred;
  f.update(T1, dt);
  EXPECT_NEAR(f.pose().t.x() - 0.1, x_pred + 0.36 * r, 1e-15);
  EXPECT_NEAR(f.linearVelocity().x(), 0.04e-3 / dt + 0.04 * r / dt, 1e-12);
}

TEST(PatientPoseFilter, ThetaZeroPassesTheMeasurementThrough) {
  PatientPoseFilterConfig cfg;
  cfg.theta = 0.0;
  PatientPoseFilter f(cfg);
  for (int k = 0; k < 5; ++k) {
    const Transform T = poseAt(k * 0.01, Vec3(1e-3, 2e-3, 0), Vec3(0, 0.02, 0));
    const Transform& out = f.update(T, 0.01);
    EXPECT_TRUE(out.t.isApprox(T.t, 1e-15));
    EXPECT_TRUE(out.R.isApprox(T.R, 1e-15));
  }
}

TEST(PatientPoseFilter, TracksAConstantVelocityWithoutLag) {
  PatientPoseFilter f;  // theta 0.9
  const double dt = 0.01;
  const Vec3 v(2.5e-3, -1.0e-3, 0.5e-3);
  const Vec3 w = Vec3(0.3, -0.2, 0.9).normalized() * degToRad(1.0);
  for (int k = 0; k <= 600; ++k) f.update(poseAt(k * dt, v, w), dt);
  const Transform truth = poseAt(600 * dt, v, w);
  EXPECT_LT((f.pose().t - truth.t).norm(), 1e-9);
  EXPECT_LT(rotationVector(f.pose().R * truth.R.transpose()).norm(), 1e-9);
  EXPECT_LT((f.linearVelocity() - v).norm(), 1e-8);
  EXPECT_LT((f.angularVelocity() - w).norm(), 1e-8);
}

TEST(PatientPoseFilter, NoiseVarianceFollowsTheClosedForm) {
  // Hand value of the ratio at theta 0.9: alpha 0.19, beta 0.01,
  // (2*0.0361 + 0.02 - 0.0057) / (0.19 * 3.61) = 0.12611.
  EXPECT_NEAR(alphaBetaNoiseVarianceRatio(0.19, 0.01), 0.0865 / (0.19 * 3.61), 1e-12);
  PatientPoseFilter f;
  const double dt = 0.01, sigma = 0.3e-3, sigma_rot = degToRad(1.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 v(2.5e-3, 0, 0), w(0, 0, degToRad(0.5));
  double sum_sq = 0.0, sum_sq_rot = 0.0;
  int count = 0;
  const int kSteps = 200000;
  for (int k = 0; k < kSteps; ++k) {
    const Transform truth = poseAt(k * dt, v, w);
    const Vec3 e(sigma * n(rng), sigma * n(rng), sigma * n(rng));
    const Vec3 e_rot(sigma_rot * n(rng), sigma_rot * n(rng), sigma_rot * n(rng));
    f.update(Transform::fromParts(rotationFromVector(e_rot) * truth.R, truth.t + e), dt);
    if (k < 1000) continue;  // past the transient
    sum_sq += (f.pose().t - truth.t).squaredNorm();
    sum_sq_rot += rotationVector(f.pose().R * truth.R.transpose()).squaredNorm();
    ++count;
  }
  const double expected = alphaBetaNoiseVarianceRatio(0.19, 0.01);
  EXPECT_NEAR(sum_sq / count / (3 * sigma * sigma), expected, 0.05 * expected);
  EXPECT_NEAR(sum_sq_rot / count / (3 * sigma_rot * sigma_rot), expected, 0.05 * expected);
}
