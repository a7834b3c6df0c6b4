#include "dentibot/control/system_geometry.h"

#include "dentibot/control/ptm.h"

namespace dentibot::control {

SystemGeometry nominalSystemGeometry(double canal_entrance_above_tip) {
  SystemGeometry g;
  // File: 120 mm out of the flange along its z axis.
  g.T_R_F = Transform::fromParts(Mat3::Identity(), Vec3(0.0, 0.0, 0.120));
  // Sensor: directly on the flange, 12 mm thick; nominally unrotated.
  g.T_R_S = Transform::fromParts(Mat3::Identity(), Vec3(0.0, 0.0, 0.012));
  // {F} in {B}: x along x_B, z along -z_B, origin one working length above
  // the nominal anchor origin.
  const Transform T_B_A = ptmNominalPose();
  Mat3 R_B_F;
  R_B_F << 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0;
  const Transform T_B_F = Transform::fromParts(R_B_F, T_B_A.t + Vec3(0.0, 0.0, g.file_working_length));
  g.T_R_B = g.T_R_F * T_B_F.inverse();
  // Tooth: canal entrance on the file axis, canal along the file, the entrance
  // canal_entrance_above_tip above the nominal tip (z_B points away from the tip).
  const Transform T_B_P = Transform::fromParts(R_B_F, T_B_A.t + Vec3(0.0, 0.0, canal_entrance_above_tip));
  g.T_A_P = T_B_A.inverse() * T_B_P;
  return g;
}

}  // namespace dentibot::control
