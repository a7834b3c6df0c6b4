// The supervisor's patient speed: displacement across the window over its
// length, against poses moving at a known constant speed.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/control/patient_speed_estimator.h"

using namespace dentibot::control;

TEST(PatientSpeedEstimator, ConstantMotionGivesItsSpeedOnceTheWindowIsFull) {
  PatientSpeedEstimator est(100);
  const double dt = 0.01, v = 2.0e-3, w = degToRad(0.8);
  const Vec3 dir = Vec3(1, 2, -2).normalized();
  const Vec3 axis = Vec3(0.3, -0.4, 0.866).normalized();
  for (int k = 0; k <= 100; ++k) {
    EXPECT_FALSE(est.valid()) << k;
    EXPECT_EQ(est.linearSpeed(dt), 0.0);
    const double t = k * dt;
    est.push(Transform::fromParts(Eigen::AngleAxisd(w * t, axis).toRotationMatrix(), Vec3(0.1, 0, 0.2) + dir * v * t));
  }
  EXPECT_TRUE(est.valid());
  EXPECT_NEAR(est.linearSpeed(dt), v, 1e-12);
  EXPECT_NEAR(est.angularSpeed(dt), w, 1e-12);
  // Still after the motion stops: the estimate falls to zero one window later.
  const Transform last = Transform::fromParts(Eigen::AngleAxisd(w * 1.0, axis).toRotationMatrix(), Vec3(0.1, 0, 0.2) + dir * v * 1.0);
  for (int k = 0; k < 100; ++k) est.push(last);
  EXPECT_NEAR(est.linearSpeed(dt), 0.0, 1e-15);
  est.reset();
  EXPECT_FALSE(est.valid());
}
