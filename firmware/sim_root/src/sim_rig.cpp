#include "dentibot/firmware/sim_rig.h"

#include "dentibot/firmware/tick_rates.h"

#include <cmath>

namespace dentibot::firmware {

using namespace control;

namespace {

// Working configuration of the arm: flange pointing down, wrist away from q5 = 0.
JointVector workingPose() {
  JointVector q;
  q << 0.0, degToRad(15.0), degToRad(25.0), 0.0, degToRad(50.0), 0.0;
  return q;
}

drivers::Meca500DriverConfig mecaConfig(double period) {
  drivers::Meca500DriverConfig m;
  m.monitoring_interval_s = period;  // one joint record per controller tick
  m.stale_after_ns = static_cast<hal::TimeNs>(std::llround(3 * period * 1e9));
  return m;
}

}  // namespace

sim::StringPotAdcConfig simulatedPotAdc(SensorRealism sensors, std::uint32_t seed) {
  const bool ideal = sensors == SensorRealism::kIdeal;
  sim::StringPotAdcConfig adc;
  const PtmStroke stroke = ptmPublishedStroke();
  for (std::size_t i = 0; i < 6; ++i) adc.fixed_length_m[i] = stroke.nominal_length[static_cast<int>(i)] - kPtmHalfStroke;
  adc.resolution_m = ideal ? 0.0 : 0.2e-3;
  adc.noise_m = ideal ? 0.0 : 0.05e-3;
  adc.bits = ideal ? 24 : 12;
  adc.seed = seed;
  return adc;
}

drivers::StringPotCalibration potCalibrationFor(const sim::StringPotAdc& adc) {
  drivers::StringPotCalibration cal;
  for (std::size_t i = 0; i < 6; ++i) {
    cal.channel[i].fixed_length_m = adc.config().fixed_length_m[i];
    cal.channel[i].metres_per_volt = adc.metresPerVolt();
  }
  cal.min_valid_count = 1;  // the end stops read as 0 and full scale
  cal.max_valid_count = (1 << adc.config().bits) - 2;
  return cal;
}

sim::PlantConfig plantConfigFor(const SimRunConfig& cfg) {
  const bool ideal = cfg.sensors == SensorRealism::kIdeal;
  const double period = 1.0 / cfg.inner_rate_hz;
  sim::PlantConfig pc;
  pc.arm.model = ideal ? meca500R3Nominal() : sim::perturbedArmModel(meca500R3Nominal(), cfg.seed, 0.3e-3, degToRad(0.3));
  pc.dt = std::fmin(1e-3, period);
  pc.arm.transport_delay_steps = static_cast<int>(std::lround(period / pc.dt));  // one controller tick
  pc.q0 = workingPose();
  pc.meca.start_activated_and_homed = true;  // activated and homed at power-up, before the procedure
  pc.T_B_A_start = ptmNominalPose();
  // The tooth: canal entrance insertion_depth above the nominal file tip,
  // canal axis along the file (what 3-D imaging gives the controller too).
  if (cfg.canal != nullptr) {
    pc.geometry = nominalSystemGeometry(cfg.insertion_depth);
    pc.canal = cfg.canal;
  }
  pc.file_size = cfg.file_size;
  pc.cutting = cfg.wall == WallMaterial::kDentin ? sim::CuttingConfig{} : sim::CuttingConfig::resinBlock();
  switch (cfg.scenario) {
    case Scenario::kStatic: pc.motion = sim::PatientMotionKind::kStatic; break;
    case Scenario::kAlignmentCircle: pc.motion = sim::PatientMotionKind::kSlantedCircle; break;
    case Scenario::kLinearRamp: pc.motion = sim::PatientMotionKind::kLinearRamp; break;
    case Scenario::kRandom: pc.motion = sim::PatientMotionKind::kRandom; break;
  }
  pc.circle.mean_speed = cfg.patient_speed;
  // The 1-D platform pushes along x of the file frame: that direction in
  // the platform's frame {A} at rest.
  pc.ramp.direction_A = (pc.geometry.T_F_B().R * pc.T_B_A_start.R).transpose() * Vec3::UnitX();
  pc.ramp.speed = cfg.patient_speed;
  pc.ramp.start = cfg.ramp_start;
  pc.ramp.duration = cfg.ramp_duration;
  pc.random.max_speed = cfg.patient_speed;
  pc.random.seed = cfg.seed;
  pc.adc = simulatedPotAdc(cfg.sensors, cfg.seed);
  pc.ati.seed = cfg.seed;
  if (!ideal) {
    pc.mount_angle_error = degToRad(2.0);
    pc.ati.force_noise = 0.003;
    pc.ati.torque_noise = 0.06e-3;
    pc.ati.gauge_bias = {180, -240, 95, -60, 310, -150};
  }
  return pc;
}

SimRig::SimRig(const SimRunConfig& config)
    : cfg(config),
      plant_config(plantConfigFor(config)),
      plant(plant_config),
      clock(plant),
      arm(plant.armChannelHostSide(), clock, mecaConfig(1.0 / config.inner_rate_hz)),
      pots(plant.adc(), potCalibrationFor(plant.adc())),
      wrench(plant.canHostSide(), clock, drivers::AtiDriverConfig{}),
      handpiece(plant, clock),
      dentist(plant, clock, observed_state, config.dentist) {
  plant.setFileSpeed(cfg.file_speed_rpm * 2.0 * kPi / 60.0);
  const sim::PlantConfig& pc = plant_config;
  ControllerConfig& cc = controller;
  cc.scheme = cfg.scheme;
  cc.geometry = pc.geometry;
  if (cfg.k_f >= 0) cc.params.k_f_x = cc.params.k_f_y = cfg.k_f;
  if (cfg.k_a_lateral >= 0) cc.params.admittance[0].k_a = cc.params.admittance[1].k_a = cfg.k_a_lateral;
  if (!cfg.admittance_deadband) cc.params.admittance_deadband.setZero();
  cc.pose_filter.theta = cfg.pose_filter_theta;
  if (!cfg.lateral_gain_schedule) cc.max_lateral_loop_gain = 0.0;
  // Start-up gravity calibration (SPEC 4.2): readings of the board in free
  // air at a dozen arm orientations around the working pose, identified by
  // least squares; the controller keeps only what it identified.
  {
    std::array<GravitySample, 12> samples;
    const ArmKinematics nominal(meca500R3Nominal());
    for (std::size_t j = 0; j < samples.size(); ++j) {
      JointVector q = pc.q0;
      q[3] += degToRad(40.0) * std::sin(1.3 * static_cast<double>(j));
      q[4] += degToRad(35.0) * std::cos(0.9 * static_cast<double>(j));
      q[5] += degToRad(60.0) * std::sin(2.1 * static_cast<double>(j) + 0.4);
      const Mat3 R_true = ArmKinematics(pc.arm.model).forward(q).R;
      const auto sg = plant.atiBoard().gaugesFor(plant.gravityWrenchAt(R_true));
      std::array<double, 6> ft{};
      const sim::AtiBoardCalibration& held = plant.atiBoard().calibration();
      drivers::ati::Calibration cal;
      cal.matrix = held.matrix;
      cal.counts_per_force = held.counts_per_force;
      cal.counts_per_torque = held.counts_per_torque;
      cal.force_unit = held.force_unit;
      cal.torque_unit = held.torque_unit;
      drivers::ati::gaugesToWrench(cal, sg, {}, ft);
      samples[j] = GravitySample{nominal.forward(q).R, Wrench{Vec3(ft[0], ft[1], ft[2]), Vec3(ft[3], ft[4], ft[5])}};
    }
    const GravityIdentification id = identifyGravity(samples, cc.geometry.T_R_S.R);
    if (id.ok()) cc.gravity = id.params;
  }
  applyRates(publishedRatesAt(cfg.inner_rate_hz), cc, executive);
  cc.supervisor.check_patient_speed = cfg.patient_speed_check;
  cc.run_procedure = cfg.procedure;
  cc.canal = cfg.canal;
}

ControllerDevices SimRig::devices() {
  ControllerDevices d{arm, pots, wrench, ring};
  if (cfg.procedure) {
    d.handpiece = &handpiece;
    d.operator_input = &dentist;
  }
  return d;
}

}  // namespace dentibot::firmware
