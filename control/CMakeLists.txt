# control: the pure control core (no clock, no I/O, no heap, no exceptions).
add_library(dentibot_control STATIC
  src/spatial.cpp
  src/meca500_kinematics.cpp
  src/twist_mapping.cpp
  src/ptm.cpp
  src/segment_distance.cpp
  src/ptm_workspace.cpp
  src/system_geometry.cpp
  src/joint_command_sanitizer.cpp
  src/tcp_calibration.cpp
  src/point_registration.cpp
  src/gravity_compensation.cpp
  src/file_flexibility.cpp
  src/lateral_force_loop.cpp
  src/admittance_filter.cpp
  src/pd_controller.cpp
  src/hybrid_controller.cpp
  src/patient_pose_filter.cpp
  src/patient_pose_estimator.cpp
  src/canal_path.cpp
  src/freeze_yield.cpp
)
add_library(dentibot::control ALIAS dentibot_control)
target_include_directories(dentibot_control PUBLIC include)
target_link_libraries(dentibot_control PUBLIC Eigen3::Eigen)
# Eigen's no-malloc guard is checked only with assertions on (Debug); PUBLIC so
# every translation unit agrees on it.
target_compile_definitions(dentibot_control PUBLIC EIGEN_RUNTIME_NO_MALLOC)
dentibot_product_target(dentibot_control)
