add_executable(dentibot-calc
  dentibot-calc/main.cpp
  dentibot-calc/ptm_nominal_report.cpp
)
target_link_libraries(dentibot-calc PRIVATE dentibot::control)
dentibot_host_target(dentibot-calc)
install(TARGETS dentibot-calc RUNTIME DESTINATION bin)
