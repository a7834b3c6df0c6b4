// Closed loop of the control core against the simulated arm: with noise-free
// string lengths at fine resolution, the tracking error of the P-dominated
// inner loop on a patient moving at speed v settles near v / k_p (the loop's
// velocity lag), and stays within S3.
#include <gtest/gtest.h>

#include <cstdio>

#include "dentibot/firmware/tracking_demo.h"

using namespace dentibot::firmware;

TEST(TrackingDemo, ErrorIsTheVelocityLagOfTheInnerLoop) {
  TrackingDemoConfig cfg;
  cfg.duration = 30.0;
  cfg.string_noise = 0.0;
  cfg.string_resolution = 1e-9;
  for (double v : {0.0015, 0.0025}) {
    cfg.patient_speed = v;
    const TrackingDemoResult r = runTrackingDemo(cfg);
    std::printf("v %.1f mm/s: RMS error %.4f mm, v/k_p %.4f mm\n", v * 1e3, r.rms_translation_error * 1e3,
                r.predicted_lag_error * 1e3);
    EXPECT_EQ(r.ptm_failures, 0u);
    // The speed along the path varies around its mean (the circle's depth
    // makes it 0.95..1.06 of the mean), the arm's lag and delay add ~25 ms,
    // and rotation at the 18 mm lever of the tooth adds its own share.
    EXPECT_NEAR(r.rms_translation_error, r.predicted_lag_error, 0.10 * r.predicted_lag_error) << "v " << v;
    EXPECT_LT(r.max_translation_error, 2e-3);
  }
}

TEST(TrackingDemo, RealisticStringsStayWithinS3) {
  TrackingDemoConfig cfg;
  cfg.duration = 20.0;
  const TrackingDemoResult r = runTrackingDemo(cfg);
  EXPECT_EQ(r.ptm_failures, 0u);
  EXPECT_LT(r.max_translation_error, 2e-3);
}
