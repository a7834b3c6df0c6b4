# The supervision GUI (SPEC 10, docs/gui.md). The scene and the status
# (model/: no Qt, no VTK) are a library tested everywhere; the desktop
# program (app/: Qt 6 widgets, VTK 9 rendering) is a host program only.
add_library(dentibot_gui_model STATIC
  model/src/scene.cpp
  model/src/feed_watch.cpp
  model/src/supervision_status.cpp
  model/src/replay_timeline.cpp
)
target_include_directories(dentibot_gui_model PUBLIC model/include)
target_link_libraries(dentibot_gui_model PUBLIC dentibot::control dentibot::fsm dentibot::firmware dentibot::blackbox)
dentibot_host_target(dentibot_gui_model)

if(DENTIBOT_BUILD_GUI)
  find_package(Qt6 6.2 REQUIRED COMPONENTS Widgets)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonTransforms FiltersCore FiltersSources
               FiltersGeneral IOGeometry IOLegacy IOXML RenderingCore RenderingOpenGL2)
  add_executable(dentibot-gui
    app/main.cpp
    app/scene_renderer.cpp
    app/scene_view.cpp
    app/strip_chart.cpp
    app/supervision_window.cpp
  )
  target_link_libraries(dentibot-gui PRIVATE dentibot_gui_model dentibot_telemetry_feed dentibot_report_output dentibot_vtk_polyline
                        dentibot::drivers dentibot::robot_root dentibot::sim dentibot_cli Qt6::Widgets ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS dentibot-gui MODULES ${VTK_LIBRARIES})
  dentibot_host_target(dentibot-gui)
  install(TARGETS dentibot-gui RUNTIME DESTINATION bin)
endif()
