// Force/torque gravity compensation (SPEC 4.2, after Vougioukas) and the
// move of the compensated wrench from the sensor frame {S} to the file {F}.
//
// Model of a reading (f0, tau0) in {S} with no contact:
//     f0   = R_S_G w_G + b_f
//     tau0 = r_S x (R_S_G w_G) + b_tau
// w_G: handpiece weight vector in {G} (N); r_S: its centroid in {S} (m);
// b_f, b_tau: sensor bias (our addition to SPEC 4.2); R_S_G = (R_G_R R_R_S)^T
// with R_R_S = R_R_S_nominal * Rz(mount_angle): the mounting has one unknown
// rotation about the sensor's z axis.
//
// Identification: w_G, mount_angle and b_f by Gauss-Newton on the force
// equation (started from a closed-form linear solution that assumes gravity
// along -z_G), then r_S and b_tau by linear least squares on the torque
// equation. Both report RMS residuals and reject pose sets that do not excite
// every parameter.
//
// Compensation: f_s = f0 - b_f - R_S_G w_G, tau_s = tau0 - b_tau - r_S x (R_S_G w_G):
// the wrench applied to the tool by its surroundings, in {S} at the sensor origin.
#pragma once

#include <cstdint>
#include <span>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct GravityParams {
  Vec3 w_G = Vec3::Zero();         // N
  double mount_angle = 0.0;        // rad, about z of {S}
  Vec3 force_bias_S = Vec3::Zero();   // N
  Vec3 torque_bias_S = Vec3::Zero();  // N*m
  Vec3 centroid_S = Vec3::Zero();     // m
  Mat3 R_R_S_nominal = Mat3::Identity();

  Mat3 R_R_S() const;
};

// One no-contact reading at a known arm pose.
struct GravitySample {
  Mat3 R_G_R;
  Wrench raw_S;
};

enum class GravityIdStatus : std::uint8_t { kOk = 0, kTooFewSamples, kDegenerate, kNotConverged, kInvalidInput };
const char* toString(GravityIdStatus status);

struct GravityIdentification {
  GravityIdStatus status = GravityIdStatus::kInvalidInput;
  GravityParams params;
  double rms_force_residual = 0.0;   // N
  double rms_torque_residual = 0.0;  // N*m
  int iterations = 0;
  bool ok() const { return status == GravityIdStatus::kOk; }
};

GravityIdentification identifyGravity(std::span<const GravitySample> samples, const Mat3& R_R_S_nominal);

// Contact wrench in {S} from a raw reading at arm orientation R_G_R.
Wrench compensateGravity(const GravityParams& params, const Wrench& raw_S, const Mat3& R_G_R);

// A wrench about the origin of {S} expressed in {F}:
//     f_F = R_F_S f_S,  tau_F = R_F_S tau_S + t_F_S x f_F.
Wrench wrenchToFrame(const Wrench& wrench_S, const Transform& T_F_S);

}  // namespace dentibot::control
