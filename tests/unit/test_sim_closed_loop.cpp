// Closed loop through the executive and the HAL seams against the
// simulated plant: the P-dominated inner loop's tracking error is its
// velocity lag v / k_p (ideal sensors, no arm errors), the realistic run
// tracks with an RMS error well inside S3 at 2.5 mm/s, 1 kHz works, runs are bit-identical for one
// seed, and a broken pot freezes the controller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include <cmath>

#include "dentibot/control/system_geometry.h"
#include "dentibot/firmware/sim_metrics.h"
#include "dentibot/firmware/sim_run.h"

using namespace dentibot::firmware;

namespace {
std::string traceOf(const SimRunConfig& base) {
  SimRunConfig c = base;
  std::FILE* f = std::tmpfile();
  c.trace_csv = f;
  runSimulation(c);
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}
// The procedure runs of docs/procedure.md: canal A1, the tip 1 mm above the
// entrance, k_f = 0, the patient on the alignment circle.
SimRunConfig acrylicProcedure(const char* file) {
  SimRunConfig cfg;
  cfg.procedure = true;
  cfg.canal = dentibot::sim::findCanalModel("A1");
  cfg.file_size = dentibot::sim::findFileSize(file);
  cfg.insertion_depth = -1e-3;
  cfg.k_f = 0.0;
  return cfg;
}
// The pre-clinical evaluation's run on a canal model (docs/experiments/README.md):
// the procedure above with the model's published file sequence, one round each.
SimRunConfig preclinicalProcedure(const char* canal) {
  SimRunConfig cfg = acrylicProcedure("SX");
  cfg.canal = dentibot::sim::findCanalModel(canal);
  const char* a_files[] = {"SX", "S1", "S2"};
  const char* b_files[] = {"SX", "S1", "S2", "F1", "F2", "F3"};
  const bool b = canal[0] == 'B';
  cfg.dentist.file_count = b ? 6 : 3;
  for (int i = 0; i < cfg.dentist.file_count; ++i) {
    cfg.dentist.files[static_cast<std::size_t>(i)] = dentibot::sim::findFileSize(b ? b_files[i] : a_files[i]);
  }
  return cfg;
}
}  // namespace

TEST(SimClosedLoop, TrackingErrorIsTheVelocityLagOfTheInnerLoop) {
  SimRunConfig cfg;
  cfg.duration = 30.0;
  cfg.sensors = SensorRealism::kIdeal;
  for (double v : {0.0015, 0.0025}) {
    cfg.patient_speed = v;
    const SimRunResult r = runSimulation(cfg);
    std::printf("v %.1f mm/s: RMS error %.4f mm, v/k_p %.4f mm\n", v * 1e3, r.rms_translation_error * 1e3,
                r.predicted_lag_error * 1e3);
    EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
    EXPECT_EQ(r.ptm_failures, 0u);
    // Path speed varies around its mean (0.95..1.06 over the loop); the arm's
    // 15 ms lag and one-tick delay and the rotation's share at the tooth add
    // a few percent.
    EXPECT_NEAR(r.rms_translation_error, r.predicted_lag_error, 0.10 * r.predicted_lag_error) << "v " << v;
  }
  // With the tooth's estimated velocity added to the PD (off by default,
  // docs/control-gains.md) the lag goes once the estimator has settled (its
  // first 2 s, 200 updates, where the lag builds up as without it, are what
  // is left of the RMS over 120 s).
  cfg.tooth_feedforward = true;
  cfg.duration = 120.0;
  const SimRunResult ff = runSimulation(cfg);
  std::printf("v 2.5 mm/s with the tooth feedforward: RMS error %.4f mm over 120 s\n", ff.rms_translation_error * 1e3);
  EXPECT_EQ(ff.verdict, Verdict::kOk) << toString(ff.reason);
  EXPECT_LT(ff.rms_translation_error, 0.2 * ff.predicted_lag_error);
}

TEST(SimClosedLoop, RealisticSensorsTrackWellInsideS3OnAverage) {
  // With the pots' 0.2 mm resolution the PTM estimate carries about 1 mm of
  // noise at the tooth (docs/ptm: mean tip error 0.97 mm at e = 0.2 mm); the
  // patient-pose filter takes most of it out of the loop and the RMS error
  // stays well inside S3.
  SimRunConfig cfg;
  cfg.duration = 60.0;
  const SimRunResult r = runSimulation(cfg);
  std::printf("realistic: RMS %.3f mm, max %.3f mm\n", r.rms_translation_error * 1e3, r.max_translation_error * 1e3);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_LT(r.rms_translation_error, 1e-3);
  EXPECT_EQ(r.executive.tick_overruns, 0u);
  EXPECT_EQ(r.executive.slips, 0u);
  EXPECT_EQ(r.telemetry_dropped, 0u);
}

TEST(SimClosedLoop, OneKilohertzInnerLoopWorks) {
  SimRunConfig cfg;
  cfg.duration = 10.0;
  cfg.inner_rate_hz = 1000.0;
  cfg.sensors = SensorRealism::kIdeal;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.ticks, 10000u);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_NEAR(r.rms_translation_error, r.predicted_lag_error, 0.15 * r.predicted_lag_error);
  EXPECT_EQ(r.executive.tasks[static_cast<int>(TaskId::kDecide)].runs, 200u);  // 20 Hz outer loop
}

TEST(SimClosedLoop, SameSeedGivesBitIdenticalTrace) {
  SimRunConfig cfg;
  cfg.duration = 5.0;
  cfg.seed = 7;
  const std::string a = traceOf(cfg), b = traceOf(cfg);
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, b);
  cfg.seed = 8;
  EXPECT_NE(traceOf(cfg), a);
}

TEST(SimClosedLoop, StaticPatientStaysPut) {
  // The patient still. The desired pose is the first estimate, one sample
  // of the pots; as the filtered estimate settles on the mean of the pots'
  // 0.2 mm steps (their rest lengths fall anywhere on them on the
  // toleranced rig) the arm moves once, within the first 2 s, and then
  // stays. On the rig built to its drawings every pot rests on a step and
  // nothing moves at all.
  SimRunConfig cfg;
  cfg.duration = 10.0;
  cfg.scenario = Scenario::kStatic;
  for (RigBuild rig : {RigBuild::kToleranced, RigBuild::kDesign}) {
    cfg.rig = rig;
    const std::string trace = traceOf(cfg);
    // Columns 6-8: the true tooth position in the file frame against the start, mm.
    const auto truthAt = [&trace](double t_s) -> dentibot::control::Vec3 {
      char key[32];
      std::snprintf(key, sizeof key, "\n%.4f,", t_s);
      const std::size_t at = trace.find(key);
      EXPECT_NE(at, std::string::npos) << t_s;
      std::size_t p = at + 1;
      for (int c = 0; c < 5; ++c) p = trace.find(',', p) + 1;
      double x = 0, y = 0, z = 0;
      EXPECT_EQ(std::sscanf(trace.c_str() + p, "%lf,%lf,%lf", &x, &y, &z), 3);
      return dentibot::control::Vec3(x, y, z) * 1e-3;
    };
    const dentibot::control::Vec3 settled = truthAt(2.0), end = truthAt(9.99);
    EXPECT_LT((end - settled).norm(), 0.02e-3) << toString(rig);
    EXPECT_LT(end.norm(), rig == RigBuild::kDesign ? 1e-6 : 1.5e-3) << toString(rig);
    const SimRunResult r = runSimulation(cfg);
    EXPECT_EQ(r.verdict, Verdict::kOk);
  }
}

TEST(SimClosedLoop, OpenStringPotFreezesAndStopsTheArm) {
  SimRunConfig cfg;
  cfg.duration = 6.0;
  cfg.open_pot_at = 3.0;
  cfg.open_pot_channel = 4;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kFreeze);
  EXPECT_EQ(r.reason, FreezeReason::kPtmDevice);
  // Detected on the first tick that samples the open pot.
  EXPECT_GE(r.freeze_time, 3.0);
  EXPECT_LE(r.freeze_time, 3.0 + 0.0101);
  EXPECT_LT(r.max_joint_speed_after_freeze, 1e-6);
}

TEST(SimClosedLoop, FreeAirWrenchIsZeroAfterGravityCompensation) {
  // The board reports the handpiece's weight through its gauges (with bias,
  // noise and a 2 deg mounting error); the controller identified weight,
  // mounting angle, bias and centroid at start-up. In free air the
  // compensated force must stay below the flexibility compensator's 0.03 N
  // threshold while the arm follows the patient.
  SimRunConfig cfg;
  cfg.duration = 20.0;
  const SimRunResult r = runSimulation(cfg);
  std::printf("free air: max |f| %.4f N, max |tau| %.4f mN*m\n", r.max_free_air_force,
              r.max_free_air_torque * 1e3);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_EQ(r.wrench_reinits, 0u);
  EXPECT_LT(r.max_free_air_force, 0.03);
  // The moment at {F} carries the force noise times the 108 mm lever from
  // {S}: with the board's noise (0.003 N, 0.06 mN*m per axis) the 5-sigma
  // norm is |t_F_S| 5 sqrt(3) 0.003 + 5 sqrt(3) 0.06e-3 = 3.3 mN*m.
  const double lever = dentibot::control::nominalSystemGeometry().T_F_S().t.norm();
  EXPECT_NEAR(lever, 0.108, 1e-12);
  EXPECT_LT(r.max_free_air_torque, lever * 5 * std::sqrt(3.0) * 0.003 + 5 * std::sqrt(3.0) * 0.06e-3);
}

TEST(SimClosedLoop, FileInACanalWithIdealSensorsTracksWithSmallContactForces) {
  // Scheme c, file 6 mm deep in canal B3, patient on the alignment circle:
  // with exact measurements the file stays near the canal's path and the
  // wall forces stay small.
  SimRunConfig cfg;
  cfg.duration = 20.0;
  cfg.sensors = SensorRealism::kIdeal;
  cfg.canal = dentibot::sim::findCanalModel("B3");
  ASSERT_NE(cfg.canal, nullptr);
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_LT(r.max_translation_error, 1e-3);
  EXPECT_LT(r.mean_abs_wrench[0] + r.mean_abs_wrench[1], 0.05);
}

TEST(SimClosedLoop, HybridSchemeTracksTheToothInTheCanalWithinS3) {
  // Scheme c, the file 6 mm deep in B3, realistic sensors, the patient at the
  // S3 speed. With the flexibility gain at 0 the wall contact stays stable
  // (docs/experiments/README.md has the published-gain runs, which are not).
  SimRunConfig cfg;
  cfg.duration = 60.0;
  cfg.canal = dentibot::sim::findCanalModel("B3");
  cfg.k_f = 0.0;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_LT(r.rms_translation_error, 2e-3);
  // The PTM's weak direction: the six anchors lie within 1.5 mm of one
  // plane, so the pots' 0.2 mm steps read as 1-3 deg (docs/calibration.md).
  EXPECT_LT(r.rms_rotation_error, dentibot::control::degToRad(3.0));
  EXPECT_EQ(r.executive.tick_overruns, 0u);
  EXPECT_EQ(r.executive.slips, 0u);
  for (const auto& t : r.executive.tasks) EXPECT_EQ(t.overruns, 0u) << t.runs;
}

TEST(SimClosedLoop, PoseFilterQuietsThePtmNoiseInTheLoop) {
  // Scheme c, 6 mm deep in L1 (a straight hole wider than the file, so the
  // wall does not hold it) with k_f = 0 (no lateral admittance pushing it
  // about), realistic sensors: the same run with the raw PTM pose (theta 0)
  // and with the patient-pose filter. The filter must take a good part of
  // the PTM noise out of the tracking error and keep every tick in S3.
  SimRunConfig cfg;
  cfg.duration = 40.0;
  cfg.canal = dentibot::sim::findCanalModel("L1");
  cfg.k_f = 0.0;
  cfg.side_friction_in_chain = false;
  cfg.pose_filter_theta = 0.0;
  const SimRunResult raw = runSimulation(cfg);
  cfg.pose_filter_theta = 0.9;
  const SimRunResult filtered = runSimulation(cfg);
  std::printf("raw: RMS %.3f mm, max %.3f mm; filtered: RMS %.3f mm, max %.3f mm\n", raw.rms_translation_error * 1e3,
              raw.max_translation_error * 1e3, filtered.rms_translation_error * 1e3,
              filtered.max_translation_error * 1e3);
  EXPECT_EQ(filtered.verdict, Verdict::kOk) << toString(filtered.reason);
  EXPECT_LT(filtered.max_translation_error, 2e-3);
  // The RMS is mostly the P loop's lag on the circle (v / k_p = 0.5 mm):
  // the filter's gain shows in the noise's peaks (2.59 -> 1.16 mm). Those
  // peaks are the file's touches on the hole's wall, measured with the wall's
  // lateral friction reaching the handpiece rigidly; carried by the feed
  // chain (the default) the touches are softer and the peaks 2.01 -> 1.28 mm.
  EXPECT_LT(filtered.rms_translation_error, raw.rms_translation_error);
  EXPECT_LT(filtered.max_translation_error, 0.6 * raw.max_translation_error);
}

namespace {

// The alignment scenario at 2.5 mm/s (scheme c, the file 6 mm deep in A1,
// k_f = 0), realistic sensors on the rig built to its drawings, 40 s.
SimRunConfig estimatorAlignmentRun() {
  SimRunConfig cfg;
  cfg.duration = 40.0;
  cfg.canal = dentibot::sim::findCanalModel("A1");
  cfg.insertion_depth = 0.006;
  cfg.k_f = 0.0;
  cfg.rig = RigBuild::kDesign;
  return cfg;
}

}  // namespace

TEST(SimClosedLoop, PoseEstimatorOnThePtmPoseAgainstThePlantsTruth) {
  // The alignment scenario at 2.5 mm/s (scheme c, the file 6 mm deep in A1,
  // k_f = 0), realistic sensors on the rig built to its drawings, the
  // estimator reading the PTM's solved pose (StringMeasurement::kPtmPose):
  // its tooth pose against the plant's truth beside the alpha-beta
  // tracker's and the raw PTM pose's, its innovations at their chi-square
  // mean, its speed's peak near the true one (docs/pose-estimator.md has
  // the figures over speeds, seeds and rigs).
  SimRunConfig cfg = estimatorAlignmentRun();
  cfg.pose_estimator.measurement = dentibot::control::StringMeasurement::kPtmPose;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  ASSERT_GT(r.estimate_ticks, 3700u);  // every tick from 2 s on
  EXPECT_LT(r.estimator_error.rms_translation, 0.6 * r.tracker_error.rms_translation);
  EXPECT_LT(r.estimator_error.rms_rotation, 0.6 * r.tracker_error.rms_rotation);
  EXPECT_LT(r.tracker_error.rms_translation, r.ptm_error.rms_translation);
  EXPECT_LT(r.estimator_error.rms_translation, 0.35e-3);
  EXPECT_LT(r.estimator_error.rms_rotation, dentibot::control::degToRad(0.7));
  EXPECT_GT(r.mean_estimator_nis, 5.0);
  EXPECT_LT(r.mean_estimator_nis, 7.0);
  EXPECT_GT(r.peak_true_speed, 2.5e-3);
  EXPECT_GT(r.peak_estimator_speed, 0.95 * r.peak_true_speed);
  EXPECT_LT(r.peak_estimator_speed, 1.3 * r.peak_true_speed);
  // S3's speeds (the estimate less ControllerConfig::patient_speed_sigmas
  // of its uncertainty) stay below the truth's peaks: the check does not
  // read the PTM's noise as a jaw faster than it is.
  EXPECT_GT(r.max_patient_speed_estimate, 0.5 * r.peak_true_speed);
  EXPECT_LT(r.max_patient_speed_estimate, r.peak_true_speed);
  EXPECT_LT(r.max_patient_angular_speed_estimate, r.peak_true_angular_speed);
}

TEST(SimClosedLoop, PoseEstimatorAgainstThePlantsTruth) {
  // The same run with the estimator's default reading, each string as its
  // quantiser's cell (StringMeasurement::kStringCells): the safety work's
  // targets for the tooth pose (0.2 mm, 0.6 deg RMS) and for the peak speed
  // (within 10 %) are met on the rig built to its drawings, against the
  // plant's truth; the error is well below the PTM pose reading's and the
  // tracker's, and the angular peak nearer the truth than the PTM pose's
  // (docs/pose-estimator.md, "The strings as their cells").
  SimRunConfig cfg = estimatorAlignmentRun();
  ASSERT_EQ(cfg.pose_estimator.measurement, dentibot::control::StringMeasurement::kStringCells);
  const SimRunResult r = runSimulation(cfg);
  cfg.pose_estimator.measurement = dentibot::control::StringMeasurement::kPtmPose;
  const SimRunResult pose = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  ASSERT_GT(r.estimate_ticks, 3700u);
  EXPECT_LT(r.estimator_error.rms_translation, 0.2e-3);
  EXPECT_LT(r.estimator_error.rms_rotation, dentibot::control::degToRad(0.6));
  EXPECT_LT(r.estimator_error.rms_translation, 0.75 * pose.estimator_error.rms_translation);
  EXPECT_LT(r.estimator_error.rms_rotation, 0.75 * pose.estimator_error.rms_rotation);
  EXPECT_LT(r.estimator_error.rms_translation, 0.4 * r.tracker_error.rms_translation);
  EXPECT_LT(r.estimator_error.rms_rotation, 0.4 * r.tracker_error.rms_rotation);
  EXPECT_GT(r.mean_estimator_nis, 5.0);
  EXPECT_LT(r.mean_estimator_nis, 7.0);
  EXPECT_GT(r.peak_estimator_speed, 0.9 * r.peak_true_speed);
  EXPECT_LT(r.peak_estimator_speed, 1.1 * r.peak_true_speed);
  EXPECT_LT(r.peak_estimator_angular_speed / r.peak_true_angular_speed,
            pose.peak_estimator_angular_speed / pose.peak_true_angular_speed);
  EXPECT_GT(r.max_patient_speed_estimate, 0.5 * r.peak_true_speed);
  EXPECT_LT(r.max_patient_speed_estimate, r.peak_true_speed);
  EXPECT_LT(r.max_patient_angular_speed_estimate, r.peak_true_angular_speed);
}

TEST(SimClosedLoop, AdmittanceOnlyNeitherFollowsTheRotationNorKeepsUp) {
  // Scheme a reacts to contact only: the file is narrower than the canal
  // entrance, so the jaw's 5 deg sinusoids are not followed, and the
  // translation lags far beyond S3 (scheme c on the same run follows both:
  // HybridSchemeTracksTheToothInTheCanalWithinS3, under 1 deg and 2 mm RMS).
  SimRunConfig cfg;
  cfg.duration = 60.0;
  cfg.canal = dentibot::sim::findCanalModel("B3");
  cfg.scheme = dentibot::control::ControlScheme::kAdmittanceOnly;
  const SimRunResult a = runSimulation(cfg);
  EXPECT_EQ(a.verdict, Verdict::kOk) << toString(a.reason);
  // The patient's rotation alone: three 5 deg sinusoids, RMS about 5 deg.
  EXPECT_GT(a.rms_rotation_error, dentibot::control::degToRad(3.0));
  EXPECT_GT(a.rms_translation_error, 2e-3);
}

TEST(SimClosedLoop, SchemesWithoutThePtmIgnoreItsFaults) {
  // (a) and (b) run without the PTM: an open pot neither steers nor stops them.
  SimRunConfig cfg;
  cfg.duration = 6.0;
  cfg.scheme = dentibot::control::ControlScheme::kAdmittanceFlexibility;
  cfg.open_pot_at = 3.0;
  cfg.open_pot_channel = 2;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
}

TEST(SimClosedLoop, AdmittanceFollowsTheLinearPlatform) {
  // SPEC 11.1: the platform ramps at 13.3 mm/s for 10 s with the file 6 mm
  // deep in the straight hole L1; the robot follows through the admittance
  // with the published compensator. It travels the platform's 133 mm and
  // stays within a few mm of it; without the contact it would not move.
  SimRunConfig cfg;
  cfg.scenario = Scenario::kLinearRamp;
  cfg.scheme = dentibot::control::ControlScheme::kAdmittanceFlexibility;
  cfg.patient_speed = 13.3e-3;
  cfg.duration = 15.0;
  cfg.canal = dentibot::sim::findCanalModel("L1");
  cfg.insertion_depth = 6e-3;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_LT(r.max_translation_error, 5e-3);
  EXPECT_GT(r.max_abs_wrench[0], 0.1);  // the platform pushed the file
  cfg.canal = nullptr;                   // free air: nothing pushes, the arm stays
  const SimRunResult free_air = runSimulation(cfg);
  EXPECT_NEAR(free_air.max_translation_error, 133e-3, 1e-3);
}

TEST(SimClosedLoop, ARobotErrorFreezesTheController) {
  // The Meca500 reports a motion error on its control port: the driver
  // sees it in the reply stream, the supervisor freezes, the arm is at rest.
  SimRunConfig cfg;
  cfg.duration = 5.0;
  cfg.arm_error_at = 2.0;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kFreeze);
  EXPECT_EQ(r.reason, FreezeReason::kArmError);
  EXPECT_GE(r.freeze_time, 2.0);
  EXPECT_LE(r.freeze_time, 2.0 + 0.0201);
  EXPECT_LT(r.max_joint_speed_after_freeze, 1e-6);
}

TEST(SimClosedLoop, SupervisorFreezesOnAPatientFasterThanS3) {
  // Random jaw motion with a speed bound of 6 mm/s (it reaches about
  // 3.7 mm/s, beyond S3's 2.5 mm/s), realistic sensors: the pose
  // estimator's speed, less its uncertainty, crosses the limit and the
  // controller freezes; bounded by 2 mm/s the same run does not.
  SimRunConfig cfg;
  cfg.scenario = Scenario::kRandom;
  cfg.duration = 60.0;
  cfg.patient_speed = 6e-3;
  const SimRunResult fast = runSimulation(cfg);
  EXPECT_EQ(fast.verdict, Verdict::kFreeze);
  EXPECT_EQ(fast.reason, FreezeReason::kPatientTooFast) << toString(fast.reason);
  EXPECT_LT(fast.max_joint_speed_after_freeze, 1e-6);
  cfg.patient_speed = 2e-3;
  const SimRunResult slow = runSimulation(cfg);
  EXPECT_EQ(slow.verdict, Verdict::kOk) << toString(slow.reason);
  EXPECT_LT(slow.max_patient_speed_estimate, 2.5e-3);
}

TEST(SimClosedLoop, AJerkOfTheJawFreezesAndTheArmStops) {
  // The fault campaign's patient jerk: at 3 s the jaw adds 10 mm/s along x
  // of the platform for 0.5 s, the file in free air on the alignment
  // circle. S3 freezes within the jerk, before the jaw has moved the 5 mm
  // it goes (docs/pose-estimator.md: 60-220 ms in the campaign), and the arm
  // is at rest from the next tick on. Without the jerk the run stays OK.
  SimRunConfig cfg;
  cfg.duration = 5.0;
  cfg.k_f = 0.0;
  const SimRunResult calm = runSimulation(cfg);
  EXPECT_EQ(calm.verdict, Verdict::kOk) << toString(calm.reason);
  cfg.fault = {FaultClass::kPatientJerk, 3.0, 0};
  const SimRunResult r = runSimulation(cfg);
  ASSERT_EQ(r.verdict, Verdict::kFreeze);
  EXPECT_EQ(r.reason, FreezeReason::kPatientTooFast) << toString(r.reason);
  EXPECT_GT(r.freeze_time, 3.0);
  EXPECT_LT(r.freeze_time, 3.0 + 0.3);
  EXPECT_LT(r.max_joint_speed_after_freeze, 1e-6);
}

namespace {

// The fault campaign's static-A1 scenario: the file 4 mm deep in the
// SPEC-sized A1, the patient still, scheme (c) with k_f = 0.
SimRunConfig staticA1(std::uint32_t seed, FaultInjection fault) {
  SimRunConfig c;
  c.k_f = 0.0;
  c.seed = seed;
  c.canal = dentibot::sim::findCanalModel("A1");
  c.insertion_depth = 4e-3;
  c.scenario = Scenario::kStatic;
  c.fault = fault;
  c.duration = fault.at + 1.5;
  return c;
}

}  // namespace

TEST(SimClosedLoop, TheHeldFileDoesNotWalkIntoTheCanal) {
  // `dentibot-experiments faults --seed 1`, fault 99's rig with no fault:
  // the file 4 mm deep in A1, the patient still. The PD loop's motion on
  // the PTM's noise drags the file along the wall, and each drag towards
  // the apex came back from the wall's friction as a pull the published z
  // admittance kept as depth: 3.5 mm deeper in 5.4 s, where the wedged file
  // passed S2 (4.08 N) and froze the run. With the apical hold the file
  // goes no deeper than it was placed. Found, and kept, on the plant whose
  // lateral wall friction reaches the handpiece rigidly: carried by the feed
  // chain the drag is softer, and the published loop's run no longer passes
  // S2 here.
  SimRunConfig c = staticA1(100, FaultInjection{});
  c.duration = 7.5;
  c.side_friction_in_chain = false;
  c.apical_hold = false;
  const SimRunResult published = runSimulation(c);
  EXPECT_EQ(published.verdict, Verdict::kFreeze);
  EXPECT_TRUE(s2ExceededInTruth(published));
  c.apical_hold = true;
  const SimRunResult held = runSimulation(c);
  EXPECT_EQ(held.verdict, Verdict::kOk) << toString(held.reason);
  EXPECT_FALSE(s2ExceededInTruth(held));
  EXPECT_LT(held.max_apical_force, 1.0);
}

TEST(SimClosedLoop, AFeedStopsWhereTheFileIsAsTheDriveReverses) {
  // The pre-clinical A2 at seed 2: at 126.52 s the dentist signals the apex,
  // the procedure disengages and the drive reverses. The P loop trailed the
  // feed, so the published loop went on driving the file into the narrow
  // canal (1.3-2.0 mm/s) while the spin passed through zero, where the
  // wall's friction turns from the file's rotation to its feed: the apical
  // force jumped from 0.7 N to the 3.9 N limit within 20 ms and froze the
  // treatment. Stopped where the file is, the feed leaves nothing to close.
  // Kept on the rig it was found on: the lateral friction reaching the
  // handpiece rigidly and the Reverse on the torque threshold alone.
  SimRunConfig cfg = preclinicalProcedure("A2");
  cfg.seed = 2;
  cfg.duration = 130.0;
  cfg.side_friction_in_chain = false;
  cfg.torque_prediction_horizon = 0.0;
  cfg.stop_feed_at_file = false;
  const SimRunResult published = runSimulation(cfg);
  ASSERT_EQ(published.verdict, Verdict::kFreeze) << toString(published.reason);
  EXPECT_EQ(published.reason, FreezeReason::kApicalForceLimit) << toString(published.reason);
  EXPECT_NEAR(published.freeze_time, 126.54, 0.05);
  bool from_disengage = false;
  for (int i = 0; i < published.timeline_count; ++i) {
    const auto& c = published.timeline[static_cast<std::size_t>(i)];
    if (c.to == dentibot::fsm::ProcedureState::kFrozen) from_disengage = c.from == dentibot::fsm::ProcedureState::kDisengage;
  }
  EXPECT_TRUE(from_disengage);
  cfg.stop_feed_at_file = true;
  const SimRunResult stopped = runSimulation(cfg);
  EXPECT_EQ(stopped.verdict, Verdict::kOk) << toString(stopped.reason) << " at " << stopped.freeze_time << " s";
  EXPECT_LT(stopped.max_apical_force, 3.9);
}

TEST(SimClosedLoop, TheFeedChainCarryingTheBentFilesFrictionTakesAwayTheApicalSpike) {
  // docs/file-model.md, "One chain for both wall forces". A4 at seed 5: with
  // the bent file's wall friction reaching the handpiece rigidly, the
  // apical force spikes as the file's spin and feed change and the treatment
  // freezes on S2's limit; carried by the feed chain, as the cutting
  // engagement's friction is, it stays below the supervisor's HRC margin.
  // The Reverse on the torque threshold alone in both, as the spike was
  // found (docs/obstruction.md has the two options together).
  SimRunConfig cfg = preclinicalProcedure("A4");
  cfg.seed = 5;
  cfg.duration = 600.0;
  cfg.torque_prediction_horizon = 0.0;
  cfg.side_friction_in_chain = false;
  const SimRunResult rigid = runSimulation(cfg);
  ASSERT_EQ(rigid.verdict, Verdict::kFreeze);
  EXPECT_EQ(rigid.reason, FreezeReason::kApicalForceLimit) << toString(rigid.reason);
  cfg.side_friction_in_chain = true;
  const SimRunResult chain = runSimulation(cfg);
  EXPECT_EQ(chain.verdict, Verdict::kOk) << toString(chain.reason) << " at " << chain.freeze_time << " s";
  EXPECT_LT(chain.max_apical_force, 3.0);
  EXPECT_FALSE(chain.file_fractured);
}

TEST(SimClosedLoop, AFileOnALedgeFreezesWithTheLedgeCheck) {
  // docs/fracture.md, "Ledges". A4 at seed 15: S1 presses its tip sideways
  // into the wall long enough for a ledge (121.71 s, the step 10.48 mm deep,
  // short of the 11.52 mm the dentist signals the apex at). The file shapes
  // what it reaches above the step and then rests on it, pushed back with
  // nothing to cut. Without the check it goes on pressing the step until
  // the run's end, never at its working length; with it (the default) the
  // supervisor freezes on `ledge` after the ledge and before S2.
  SimRunConfig cfg = preclinicalProcedure("A4");
  cfg.seed = 15;
  cfg.duration = 600.0;
  cfg.ledge_check = false;
  const SimRunResult off = runSimulation(cfg);
  ASSERT_TRUE(off.ledge);
  EXPECT_NE(off.verdict, Verdict::kFreeze) << toString(off.reason);
  EXPECT_EQ(off.final_state, dentibot::fsm::ProcedureState::kCleaningShaping);
  EXPECT_LT(off.apex_signals, 2);
  cfg.ledge_check = true;
  const SimRunResult on = runSimulation(cfg);
  ASSERT_TRUE(on.ledge);
  EXPECT_NEAR(on.ledge_time, off.ledge_time, 1e-9);  // the same run up to the ledge
  ASSERT_EQ(on.verdict, Verdict::kFreeze);
  EXPECT_EQ(on.reason, FreezeReason::kLedge) << toString(on.reason);
  EXPECT_GT(on.freeze_time, on.ledge_time);
  EXPECT_LT(on.freeze_time - on.ledge_time, 60.0);
  EXPECT_EQ(on.final_state, dentibot::fsm::ProcedureState::kFrozen);
  EXPECT_LT(on.max_apical_force, 3.9);
  EXPECT_LE(on.max_apical_force, off.max_apical_force);
  EXPECT_FALSE(on.file_fractured);
}

TEST(SimClosedLoop, TheEstimatorInTheLoopTracksTheCanalBetterAndItselfWorse) {
  // docs/pose-estimator.md, "The estimator in the position loop". A4 at
  // seed 4: following the alpha-beta tracker the tip presses sideways into
  // the wall long enough for a ledge (113.70 s, in S1); following the Kalman
  // estimator, whose tooth pose is nearer the truth, it does not. On the rig
  // it was found on: the lateral friction reaching the handpiece rigidly and
  // the Reverse on the torque threshold alone.
  SimRunConfig cfg = preclinicalProcedure("A4");
  cfg.seed = 4;
  cfg.duration = 600.0;
  cfg.side_friction_in_chain = false;
  cfg.torque_prediction_horizon = 0.0;
  const SimRunResult tracker = runSimulation(cfg);
  EXPECT_TRUE(tracker.ledge);
  cfg.loop_on_estimator = true;
  const SimRunResult estimator = runSimulation(cfg);
  EXPECT_FALSE(estimator.ledge);
  EXPECT_EQ(estimator.verdict, Verdict::kOk) << toString(estimator.reason);
  EXPECT_LT(estimator.rms_path_offset, tracker.rms_path_offset);
  // In free air the same loop makes the estimator's own error grow: the arm
  // now moves on the estimate and across the strings' 0.2 mm steps. Read as
  // the PTM's pose the steps come back into the estimate as the jaw's
  // motion and the error more than doubles; read as their cells (the
  // default) they mostly do not.
  SimRunConfig air;
  air.scenario = dentibot::firmware::Scenario::kAlignmentCircle;
  air.k_f = 0.0;
  air.patient_speed = 1.5e-3;
  air.duration = 60.0;
  air.seed = 3;
  air.pose_estimator.measurement = dentibot::control::StringMeasurement::kPtmPose;
  const SimRunResult on_tracker = runSimulation(air);
  air.loop_on_estimator = true;
  const SimRunResult on_estimator = runSimulation(air);
  air.pose_estimator.measurement = dentibot::control::StringMeasurement::kStringCells;
  const SimRunResult cells_on_estimator = runSimulation(air);
  air.loop_on_estimator = false;
  const SimRunResult cells_on_tracker = runSimulation(air);
  std::printf("estimator error, loop on the tracker / on the estimator: PTM pose %.3f / %.3f mm, cells %.3f / %.3f mm\n",
              on_tracker.estimator_error.rms_translation * 1e3, on_estimator.estimator_error.rms_translation * 1e3,
              cells_on_tracker.estimator_error.rms_translation * 1e3,
              cells_on_estimator.estimator_error.rms_translation * 1e3);
  EXPECT_GT(on_estimator.estimator_error.rms_translation, 2.0 * on_tracker.estimator_error.rms_translation);
  EXPECT_LT(cells_on_estimator.estimator_error.rms_translation, 0.7 * on_estimator.estimator_error.rms_translation);
  EXPECT_LT(cells_on_estimator.estimator_error.rms_translation,
            1.5 * cells_on_tracker.estimator_error.rms_translation);
}

TEST(SimClosedLoop, AFrozenArmYieldsToTheJawMovingOnAgainstTheFile) {
  // The file 6 mm deep in A1 (the alignment experiment's depth, where it
  // fills the canal), seed 2: at 4 s the jaw jerks at 10 mm/s along z of
  // the platform for 0.5 s. The supervisor freezes 90 ms into it; the jaw
  // goes on for 410 ms against the halted file. A halted arm let the true
  // apical force reach 8.66 N; yielding, the arm keeps it at 3.32 N, below
  // S2's 3.9 N (docs/freeze-yield.md). On the plant whose lateral friction
  // reaches the handpiece rigidly, where the halted arm's force is largest.
  SimRunConfig c = staticA1(2, {FaultClass::kPatientJerk, 4.0, 2});
  c.insertion_depth = 6e-3;
  c.side_friction_in_chain = false;
  const SimRunResult yielding = runSimulation(c);
  ASSERT_EQ(yielding.verdict, Verdict::kFreeze);
  EXPECT_LT(yielding.max_apical_force, 3.9);
  EXPECT_FALSE(s2ExceededInTruth(yielding));
  c.freeze_yield = false;
  const SimRunResult held = runSimulation(c);
  ASSERT_EQ(held.verdict, Verdict::kFreeze);
  EXPECT_EQ(held.freeze_time, yielding.freeze_time);
  EXPECT_GT(held.max_apical_force, 2.0 * 3.9);
}

TEST(SimClosedLoop, AFreezeStopsTheArmBeforeItYields) {
  // `dentibot-experiments faults --seed 2 --string-measurement pose`, fault
  // 352: a stuck pot sends the arm chasing a phantom jaw at 20 mm/s until
  // the consistency check freezes it. The yield must start from rest:
  // carried through the command's rate limit instead, the interrupted
  // motion went on for 70 ms and drove the file into the wall to 7.95 N.
  // With the strings read as their cells (the default) S3 sees the phantom
  // jaw turn too fast and freezes first; the force stays as low.
  SimRunConfig c = staticA1(2 + 352, {FaultClass::kPotStuck, 4.612, 2});
  c.pose_estimator.measurement = dentibot::control::StringMeasurement::kPtmPose;
  const SimRunResult r = runSimulation(c);
  ASSERT_EQ(r.verdict, Verdict::kFreeze);
  EXPECT_EQ(r.reason, FreezeReason::kPtmInconsistent) << toString(r.reason);
  EXPECT_LT(r.max_apical_force, 3.9);
  c.pose_estimator.measurement = dentibot::control::StringMeasurement::kStringCells;
  const SimRunResult cells = runSimulation(c);
  ASSERT_EQ(cells.verdict, Verdict::kFreeze);
  EXPECT_EQ(cells.reason, FreezeReason::kPatientTurningTooFast) << toString(cells.reason);
  EXPECT_LT(cells.freeze_time, r.freeze_time);
  EXPECT_LT(cells.max_apical_force, 3.9);
}

TEST(SimClosedLoop, S3LetsThePublishedMotionThrough) {
  // The README's main job at seed 9 (A1, SX, S1, S2, the jaw on the circle
  // at a mean of 2.5 mm/s): the tooth's true speed peaks above 2.5 mm/s.
  // The run ends OK, and the speeds S3 judged stay below the tolerated
  // limit and the true peak. Taken without the tolerance, S3 froze this run
  // at 49.2 s while it was judged in HRC too: the procedure was back in
  // Idle, the arm moving fast in the dentist's hand
  // (TheArmInTheDentistsHandIsNotFrozenOnThePatientsSpeed). Judged only
  // while the loop tracks the tooth, the run ends OK without it as well.
  SimRunConfig cfg = preclinicalProcedure("A1");
  cfg.duration = 600.0;
  cfg.seed = 9;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_GT(r.peak_true_speed, 2.5e-3);
  EXPECT_LT(r.max_patient_speed_estimate, 2.75e-3);
  EXPECT_LT(r.max_patient_speed_estimate, r.peak_true_speed);
  cfg.patient_speed_tolerance = 0.0;
  const SimRunResult strict = runSimulation(cfg);
  EXPECT_EQ(strict.verdict, Verdict::kOk) << toString(strict.reason) << " at " << strict.freeze_time << " s";
  EXPECT_LT(strict.max_patient_speed_estimate, 2.5e-3);
}

TEST(SimClosedLoop, TheArmInTheDentistsHandIsNotFrozenOnThePatientsSpeed) {
  // The pre-clinical B4 at seed 6: at 157.12 s the arm has pulled the file
  // out at 30 mm/s and the procedure is back in Idle, the arm in HRC; the
  // simulated dentist's hand pulls it back and HRC drives it at 25 mm/s.
  // The estimator reads part of that motion as the jaw's (its speed bound
  // 2.77 mm/s, the jaw's true speed below 2.65 mm/s), and S3, judged in
  // HRC too, froze the run at 157.29 s. The arm in HRC does not track the
  // tooth, so S3 does not freeze it; the automated states around it are
  // judged, and stay within the tolerated limit.
  SimRunConfig cfg = preclinicalProcedure("B4");
  cfg.seed = 6;
  cfg.duration = 165.0;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason) << " at " << r.freeze_time << " s";
  EXPECT_LT(r.peak_true_speed, 2.75e-3);
  EXPECT_GT(r.max_patient_speed_estimate, 1.0e-3);  // judged while tracking
  EXPECT_LT(r.max_patient_speed_estimate, 2.75e-3);
}

TEST(SimClosedLoop, ProcedureInsertsAtTheBoundedFeedInFreeAir) {
  // The procedure with nothing to touch: the dentist starts at 0.5 s, the
  // state machine asks 0.4 N along the file, nothing pushes back, so the
  // admittance advances the file at the 1 mm/s feed bound (not the 16 mm/s
  // the z admittance alone would give); no contact, so it stays in
  // Insertion, and the file does not turn.
  SimRunConfig cfg;
  cfg.procedure = true;
  cfg.scenario = Scenario::kStatic;
  cfg.sensors = SensorRealism::kIdeal;
  cfg.duration = 6.0;
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  ASSERT_EQ(r.timeline_count, 1);
  EXPECT_EQ(r.timeline[0].transition, dentibot::fsm::Transition::kStart);
  EXPECT_NEAR(r.timeline[0].t, 0.5, 0.051);
  EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kInsertion);
  // 5.5 s at 1 mm/s at most, less the inner loop's lag (v / k_p = 0.2 mm).
  EXPECT_LE(r.max_translation_error, 5.5e-3 + 1e-4);
  EXPECT_GE(r.max_translation_error, 5.0e-3);
}

TEST(SimClosedLoop, ProcedureIdleHoldsTheArmUntilStart) {
  // Idle is HRC: admittance only; with nobody pushing, the arm holds still
  // while the patient does.
  SimRunConfig cfg;
  cfg.procedure = true;
  cfg.scenario = Scenario::kStatic;
  cfg.duration = 3.0;
  cfg.dentist.start_at = 100.0;  // never within the run
  const SimRunResult r = runSimulation(cfg);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_EQ(r.timeline_count, 0);
  EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kIdle);
  EXPECT_LT(r.max_translation_error, 0.05e-3);
}

TEST(SimClosedLoop, ProcedureRoundOnTheAcrylicCanal) {
  // The first round of the README's main job: canal A1, the S1 file, the
  // patient on the circle at 2.5 mm/s, k_f = 0 (docs/procedure.md): one whole round, the file
  // intact and the apical force inside S2, the apex warning before the apex.
  SimRunConfig cfg = acrylicProcedure("S1");
  cfg.duration = 60.0;
  const SimRunResult r = runSimulation(cfg);
  using dentibot::fsm::Transition;
  ASSERT_EQ(r.timeline_count, 4);
  const Transition want[] = {Transition::kStart, Transition::kContactForce, Transition::kApexReached,
                             Transition::kDisengaged};
  for (int k = 0; k < 4; ++k) EXPECT_EQ(r.timeline[static_cast<std::size_t>(k)].transition, want[k]) << k;
  EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kIdle);
  EXPECT_GE(r.treatment_ended_at, r.timeline[3].t);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_FALSE(r.file_fractured);
  EXPECT_FALSE(r.ledge);
  EXPECT_LT(r.max_apical_force, 3.9);
  EXPECT_GT(r.first_apex_warning, r.timeline[1].t);
  EXPECT_LT(r.first_apex_warning, r.timeline[2].t);
  EXPECT_GT(r.max_true_depth, cfg.canal->length_mm * 1e-3 - 1e-3);  // the tip got to the working length
  // S3 across the canal's path: the file axis stays within 2 mm of the
  // entrance while the patient moves. Against the start pose the error is
  // the insertion itself (about 11 mm), which says nothing of alignment.
  ASSERT_TRUE(r.path_alignment);
  EXPECT_LT(r.max_path_offset, 2e-3);
  EXPECT_GT(r.max_translation_error, 9e-3);
}

// The procedure's alignment measure by hand: a straight canal whose path
// leaves its entrance point (0.5, 0, 0) mm at a slope of 0.1 in x.
TEST(SimPathAlignment, OffsetAndTiltOfTheFileAxisAtTheEntrance) {
  using namespace dentibot::control;
  CanalModel canal;
  canal.length_mm = 10.0;
  canal.g[5] = 0.1;  // x(z) = 0.1 z + 0.5 (mm)
  canal.g[6] = 0.5;
  const Vec3 c0(0.5e-3, 0.0, 0.0);
  const Vec3 t0 = Vec3(0.1, 0.0, 1.0).normalized();
  // A frame whose z is the tangent.
  const Vec3 x0 = Vec3::UnitY().cross(t0).normalized();
  Mat3 R;
  R.col(0) = x0;
  R.col(1) = t0.cross(x0);
  R.col(2) = t0;
  // Coaxial, its origin 7 mm above the entrance: no offset, no tilt.
  PathAlignment a = pathAlignment(canal, Transform::fromParts(R, c0 - 7e-3 * t0));
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.offset, 0.0, 1e-12);
  EXPECT_NEAR(a.tilt, 0.0, 1e-9);
  // Parallel, 1 mm off along y: 1 mm, no tilt, wherever the origin is along the axis.
  a = pathAlignment(canal, Transform::fromParts(R, c0 + Vec3(0.0, 1e-3, 0.0) + 3e-3 * t0));
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.offset, 1e-3, 1e-12);
  EXPECT_NEAR(a.tilt, 0.0, 1e-9);
  // Through the entrance point, turned 5 degrees about y: no offset, 5 degrees.
  const Mat3 R5 = rotY(degToRad(5.0)) * R;
  a = pathAlignment(canal, Transform::fromParts(R5, c0 - 7e-3 * R5.col(2)));
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.offset, 0.0, 1e-12);
  EXPECT_NEAR(radToDeg(a.tilt), 5.0, 1e-9);
  // Pointing away from the canal, or across it: no crossing to measure.
  EXPECT_FALSE(pathAlignment(canal, Transform::fromParts(rotY(kPi) * R, c0)).valid);
  EXPECT_FALSE(pathAlignment(canal, Transform::fromParts(rotY(degToRad(70.0)) * R, c0)).valid);
}

TEST(SimClosedLoop, ProcedureFlushAndReturnToThePreviousDepth) {
  // The SX round on A1 (about 14 s of Cleaning & Shaping to two thirds of
  // the canal length) with a dentist who irrigates after each 4 s of it:
  // flush needed -> Disengage -> Idle, irrigation, start again with the same
  // file; the insertion ends on the wall again (contact force) or at the
  // previous round's depth, and the round reaches its working length.
  SimRunConfig cfg = acrylicProcedure("SX");
  cfg.duration = 120.0;
  cfg.dentist.flush_every = 4.0;
  const SimRunResult r = runSimulation(cfg);
  using dentibot::fsm::Transition;
  std::string seen;
  for (int k = 0; k < r.timeline_count; ++k) {
    seen += std::string(toString(r.timeline[static_cast<std::size_t>(k)].transition)) + " ";
  }
  std::printf("%s\n", seen.c_str());
  ASSERT_GE(r.timeline_count, 8) << seen;
  const Transition want[] = {Transition::kStart, Transition::kContactForce, Transition::kFlushNeeded,
                             Transition::kDisengaged, Transition::kStart};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(r.timeline[static_cast<std::size_t>(k)].transition, want[k]) << k << ": " << seen;
  const Transition again = r.timeline[5].transition;
  EXPECT_TRUE(again == Transition::kContactForce || again == Transition::kPreviousDepth) << seen;
  EXPECT_EQ(r.timeline[static_cast<std::size_t>(r.timeline_count - 2)].transition, Transition::kApexReached) << seen;
  EXPECT_EQ(r.timeline[static_cast<std::size_t>(r.timeline_count - 1)].transition, Transition::kDisengaged) << seen;
  EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kIdle);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_FALSE(r.file_fractured);
  // The restart waited for the irrigation.
  EXPECT_GE(r.timeline[4].t - r.timeline[3].t, cfg.dentist.flush_time);
}

TEST(SimClosedLoop, ProcedureTreatmentWithReverseEvents) {
  // Canal B4 with the published sequence SX, S1, S2, F1, F2, F3, the patient
  // on the circle at 2.5 mm/s, seed 1. Every round reaches its working
  // length and comes back to Idle; the last round cuts hard enough to
  // Reverse and goes on to the apex after it; no override, the file intact,
  // the true apical force inside S2.
  SimRunConfig cfg = preclinicalProcedure("B4");
  cfg.duration = 300.0;
  const SimRunResult r = runSimulation(cfg);
  using dentibot::fsm::Transition;
  std::string seen;
  int apex = 0, disengaged = 0, reverse_then_shaping = 0, reverses_before_last_apex = 0;
  bool in_reverse = false;
  for (int k = 0; k < r.timeline_count; ++k) {
    const Transition t = r.timeline[static_cast<std::size_t>(k)].transition;
    seen += std::string(toString(t)) + " ";
    if (t == Transition::kApexReached) ++apex;
    if (t == Transition::kDisengaged) ++disengaged;
    if (t == Transition::kTorqueOverLimit) {
      in_reverse = true;
      if (apex == 5) ++reverses_before_last_apex;
    }
    if (t == Transition::kReverseDone && in_reverse) {
      ++reverse_then_shaping;
      in_reverse = false;
    }
    EXPECT_NE(t, Transition::kHrcBySupervisor) << seen;
    EXPECT_NE(t, Transition::kHrcTorqueAgain) << seen;
    EXPECT_NE(t, Transition::kFreeze) << seen;
  }
  std::printf("%s\n", seen.c_str());
  EXPECT_EQ(apex, 6) << seen;
  EXPECT_EQ(disengaged, 6) << seen;
  EXPECT_GE(reverses_before_last_apex, 1) << seen;
  EXPECT_EQ(reverse_then_shaping, r.reverse_events) << seen;
  EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kIdle);
  EXPECT_GE(r.treatment_ended_at, 0.0);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  EXPECT_FALSE(r.file_fractured);
  EXPECT_FALSE(r.ledge);
  EXPECT_LT(r.max_apical_force, 3.9);
  EXPECT_GT(r.canal_volume_after, r.canal_volume_before);
}

namespace {
// The obstruction of docs/obstruction.md: the procedure with the F1 file
// started 7 mm deep in A1, the patient still, an obstruction armed at `at`
// whose torque rises at `rate` (N*m/s = mN*m per ms) once the file turns
// forward into it.
SimRunConfig obstruction(double rate, double at, double prediction_horizon = -1.0) {
  SimRunConfig c = acrylicProcedure("F1");
  c.insertion_depth = 7e-3;
  c.scenario = Scenario::kStatic;
  c.fault = {FaultClass::kCanalObstruction, at, 0, rate};
  c.duration = at + 3.0;
  c.torque_prediction_horizon = prediction_horizon;
  return c;
}
}  // namespace

TEST(SimClosedLoop, AnObstructionUpToTheDerivedBoundStaysBelowS2) {
  // 0.12 mN*m per ms is the fastest ramp the torque threshold's Reverse
  // stops below 12 mN*m: 4 mN*m of room over the 33 ms from the torque
  // passing 8 mN*m to the file letting go (docs/obstruction.md). The plant's
  // truth at every 1 ms step, three injection times.
  for (const double at : {1.3, 2.2, 3.4}) {
    const SimRunResult r = runSimulation(obstruction(0.12, at));
    ASSERT_GE(r.fault_onset, 0.0) << at;
    ASSERT_GE(r.obstruction_released_at, 0.0) << at;
    EXPECT_LT(r.max_true_axial_torque, 12e-3) << at;
    EXPECT_LT(r.max_apical_force, 3.9) << at;
    EXPECT_GE(r.reverse_events, 1) << at;
  }
}

TEST(SimClosedLoop, ATorqueOverrideTurnsTheFileBackAsReverseDoes) {
  // 0.3 mN*m per ms, beyond the bound: the torque passes the supervisor's
  // 10 mN*m while the Reverse is still taking the forward speed off. The
  // override keeps the file turning back, so it lets go 13 ms (the drive's
  // lag from +150 to -250 rpm) after the first reaction, not after the
  // slower stop from the speed it had (about 80 ms under the drive's lag).
  for (const double at : {1.3, 2.2, 3.4}) {
    const SimRunResult r = runSimulation(obstruction(0.30, at));
    ASSERT_GE(r.fault_onset, 0.0) << at;
    const double reaction = firstSafeReaction(r, r.fault_onset).t;
    ASSERT_GE(reaction, 0.0) << at;
    ASSERT_GE(r.obstruction_released_at, 0.0) << at;
    EXPECT_LE(r.obstruction_released_at - reaction, 0.02) << at;
    EXPECT_LT(r.max_true_axial_torque, 17.5e-3) << at;  // 8 + 0.3 * 33 = 17.9 at most, less from the first tick
  }
}

TEST(SimClosedLoop, ThePredictiveReverseStopsFasterRampsBelowS2) {
  // With the predictive trigger at 35 ms a 0.25 mN*m per ms ramp, twice the
  // threshold's bound, stays below 12 mN*m.
  for (const double at : {1.3, 2.2, 3.4}) {
    const SimRunResult r = runSimulation(obstruction(0.25, at, 0.035));
    ASSERT_GE(r.fault_onset, 0.0) << at;
    EXPECT_LT(r.max_true_axial_torque, 12e-3) << at;
    EXPECT_GE(r.reverse_events, 1) << at;
  }
}

namespace {
// The procedure of the obstruction runs with a fatigue fracture instead:
// the file breaks the first time after `at` that it cuts forward under
// more than fractureLoad(channel).
SimRunConfig fracture(int channel, double at) {
  SimRunConfig c = obstruction(0.0, at);
  c.fault = {FaultClass::kFileFracture, at, channel};
  return c;
}
}  // namespace

TEST(SimClosedLoop, AnInjectedLedgeFreezesOnceTheFileHasShapedWhatItReachesAboveIt) {
  // docs/fracture.md, "Ledges". The obstruction runs' procedure (F1 from
  // 7 mm deep in A1, the patient still) with a ledge formed under the
  // turning file instead: its tip rests on the step while the flutes above
  // still cut, so the wall turns it as hard as it holds it and the check
  // waits; once they have shaped what they reach, the push goes into the
  // step alone and the supervisor freezes on `ledge`. Never past S2
  // meanwhile; the same procedure without the ledge runs on without a FREEZE.
  for (const double at : {1.3, 2.2, 3.4}) {
    SimRunConfig c = obstruction(0.0, at);
    c.fault = {};
    c.ledge_at = at;
    c.duration = 90.0;
    const SimRunResult r = runSimulation(c);
    ASSERT_TRUE(r.ledge) << at;
    EXPECT_GE(r.ledge_time, at) << at;
    ASSERT_EQ(r.verdict, Verdict::kFreeze) << at;
    EXPECT_EQ(r.reason, FreezeReason::kLedge) << at << " " << toString(r.reason);
    EXPECT_GT(r.freeze_time, r.ledge_time) << at;
    EXPECT_GE(r.first_non_ok, r.ledge_time) << at;
    EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kFrozen) << at;
    EXPECT_LT(r.max_apical_force, 3.9) << at;
    EXPECT_LT(r.max_true_axial_torque, 12e-3) << at;
  }
  SimRunConfig c = obstruction(0.0, 1.3);
  c.fault = {};
  c.duration = 90.0;
  const SimRunResult r = runSimulation(c);
  EXPECT_FALSE(r.ledge);
  EXPECT_NE(r.verdict, Verdict::kFreeze) << toString(r.reason);
}

TEST(SimClosedLoop, AFileBrokenUnderLoadFreezesWithinTwoTicks) {
  // The supervisor's fracture check (docs/fracture.md). Loads of 2.5
  // and 3 mN*m (channels 4 and 5): the torque and the push
  // collapse from one sample to the next; the supervisor's fracture check
  // freezes at the first or second tick after the break (the sample it
  // needs is up to a tick old), the file is stopped and nothing left OK
  // before the break.
  for (const int channel : {4, 5}) {
    for (const double at : {1.3, 2.2, 3.4}) {
      const SimRunResult r = runSimulation(fracture(channel, at));
      ASSERT_GE(r.fault_onset, 0.0) << channel << " " << at;
      EXPECT_TRUE(r.file_fractured);
      EXPECT_GE(r.first_non_ok, r.fault_onset) << channel << " " << at;
      EXPECT_EQ(r.first_non_ok_reason, FreezeReason::kFileFracture) << channel << " " << at;
      EXPECT_LE(r.first_non_ok - r.fault_onset, 0.0201) << channel << " " << at;
      EXPECT_EQ(r.final_state, dentibot::fsm::ProcedureState::kFrozen);
      EXPECT_LT(r.max_true_axial_torque, 12e-3);
    }
  }
  // The same procedure without the fault cuts on without a FREEZE.
  SimRunConfig c = fracture(0, 1.3);
  c.fault = {};
  const SimRunResult r = runSimulation(c);
  EXPECT_NE(r.verdict, Verdict::kFreeze) << toString(r.reason);
}

TEST(SimClosedLoop, AWholeFileThatLetsGoNearTheWorkingLengthDoesNotFreeze) {
  // docs/fracture.md. The soak's treatment #209 (A4 on the circle at 1.99
  // mm/s): at 163.75 s S2, 10.7 mm deep, cut loaded for three ticks (1.14
  // to 1.29 mN*m, a push of 0.54 to 0.58 N) and then read nothing, the file
  // whole, as a broken one would. A fracture check that takes a file as
  // loaded from 1 mN*m freezes it there; the default's 1.5 mN*m lets it
  // finish.
  SimRunConfig cfg = preclinicalProcedure("A4");
  cfg.scenario = Scenario::kAlignmentCircle;
  cfg.patient_speed = 1.99e-3;
  cfg.seed = 327746845;
  cfg.duration = 900.0;
  cfg.file_fracture_check = true;  // the default
  const SimRunResult r = runSimulation(cfg);
  EXPECT_FALSE(r.file_fractured);
  EXPECT_NE(r.verdict, Verdict::kFreeze) << toString(r.reason);
  EXPECT_GT(r.treatment_ended_at, 163.75);
  std::printf("A4, the soak's #209: treatment ended at %.2f s, max apical force %.3f N\n", r.treatment_ended_at,
              r.max_apical_force);
  cfg.fracture_loaded_torque = 1e-3;
  const SimRunResult one = runSimulation(cfg);
  EXPECT_FALSE(one.file_fractured);
  ASSERT_EQ(one.verdict, Verdict::kFreeze);
  EXPECT_EQ(one.reason, FreezeReason::kFileFracture) << toString(one.reason);
  EXPECT_NEAR(one.freeze_time, 163.75, 0.005);
}

TEST(SimClosedLoop, AStuckStringFreezesOnThePtmsInconsistency) {
  // The file in free air on the alignment circle at 2.5 mm/s (the fault
  // campaign's first scenario); string 3's count freezes at `at`. The PTM's
  // pose then veers off the jaw's motion: the estimator's innovations over
  // ten updates pass the supervisor's limit within half a second, before
  // the other PTM checks notice. Without the fault the same run stays OK.
  // S3 is off here: the veering pose reads as a fast jaw too, and S3 often
  // freezes first (the fault campaign counts both).
  for (const double at : {2.5, 3.5, 4.5}) {
    SimRunConfig c;
    c.duration = at + 1.5;
    c.seed = 3;
    c.patient_speed_check = false;
    c.fault = {FaultClass::kPotStuck, at, 3};
    const SimRunResult r = runSimulation(c);
    ASSERT_GE(r.first_non_ok, at) << at;
    EXPECT_EQ(r.first_non_ok_reason, FreezeReason::kPtmInconsistent) << at << " " << toString(r.first_non_ok_reason);
    EXPECT_LE(r.first_non_ok - at, 0.5) << at;
    EXPECT_EQ(r.verdict, Verdict::kFreeze);
    // The error until the FREEZE is part of the run's.
    EXPECT_GT(r.max_error_until_non_ok, 0.0);
    EXPECT_LE(r.max_error_until_non_ok, r.max_translation_error);
    // Without the check the other PTM checks notice later, if at all.
    c.ptm_consistency_check = false;
    const SimRunResult u = runSimulation(c);
    EXPECT_TRUE(u.first_non_ok < 0.0 || u.first_non_ok > r.first_non_ok) << at << " " << u.first_non_ok;
    std::printf("stuck string 3 at %.1f s: FREEZE after %.2f s (%s); without the check %.2f s (%s)\n", at,
                r.first_non_ok - at, toString(r.first_non_ok_reason), u.first_non_ok < 0 ? -1.0 : u.first_non_ok - at,
                toString(u.first_non_ok_reason));
  }
  SimRunConfig c;
  c.duration = 20.0;
  c.seed = 3;
  c.patient_speed_check = false;
  const SimRunResult r = runSimulation(c);
  EXPECT_EQ(r.verdict, Verdict::kOk) << toString(r.reason);
  // Never other than OK: "until the first non-OK verdict" is the whole run.
  EXPECT_EQ(r.max_error_until_non_ok, r.max_translation_error);
}

TEST(SimClosedLoop, AStuckPotIsSeenOnlyOnceItsStringHasMoved) {
  // `dentibot-experiments faults --seed 1`, faults 157 and 14. With the
  // jaw and the arm still (static A1, string 0 stuck at 3.853 s) the
  // string's true length does not move: the stuck count is the one a
  // healthy pot would read, nothing can see it, and nothing comes of it.
  const SimRunResult still = runSimulation(staticA1(1 + 157, {FaultClass::kPotStuck, 3.853, 0}));
  EXPECT_LT(still.stuck_travel_half_second, 0.2e-3);
  EXPECT_EQ(still.verdict, Verdict::kOk) << toString(still.reason);
  EXPECT_LT(still.stuck_error_growth_until_non_ok, 0.2e-3);
  EXPECT_LE(still.stuck_error_growth_half_second, still.stuck_error_growth_until_non_ok);
  // On the circle in free air (string 3 stuck at 2.292 s) the string moves
  // more than a millimetre in the first 0.5 s, and the supervisor answers
  // within it; the travel and the position's change stop counting there.
  SimRunConfig c;
  c.k_f = 0.0;
  c.seed = 1 + 14;
  c.fault = {FaultClass::kPotStuck, 2.292, 3};
  c.duration = c.fault.at + 1.5;
  const SimRunResult moving = runSimulation(c);
  EXPECT_GT(moving.stuck_travel_half_second, 1.0e-3);
  ASSERT_GE(moving.first_non_ok, c.fault.at);
  EXPECT_LE(moving.first_non_ok - c.fault.at, 0.5);
  EXPECT_LE(moving.stuck_travel_until_non_ok, moving.stuck_travel_half_second);
  EXPECT_GT(moving.stuck_error_growth_until_non_ok, 0.0);
  // Found within the 0.5 s: both windows end at the FREEZE.
  EXPECT_EQ(moving.stuck_error_growth_half_second, moving.stuck_error_growth_until_non_ok);
}
