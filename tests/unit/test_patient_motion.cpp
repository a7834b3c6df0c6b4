// Patient motions of the simulator: the 1-D ramp and the random motion
// bounded by S3, checked by finite differences of the displacement.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/sim/patient_motion.h"

using namespace dentibot;
using namespace dentibot::sim;
using control::degToRad;
using control::Vec3;

TEST(LinearRampMotion, RestRampRest) {
  LinearRampConfig c;
  c.direction_A = Vec3(0, 0.6, 0.8);
  const LinearRampMotion m(c);
  EXPECT_LT(m.displacement(0.5).t.norm(), 1e-15);
  EXPECT_NEAR((m.displacement(3.0).t - c.direction_A * (13.3e-3 * 2.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(m.displacement(11.0).t.norm(), 0.133, 1e-12);
  EXPECT_NEAR(m.displacement(20.0).t.norm(), 0.133, 1e-12);
  EXPECT_LT((m.displacement(5.0).R - control::Mat3::Identity()).norm(), 1e-15);
}

TEST(RandomMotion, StartsAtRestPoseAndNeverExceedsTheS3Speeds) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    RandomMotionConfig c;
    c.seed = seed;
    const RandomMotion m(c);
    EXPECT_LT(m.displacement(0.0).t.norm(), 1e-15);
    EXPECT_LT((m.displacement(0.0).R - control::Mat3::Identity()).norm(), 1e-15);
    const double h = 1e-4;
    double max_v = 0, max_w = 0, max_d = 0;
    for (double t = 0; t < 600.0; t += 0.05) {
      const control::Transform a = m.displacement(t), b = m.displacement(t + h);
      max_v = std::fmax(max_v, (b.t - a.t).norm() / h);
      max_w = std::fmax(max_w, control::rotationVector(b.R * a.R.transpose()).norm() / h);
      max_d = std::fmax(max_d, a.t.norm());
    }
    EXPECT_LE(max_v, c.max_speed * (1 + 1e-3)) << seed;
    // Angular velocity from Euler rates: within a few percent at these angles.
    EXPECT_LE(max_w, c.max_angular_speed * 1.05) << seed;
    // It does move: a good part of the bound is used, over mm distances.
    EXPECT_GT(max_v, 0.3 * c.max_speed) << seed;
    EXPECT_GT(max_d, 1e-3) << seed;
  }
  RandomMotionConfig c1, c2;
  c2.seed = 2;
  EXPECT_GT((RandomMotion(c1).displacement(30.0).t - RandomMotion(c2).displacement(30.0).t).norm(), 1e-5);
}
