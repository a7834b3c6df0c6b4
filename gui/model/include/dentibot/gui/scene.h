// The supervision GUI's scene (SPEC 10): where the arm's links, the
// handpiece, the file and the tooth are, computed from one telemetry record
// and the controller's own geometry, by the transform chain of SPEC 3:
//
//   T_G_P = T_G_R(q) · T_R_F · T_F_P,   T_F_P = F_T_R · R_T_B · B_T_A · A_T_P
//
// The record carries q (measured) and T_F_P (the controller's estimate of
// the tooth in the file frame); T_R_F, the arm's Denavit-Hartenberg chain
// and the file's working length come from the controller's configuration.
// No Qt and no VTK here: the GUI's views draw what this computes.
#pragma once

#include <array>
#include <string>

#include "dentibot/control/canal_path.h"
#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/control/spatial.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/telemetry_record.h"

namespace dentibot::gui {

using firmware::telemetry::Record;

// What the scene is drawn from: the controller's model of the arm and the
// file, and the preoperative canal model (when there is one).
struct SceneGeometry {
  control::ArmModel arm = control::meca500R3Nominal();
  control::Transform T_R_F;             // the file in the flange (TCP)
  double file_working_length_m = 0.0;   // {F} to the tip, along z_F
  bool has_canal = false;
  control::CanalModel canal;            // in {P}
  std::string source;                   // where the geometry came from, for the window's title
};

// The geometry `dentibot sim`'s controller runs with (the nominal system).
SceneGeometry nominalSceneGeometry();
// A controller configuration's (a black box's header, a robot configuration).
SceneGeometry sceneGeometryFrom(const firmware::ControllerConfig& config, const std::string& source);

struct ScenePose {
  std::array<control::Transform, control::kArmJoints + 1> T_G_frames;  // the arm's chain, [6] = {R}
  control::Transform T_G_F;   // the file frame, at the top of the flutes
  control::Vec3 tip_G = control::Vec3::Zero();
  bool tooth_known = false;   // the record holds a tooth pose estimate
  control::Transform T_G_P;   // the tooth in {G} (tooth_known)
  control::Transform T_P_F;   // the file in the tooth frame (tooth_known)
  control::Vec3 tip_P = control::Vec3::Zero();  // the file's tip in {P} (tooth_known)
};

ScenePose scenePose(const SceneGeometry& geometry, const Record& record);

// Rigid transform of a record's 6-vector pose: t (m), rotation vector (rad).
control::Transform transformOfPoseVector(const std::array<double, 6>& p);

}  // namespace dentibot::gui
