// Design geometry of the DentiBot tool chain (SPEC 3), nominal values:
//     F_T_P = F_T_R * R_T_B * B_T_A * A_T_P
// {R} flange, {S} force sensor, {F} file (origin at the top of the working
// part, z towards the tip), {B} PTM base, {A} anchor frame on the brace,
// {P} the tooth (origin at the canal entrance, z along the canal).
//
// The handpiece is straight along the flange z axis; the file axis is
// parallel to z of {B} and points along -z_B (docs/ptm-nominal-pose.md); at
// the PTM nominal pose the file tip sits on the origin of {A} and the canal
// axis of {P} is the file axis. Calibration (SPEC 4.1, 4.2) replaces T_R_F
// and the sensor mounting angle on the real system.
//
// Units: m.
#pragma once

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct SystemGeometry {
  Transform T_R_F;  // file in flange (TCP)
  Transform T_R_S;  // sensor in flange (nominal mounting)
  Transform T_R_B;  // PTM base in flange
  Transform T_A_P;  // tooth in anchor frame (from 3-D imaging)
  double file_working_length = 0.016;

  Transform T_F_B() const { return T_R_F.inverse() * T_R_B; }
  Transform T_F_S() const { return T_R_F.inverse() * T_R_S; }
  // The tooth in the file frame from a PTM measurement T_B_A.
  Transform toothInFile(const Transform& T_B_A) const { return T_F_B() * T_B_A * T_A_P; }
};

// canal_entrance_above_tip: how far the canal entrance (origin of {P}) lies
// above the nominal file tip along the file axis, i.e. the insertion depth
// of the file at the start (0: the tooth frame on the tip).
SystemGeometry nominalSystemGeometry(double canal_entrance_above_tip = 0.0);

}  // namespace dentibot::control
