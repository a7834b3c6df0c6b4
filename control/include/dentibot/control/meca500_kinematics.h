// Meca500 kinematics: standard Denavit-Hartenberg forward kinematics to the
// flange and the geometric Jacobian of the flange.
//
// T_i = Rz(q_i + offset_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i); the base frame {G}
// is the robot's base reference frame (z up along joint 1), the last frame {R}
// is the flange reference frame (z out of the flange along joint 6).
//
// The Jacobian J(q) maps joint velocities to the twist of the flange ORIGIN,
// expressed in {G}: [v_G_R; w_G] = J(q) * qdot (rows: linear then angular).
//
// Units: m, rad, rad/s. Joint limits and speeds are data (ArmModel), not code.
#pragma once

#include <array>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

constexpr int kArmJoints = 6;
using JointVector = Eigen::Matrix<double, kArmJoints, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, kArmJoints>;

struct DhRow {
  double a;             // m
  double alpha;         // rad
  double d;             // m
  double theta_offset;  // rad
};

struct JointLimit {
  double min;        // rad
  double max;        // rad
  double max_speed;  // rad/s
};

struct ArmModel {
  std::array<DhRow, kArmJoints> dh;
  std::array<JointLimit, kArmJoints> limits;
};

// Nominal Meca500 R3 geometry and limits (INTERFACES.md 1.1).
constexpr ArmModel meca500R3Nominal() {
  return ArmModel{
      {{
          {0.000, degToRad(-90.0), 0.135, 0.0},
          {0.135, 0.0, 0.000, degToRad(-90.0)},
          {0.038, degToRad(-90.0), 0.000, 0.0},
          {0.000, degToRad(90.0), 0.120, 0.0},
          {0.000, degToRad(-90.0), 0.000, 0.0},
          {0.000, 0.0, 0.070, degToRad(180.0)},
      }},
      {{
          {degToRad(-175.0), degToRad(175.0), degToRad(150.0)},
          {degToRad(-70.0), degToRad(90.0), degToRad(150.0)},
          {degToRad(-135.0), degToRad(70.0), degToRad(180.0)},
          {degToRad(-170.0), degToRad(170.0), degToRad(300.0)},
          {degToRad(-115.0), degToRad(115.0), degToRad(300.0)},
          {degToRad(-36000.0), degToRad(36000.0), degToRad(500.0)},
      }},
  };
}

struct ArmKinematicsState {
  Transform T_G_R;
  ArmJacobian J_G_R;
};

// The kinematics of one arm model with its constant link terms (cos and sin
// of alpha) precomputed; what the control loop holds.
class ArmKinematics {
 public:
  explicit ArmKinematics(const ArmModel& arm);

  // T_G_R: the flange in the base frame.
  Transform forward(const JointVector& q) const;
  // T_G_R and the geometric Jacobian of the flange origin in {G}, one pass.
  ArmKinematicsState forwardWithJacobian(const JointVector& q) const;
  // Every frame of the chain in {G}: [0] the base {G} itself, [i] the frame
  // after joint i (its z is joint i+1's axis), [6] the flange {R}. For
  // drawing the arm (the supervision GUI's link shapes).
  std::array<Transform, kArmJoints + 1> frames(const JointVector& q) const;
  const ArmModel& model() const { return arm_; }

 private:
  ArmModel arm_;
  std::array<double, kArmJoints> cos_alpha_{};
  std::array<double, kArmJoints> sin_alpha_{};
};

// Convenience forms for tools and tests (they rebuild the constant terms).
Transform forwardKinematics(const ArmModel& arm, const JointVector& q);
ArmJacobian flangeJacobian(const ArmModel& arm, const JointVector& q);
ArmKinematicsState forwardKinematicsWithJacobian(const ArmModel& arm, const JointVector& q);

// Whether q lies inside the joint ranges.
bool withinJointLimits(const ArmModel& arm, const JointVector& q);

}  // namespace dentibot::control
