#include "dentibot/firmware/tracking_demo.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dentibot/control/hybrid_controller.h"
#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/system_geometry.h"
#include "dentibot/control/twist_mapping.h"
#include "dentibot/sim/arm_plant.h"
#include "dentibot/sim/patient_motion.h"

namespace dentibot::firmware {

using namespace control;

namespace {

// Small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Noise {
  std::uint64_t s;
  double next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    const std::uint64_t r = s * 2685821657736338717ULL;
    return static_cast<double>(r >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
};

}  // namespace

TrackingDemoResult runTrackingDemo(const TrackingDemoConfig& cfg) {
  const ArmModel arm = meca500R3Nominal();
  const ArmKinematics kin(arm);
  const SystemGeometry geo = nominalSystemGeometry();
  ControlParameters params = ControlParameters::published();
  params.inner_period = 1.0 / cfg.inner_rate_hz;
  const int outer_divider = std::max(1, static_cast<int>(std::lround(params.outer_period / params.inner_period)));

  const PtmGeometry ptm_geo = ptmPublishedGeometry();
  const PtmSolver ptm(ptm_geo, PtmSolver::strokeAt(ptm_geo, ptmNominalPose(), 0.019), PtmSolverConfig{});

  // Working configuration: flange pointing down, wrist well away from q5 = 0.
  JointVector q0;
  q0 << 0.0, degToRad(15.0), degToRad(25.0), 0.0, degToRad(50.0), 0.0;
  const double plant_dt = 1e-3;
  const int substeps = std::max(1, static_cast<int>(std::lround(params.inner_period / plant_dt)));
  sim::ArmPlantConfig plant_cfg;
  plant_cfg.transport_delay_steps = substeps;  // one controller tick
  sim::ArmPlant plant(plant_cfg, q0);

  sim::SlantedCircleConfig motion_cfg;
  motion_cfg.mean_speed = cfg.patient_speed;
  const sim::SlantedCircleMotion motion(motion_cfg);
  const Transform T_G_A0 = kin.forward(q0) * geo.T_R_B * ptmNominalPose();

  Noise noise{0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(cfg.seed) * 0xD1B54A32D192ED03ULL)};
  HybridState state;
  PoseVector guess = poseFromTransform(ptmNominalPose());
  Transform T_F_P_desired;
  TrackingDemoResult res;
  res.predicted_lag_error = cfg.patient_speed / params.pd[0].k_p;
  double sum_t2 = 0.0, sum_r2 = 0.0;

  const auto ticks = static_cast<std::uint32_t>(std::lround(cfg.duration / params.inner_period));
  const std::uint32_t progress_every = static_cast<std::uint32_t>(std::lround(5.0 / params.inner_period));
  if (cfg.trace_csv != nullptr) {
    std::fprintf(cfg.trace_csv, "t_s,err_x_mm,err_y_mm,err_z_mm,err_rot_deg,ptm_status,ptm_iterations,condition\n");
  }
  for (std::uint32_t k = 0; k < ticks; ++k) {
    const double t = k * params.inner_period;
    // --- Plant truth at this tick.
    const Transform T_G_A = T_G_A0 * motion.displacement(t);
    const Transform T_G_B = kin.forward(plant.q()) * geo.T_R_B;
    const Transform T_B_A_true = T_G_B.inverse() * T_G_A;
    const Transform T_F_P_true = geo.toothInFile(T_B_A_true);

    // --- Sample: string lengths with noise and the pots' resolution.
    StringLengths l = ptm.inverseKinematics(T_B_A_true);
    for (int i = 0; i < kPtmStrings; ++i) {
      const double noisy = l[i] + cfg.string_noise * noise.next();
      l[i] = std::round(noisy / cfg.string_resolution) * cfg.string_resolution;
    }
    // --- Estimate.
    const PtmSolution sol = ptm.forwardKinematics(l, guess);
    if (sol.ok()) {
      guess = sol.pose;
    } else {
      ++res.ptm_failures;
    }
    const Transform T_F_P_meas = geo.toothInFile(transformFromPose(guess));
    if (k == 0) T_F_P_desired = T_F_P_meas;

    // --- Control.
    if (k % static_cast<std::uint32_t>(outer_divider) == 0) {
      outerLoopStep(params, ControlScheme::kHybrid, OuterLoopInputs{}, state);
    }
    const Twist twist_F = innerLoopStep(params, ControlScheme::kHybrid, InnerLoopInputs{T_F_P_meas, T_F_P_desired}, state);
    const ArmKinematicsState ks = kin.forwardWithJacobian(plant.encoders());
    const JointVelocitySolution qs =
        dampedInverse(ks.J_G_R, flangeTwistFromFileTwist(twist_F, ks.T_G_R, geo.T_R_F), DampedInverseConfig{});
    res.max_condition = std::max(res.max_condition, qs.condition);
    JointVector qdot = qs.qdot;
    for (int i = 0; i < kArmJoints; ++i) {
      const double vmax = arm.limits[static_cast<std::size_t>(i)].max_speed;
      qdot[i] = std::isfinite(qdot[i]) ? std::clamp(qdot[i], -vmax, vmax) : 0.0;
    }
    // --- Actuate, then the plant runs to the next tick.
    plant.command(qdot, t);
    for (int s = 0; s < substeps; ++s) plant.step(t + s * plant_dt, plant_dt);

    // --- Truth error against the recorded relative pose.
    const Vec6 e = toothPoseError(T_F_P_true, T_F_P_desired);
    const double et = e.head<3>().norm(), er = e.tail<3>().norm();
    sum_t2 += et * et;
    sum_r2 += er * er;
    res.max_translation_error = std::max(res.max_translation_error, et);
    res.max_rotation_error = std::max(res.max_rotation_error, er);
    ++res.ticks;
    if (cfg.trace_csv != nullptr) {
      std::fprintf(cfg.trace_csv, "%.4f,%.5f,%.5f,%.5f,%.5f,%s,%d,%.2f\n", t, e[0] * 1e3, e[1] * 1e3, e[2] * 1e3,
                   radToDeg(er), toString(sol.status), sol.iterations, qs.condition);
    }
    if (cfg.progress != nullptr && (k % progress_every == 0 || k + 1 == ticks)) {
      std::fprintf(cfg.progress, "  t %6.2f s  tracking error %.3f mm  %.3f deg  PTM %s (%d it)\n", t, et * 1e3,
                   radToDeg(er), toString(sol.status), sol.iterations);
    }
  }
  if (res.ticks > 0) {
    res.rms_translation_error = std::sqrt(sum_t2 / res.ticks);
    res.rms_rotation_error = std::sqrt(sum_r2 / res.ticks);
  }
  return res;
}

}  // namespace dentibot::firmware
