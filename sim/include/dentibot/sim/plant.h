// The simulated world behind the HAL seams: the arm (its own "true" DH
// table and tool geometry), the patient's jaw moving with the PTM anchor
// frame on it, and the string pots' ADC. Advanced in fixed plant steps
// (1 ms by default) by the simulated clock; the ADC converts every step.
//
// Truth for evaluation: the tooth pose in the file frame, T_F_P, from the
// plant's own geometry, never from the controller's estimate.
#pragma once

#include <cstdint>

#include "dentibot/control/system_geometry.h"
#include "dentibot/sim/arm_plant.h"
#include "dentibot/sim/ati_board.h"
#include "dentibot/sim/file_contact.h"
#include "dentibot/sim/file_cutting.h"
#include "dentibot/sim/meca500_emulator.h"
#include "dentibot/sim/sim_message_link.h"
#include "dentibot/sim/sim_can.h"
#include "dentibot/sim/patient_motion.h"
#include "dentibot/sim/simulated_clock.h"
#include "dentibot/sim/string_pot_adc.h"

namespace dentibot::sim {

enum class PatientMotionKind : std::uint8_t { kStatic = 0, kSlantedCircle, kLinearRamp, kRandom };

struct PlantConfig {
  ArmPlantConfig arm;                        // arm.model: the plant's true DH table
  control::JointVector q0 = control::JointVector::Zero();
  control::SystemGeometry geometry = control::nominalSystemGeometry();  // true tool chain
  control::Transform T_B_A_start;            // PTM pose at t = 0
  PatientMotionKind motion = PatientMotionKind::kSlantedCircle;
  SlantedCircleConfig circle;
  LinearRampConfig ramp;
  RandomMotionConfig random;
  StringPotAdcConfig adc;
  AtiBoardConfig ati;
  // The handpiece on the sensor: its weight, centroid in {S} and the true
  // mounting of {S} on the flange (nominal * Rz(mount_angle_error)).
  double handpiece_mass = 0.40;              // kg
  control::Vec3 handpiece_centroid_S = control::Vec3(0.0005, -0.0003, 0.045);  // m
  double mount_angle_error = 0.0;            // rad, about z of {S}
  // The canal in the tooth ({P}, geometry.T_A_P); none: the file in free air.
  const CanalModel* canal = nullptr;
  EndoFile file;
  const FileSize* file_size = nullptr;       // sets the file's tip and taper (nullptr: `file` as given)
  CuttingConfig cutting;
  Meca500EmulatorConfig meca;
  double dt = 1e-3;                          // s, plant step
  double motor_time_constant = 0.03;         // s, handpiece speed lag
};

// The nominal arm with deterministic errors of the size a real arm has:
// link lengths and offsets within +-max_length, angles within +-max_angle.
control::ArmModel perturbedArmModel(const control::ArmModel& nominal, std::uint64_t seed, double max_length,
                                    double max_angle);

class Plant final : public Steppable {
 public:
  explicit Plant(const PlantConfig& config);

  void advanceTo(hal::TimeNs t_ns) override;

  // Truth at the current plant time.
  double time() const { return static_cast<double>(t_ns_) * 1e-9; }
  control::Transform trueToothInFile() const;  // T_F_P
  control::Transform trueFileInGround() const;   // T_G_F, the arm's true pose and TCP
  control::Transform trueToothInGround() const;  // T_G_P = T_G_F T_F_P
  control::Transform trueAnchorInBase() const; // T_B_A
  std::array<double, 6> trueStringLengths() const;

  ArmPlant& arm() { return arm_; }
  const ArmPlant& arm() const { return arm_; }
  StringPotAdc& adc() { return adc_; }
  AtiBoard& atiBoard() { return board_; }
  hal::CanBus& canHostSide() { return can_.hostSide(); }
  void setCanDropToHost(bool drop) { can_.setDropToHost(drop); }
  // The Meca500's control connection, controller side; the robot's end.
  hal::MessageChannel& armChannelHostSide() { return arm_link_.hostSide(); }
  SimMessageLink& armLink() { return arm_link_; }
  Meca500Emulator& meca() { return meca_; }
  // The true wrench on the transducer (about the origin of {S}, in {S}) at
  // arm orientation R_G_R with no contact: the handpiece's weight.
  control::Wrench gravityWrenchAt(const control::Mat3& R_G_R) const;
  control::Mat3 trueR_R_S() const;
  // The file's contact with the canal now (zero wrench without a canal).
  const FileContact& contact() const { return contact_; }
  const CuttingOutput& cutting() const { return cutting_; }
  const CanalShaping& shaping() const { return shaping_; }
  // The handpiece turns the file (rad/s, + cutting direction): setFileSpeed
  // sets it at once, setFileSpeedTarget through the motor's first-order lag.
  void setFileSpeed(double omega) { file_speed_ = file_speed_target_ = omega; }
  void setFileSpeedTarget(double omega) { file_speed_target_ = omega; }
  // A sudden jaw movement on top of the scenario's: velocity_A (m/s, in the
  // platform frame) from t0 for `duration` seconds.
  void addPatientJerk(double t0, const control::Vec3& velocity_A, double duration) {
    jerk_t0_ = t0;
    jerk_v_A_ = velocity_A;
    jerk_duration_ = duration;
  }
  // An obstruction in the canal (a calcification gripping the file): armed
  // now, it engages the next time the file turns forward and then resists it
  // with a torque rising at `rate` (N*m/s) up to `max_torque`; it lets go
  // when the file stops or turns backwards. obstructionOnset(): when it
  // engaged (s), -1 before.
  void addObstruction(double rate, double max_torque) {
    obstruction_armed_ = true;
    obstruction_rate_ = rate;
    obstruction_max_ = max_torque;
  }
  double obstructionOnset() const { return obstruction_onset_; }
  // A fatigue fracture (a file that has seen too many bending cycles
  // breaks below its torque limit): armed now, the file breaks at the next
  // step it turns forward under a cutting torque above min_torque (N*m);
  // from then the fragment stays in the canal, and the stump in the
  // handpiece touches nothing (the torque and the push on the file
  // collapse). fractureOnset(): when it broke (s), -1 before.
  void armFracture(double min_torque) {
    fracture_armed_ = true;
    fracture_min_torque_ = min_torque;
  }
  double fractureOnset() const { return fracture_onset_; }
  // A ledge in the wall at the file tip's present depth (CanalShaping::
  // formLedge): from the next step no tip passes it.
  void formLedge() { shaping_.formLedge(); }
  // When it let go (s), -1 before; the cutting torque it rose on (N*m, at
  // its onset) and its own torque when it let go (N*m).
  double obstructionReleased() const { return obstruction_released_; }
  double obstructionBaseTorque() const { return obstruction_base_torque_; }
  double obstructionTorqueAtRelease() const { return obstruction_release_torque_; }
  // The truth's peaks over every plant step so far (not only at the
  // controller's ticks): |torque about the file axis| (N*m) and the force
  // pressing the file into the canal (N), S2's two quantities.
  double peakAxialTorque() const { return peak_axial_torque_; }
  double peakApicalForce() const { return peak_apical_force_; }
  // The dentist's hand on the handpiece: a wrench on it at {F} (in {F}),
  // which the force sensor measures with everything else on the handpiece.
  void setHandWrench(const control::Wrench& w_F) { hand_F_ = w_F; }
  const control::Wrench& handWrench() const { return hand_F_; }
  // The patient's scenario motion starts at t_s (plant time; before it the
  // jaw rests at its start pose): the wire-level bench starts it when the
  // controller's loop runs, as a run in-process starts both at 0.
  void setPatientMotionStart(double t_s) { motion_start_ = t_s; }
  // The dentist puts another file into the handpiece.
  void changeFile(const FileSize& size);
  const FileSize& fileSize() const { return size_; }
  double fileSpeed() const { return file_speed_; }
  const PlantConfig& config() const { return config_; }

 private:
  void sampleSensors();
  control::Transform anchorInBase(const control::Transform& T_G_R) const;
  std::array<double, 6> stringLengths(const control::Transform& T_B_A) const;
  // The plant's time as a clock (stamps on the simulated bus).
  class PlantTime final : public hal::Clock {
   public:
    explicit PlantTime(const hal::TimeNs& t) : t_(t) {}
    hal::TimeNs now() const override { return t_; }
    bool sleepUntil(hal::TimeNs) override { return false; }

   private:
    const hal::TimeNs& t_;
  };
  PlantConfig config_;
  ArmPlant arm_;
  control::ArmKinematics kin_;
  control::Transform patientDisplacement(double t) const;
  SlantedCircleMotion circle_;
  LinearRampMotion ramp_;
  RandomMotion random_;
  control::Transform T_G_A0_;
  StringPotAdc adc_;
  hal::TimeNs t_ns_ = 0;
  double motion_start_ = 0.0;  // s
  PlantTime time_{t_ns_};
  SimCanLink can_{time_};
  AtiBoard board_;
  SimMessageLink arm_link_;
  Meca500Emulator meca_;
  CanalProfile profile_;
  CanalShaping shaping_;
  FileSize size_;
  FileBending bending_;  // of config_.file, tabulated at each file change
  FileContact contact_;
  CuttingOutput cutting_;
  control::Wrench hand_F_;
  double file_speed_ = 0.0;
  double file_speed_target_ = 0.0;
  double jerk_t0_ = -1.0, jerk_duration_ = 0.0;
  bool obstruction_armed_ = false;
  double obstruction_rate_ = 0.0, obstruction_max_ = 0.0, obstruction_onset_ = -1.0, obstruction_torque_ = 0.0;
  double obstruction_released_ = -1.0, obstruction_base_torque_ = 0.0, obstruction_release_torque_ = 0.0;
  double peak_axial_torque_ = 0.0, peak_apical_force_ = 0.0;
  bool fracture_armed_ = false;
  double fracture_min_torque_ = 0.0, fracture_onset_ = -1.0;
  control::Vec3 jerk_v_A_ = control::Vec3::Zero();
  double prev_tip_depth_ = 0.0;
  std::int64_t steps_ = 0;
};

}  // namespace dentibot::sim
