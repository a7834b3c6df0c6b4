# firmware: composition root, cyclic executive, the dentibot program.
add_library(dentibot_firmware STATIC
  src/controller_app.cpp
  src/monotonic_clock.cpp
  src/sim_run.cpp
)
add_library(dentibot::firmware ALIAS dentibot_firmware)
target_include_directories(dentibot_firmware PUBLIC include)
target_link_libraries(dentibot_firmware PUBLIC dentibot::fsm dentibot::control dentibot::sim dentibot::hal dentibot::drivers)
dentibot_product_target(dentibot_firmware)

add_executable(dentibot src/main.cpp)
target_link_libraries(dentibot PRIVATE dentibot::firmware)
dentibot_product_target(dentibot)
install(TARGETS dentibot RUNTIME DESTINATION bin)
