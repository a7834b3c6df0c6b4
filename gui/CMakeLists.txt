# The supervision GUI (SPEC 10): the scene and the status (model/: no Qt,
# no VTK), a library tested everywhere.
add_library(dentibot_gui_model STATIC
  model/src/scene.cpp
  model/src/feed_watch.cpp
  model/src/supervision_status.cpp
  model/src/replay_timeline.cpp
)
target_include_directories(dentibot_gui_model PUBLIC model/include)
target_link_libraries(dentibot_gui_model PUBLIC dentibot::control dentibot::fsm dentibot::firmware dentibot::blackbox)
dentibot_host_target(dentibot_gui_model)

