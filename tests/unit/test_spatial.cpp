// Spatial types: the Euler convention against an explicit product, round
// trips, transform algebra.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dentibot/control/spatial.h"

using namespace dentibot::control;

TEST(Spatial, EulerIsMobileXyz) {
  // Mobile XYZ: rotate about x, then about the new y, then about the new z.
  // Built here from angle-axis rotations, independently of rotX/rotY/rotZ.
  const double phi = 0.3, psi = -0.5, theta = 1.1;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_LT((rotationFromEuler(phi, psi, theta) - expected).norm(), 1e-15);
}

TEST(Spatial, EulerRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-3.1, 3.1), V(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const double phi = U(rng), psi = V(rng), theta = U(rng);
    const Vec3 e = eulerFromRotation(rotationFromEuler(phi, psi, theta));
    EXPECT_NEAR(e.x(), phi, 1e-9);
    EXPECT_NEAR(e.y(), psi, 1e-9);
    EXPECT_NEAR(e.z(), theta, 1e-9);
  }
  // Gimbal lock still reproduces the rotation.
  const Mat3 R = rotationFromEuler(0.4, kPi / 2, 0.2);
  const Vec3 e = eulerFromRotation(R);
  EXPECT_LT((rotationFromEuler(e.x(), e.y(), e.z()) - R).norm(), 1e-9);
}

TEST(Spatial, TransformAlgebra) {
  const Transform A = Transform::fromParts(rotationFromEuler(0.1, 0.2, 0.3), Vec3(1, 2, 3));
  const Transform B = Transform::fromParts(rotationFromEuler(-0.4, 0.5, -0.6), Vec3(-1, 0.5, 2));
  const Vec3 p(0.3, -0.7, 0.2);
  EXPECT_LT(((A * B).apply(p) - A.apply(B.apply(p))).norm(), 1e-14);
  EXPECT_LT(((A * A.inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
  EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).norm(), 1e-14);
  PoseVector pv = poseFromTransform(A);
  EXPECT_LT((transformFromPose(pv).matrix() - A.matrix()).norm(), 1e-14);
}

// By hand: a 10 degree turn about z is the unit quaternions (1, 0, 0, 0)
// and (cos 5, 0, 0, sin 5) degrees apart, whose dot product is cos 5
// degrees; q and -q are one rotation. For any pair, twice the distance is
// the geodesic angle (the rotation vector's norm).
TEST(Spatial, QuaternionDistanceIsHalfTheGeodesicAngle) {
  EXPECT_NEAR(radToDeg(quaternionDistance(rotZ(degToRad(10.0)), Mat3::Identity())), 5.0, 1e-12);
  EXPECT_NEAR(radToDeg(quaternionDistance(rotX(degToRad(179.0)), rotX(degToRad(-179.0)))), 1.0, 1e-9);
  EXPECT_NEAR(quaternionDistance(rotY(0.3), rotY(0.3)), 0.0, 1e-7);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Mat3 a = rotationFromVector(Vec3(std::sin(i * 1.1), std::cos(i * 0.7), std::sin(i * 0.3)) * 0.9);
    const Mat3 b = rotationFromVector(Vec3(std::cos(i * 0.5), std::sin(i * 1.3), std::cos(i * 0.9)) * 1.4);
    worst = std::max(worst, std::fabs(2.0 * quaternionDistance(a, b) - rotationVector(a * b.transpose()).norm()));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Spatial, RotationVectorRoundTrip) {
  const Vec3 rv(0.2, -0.3, 0.4);
  EXPECT_LT((rotationVector(rotationFromVector(rv)) - rv).norm(), 1e-14);
  EXPECT_LT(rotationVector(Mat3::Identity()).norm(), 1e-15);
  EXPECT_LT((skew(rv) * Vec3(1, 2, 3) - rv.cross(Vec3(1, 2, 3))).norm(), 1e-15);
}
