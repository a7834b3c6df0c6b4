// TCP calibration against synthetic pivot data with a known tip.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "dentibot/control/tcp_calibration.h"

using namespace dentibot::control;

namespace {

struct PivotData {
  std::vector<Transform> poses;
  Vec3 t_R_tip;
  Vec3 p_G;
};

// Flange poses that put the tip t_R_tip on p_G at random orientations within
// +-spread of a base orientation; each flange position carries uniform noise
// of +-noise per component.
PivotData makePivotData(int n, double spread, double noise, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  PivotData d;
  d.t_R_tip = Vec3(0.004, -0.006, 0.142);
  d.p_G = Vec3(0.21, 0.03, 0.12);
  const Mat3 R0 = rotY(kPi / 2);
  for (int j = 0; j < n; ++j) {
    const Mat3 R = rotationFromEuler(spread * U(rng), spread * U(rng), spread * U(rng)) * R0;
    Transform T = Transform::fromParts(R, d.p_G - R * d.t_R_tip);
    T.t += Vec3(U(rng), U(rng), U(rng)) * noise;
    d.poses.push_back(T);
  }
  return d;
}

}  // namespace

TEST(TcpCalibration, ExactDataRecoversTip) {
  const PivotData d = makePivotData(4, 0.5, 0.0, 1);
  std::vector<double> res(d.poses.size());
  const PivotCalibrationResult r = calibrateTipPoint(d.poses, PivotCalibrationConfig{}, res);
  ASSERT_TRUE(r.ok()) << toString(r.status);
  EXPECT_LT((r.t_R_tip - d.t_R_tip).norm(), 1e-12);
  EXPECT_LT((r.p_G_tip - d.p_G).norm(), 1e-12);
  EXPECT_LT(r.max_residual, 1e-12);
}

TEST(TcpCalibration, NoisyDataWithinLeastSquaresBound) {
  // 0.01 mm uniform noise per component. The stacked right-hand side
  // t(j) - t(1) then has components within +-2e, so
  //   |dt| <= |A^+| |db| <= 2 e sqrt(3 (N-1)) / sigma_min(A).
  const double e = 0.01e-3;
  for (int n : {4, 8, 20}) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      const PivotData d = makePivotData(n, 0.5, e, seed);
      const PivotCalibrationResult r = calibrateTipPoint(d.poses, PivotCalibrationConfig{});
      ASSERT_TRUE(r.ok());
      const double bound = 2.0 * e * std::sqrt(3.0 * (n - 1)) / r.sigma_min;
      EXPECT_LE((r.t_R_tip - d.t_R_tip).norm(), bound) << "n " << n << " seed " << seed;
      // And the residuals see the noise, not more: each tip image is off by
      // at most the flange noise plus the tip error rotated.
      EXPECT_LE(r.max_residual, 2.0 * (std::sqrt(3.0) * e + bound));
    }
  }
}

TEST(TcpCalibration, RejectsDegeneratePoseSets) {
  // All orientations about one axis through the tip: the tip's position
  // along that axis is unobservable.
  std::vector<Transform> poses;
  const Vec3 t_R_tip(0.0, 0.0, 0.14), p_G(0.2, 0.0, 0.1);
  for (int j = 0; j < 6; ++j) {
    const Mat3 R = rotZ(0.3 * j);
    poses.push_back(Transform::fromParts(R, p_G - R * t_R_tip));
  }
  EXPECT_EQ(calibrateTipPoint(poses, PivotCalibrationConfig{}).status, CalibrationStatus::kDegenerate);
  // Nearly identical orientations: below the spread threshold.
  const PivotData tiny = makePivotData(6, 0.005, 0.0, 3);
  EXPECT_EQ(calibrateTipPoint(tiny.poses, PivotCalibrationConfig{}).status, CalibrationStatus::kDegenerate);
  // Too few.
  const PivotData three = makePivotData(3, 0.5, 0.0, 4);
  EXPECT_EQ(calibrateTipPoint(three.poses, PivotCalibrationConfig{}).status, CalibrationStatus::kTooFewPoses);
}

TEST(TcpCalibration, FileFrameFromTwoTips) {
  const Vec3 axis = Vec3(0.1, -0.2, 1.0).normalized();
  const Vec3 origin(0.003, 0.001, 0.120);
  const double L1 = 0.016;
  const Vec3 tip_long = origin + L1 * axis;
  const Vec3 tip_short = origin + 0.006 * axis;
  const FileFrameResult f = fileFrameFromTips(tip_long, tip_short, L1);
  ASSERT_TRUE(f.ok());
  EXPECT_LT((f.T_R_F.t - origin).norm(), 1e-15);
  EXPECT_LT((f.T_R_F.R.col(2) - axis).norm(), 1e-15);
  EXPECT_LT((f.T_R_F.R.transpose() * f.T_R_F.R - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(f.T_R_F.R.determinant(), 1.0, 1e-14);
  EXPECT_EQ(fileFrameFromTips(tip_long, tip_long + Vec3(1e-4, 0, 0), L1).status, CalibrationStatus::kDegenerate);
}
