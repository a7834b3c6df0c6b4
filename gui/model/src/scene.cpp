#include "dentibot/gui/scene.h"

namespace dentibot::gui {

SceneGeometry nominalSceneGeometry() {
  return sceneGeometryFrom(firmware::ControllerConfig{}, "nominal geometry (dentibot sim's controller)");
}

SceneGeometry sceneGeometryFrom(const firmware::ControllerConfig& config, const std::string& source) {
  SceneGeometry g;
  g.arm = config.arm;
  g.T_R_F = config.geometry.T_R_F;
  g.file_working_length_m = config.geometry.file_working_length;
  g.has_canal = config.canal != nullptr;
  if (g.has_canal) g.canal = *config.canal;
  g.source = source;
  return g;
}

control::Transform transformOfPoseVector(const std::array<double, 6>& p) {
  return control::Transform::fromParts(control::rotationFromVector(control::Vec3(p[3], p[4], p[5])),
                                       control::Vec3(p[0], p[1], p[2]));
}

ScenePose scenePose(const SceneGeometry& g, const Record& r) {
  ScenePose s;
  control::JointVector q;
  for (int i = 0; i < control::kArmJoints; ++i) q[i] = r.q_rad[static_cast<std::size_t>(i)];
  s.T_G_frames = control::ArmKinematics(g.arm).frames(q);
  const control::Transform& T_G_R = s.T_G_frames[control::kArmJoints];
  s.T_G_F = T_G_R * g.T_R_F;
  const control::Vec3 tip_F(0.0, 0.0, g.file_working_length_m);
  s.tip_G = s.T_G_F.apply(tip_F);
  s.tooth_known = (r.flags & firmware::telemetry::kPoseValid) != 0;
  if (s.tooth_known) {
    const control::Transform T_F_P = transformOfPoseVector(r.T_F_P);
    s.T_G_P = s.T_G_F * T_F_P;
    s.T_P_F = T_F_P.inverse();
    s.tip_P = s.T_P_F.apply(tip_F);
  }
  return s;
}

}  // namespace dentibot::gui
