// The S1 workspace of the PTM (SPEC 1, 5): a cylinder of 28 mm height and
// 13 mm diameter around the file axis, centred on the file tip at the nominal
// pose, with roll and pitch of the patient's anchor frame about axes normal to
// the file axis and yaw about it.
//
// The file axis is parallel to z of {B} (the handpiece runs between the two
// groups of pots, docs/ptm-nominal-pose.md). A workspace pose is the nominal
// T_B_A displaced by d (in {B}) and turned by R_d = Rx(roll) Ry(pitch) Rz(yaw)
// (axes of {B}) about the origin of {A}:
//     T_B_A = (R_d R_B_A_nominal, t_B_A_nominal + d).
#pragma once

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct S1Workspace {
  double height = 0.028;     // m, along the file axis (z of {B})
  double diameter = 0.013;   // m
  double tilt = degToRad(10.0);  // rad, roll/pitch we aim for (SPEC 1)
};

// The pose at height h (-height/2..height/2) and radial offset (r, angle)
// within the cylinder, with the given roll, pitch and yaw.
Transform s1WorkspacePose(const Transform& T_B_A_nominal, double h, double r, double angle, double roll,
                          double pitch, double yaw);

}  // namespace dentibot::control
