# firmware: the controller core and its two composition roots.
#
#   dentibot_firmware   the core: cyclic executive, controller tasks, telemetry
#                       ring, the monotonic clock. Knows devices only through
#                       hal/ interfaces; links neither sim/ nor a concrete driver.
#   dentibot_robot_root the robot's composition root: devices built from the
#                       configuration, RT set-up, watchdog; the `dentibot`
#                       program (run, check-config, latency, calibrate).
#   dentibot_sim_root   the simulator's composition root: the plant behind the
#                       HAL; the `dentibot-sim` program, which `dentibot sim`
#                       runs (the robot binary itself holds no simulator code,
#                       tests/check_no_sim_code.cmake).
add_library(dentibot_firmware STATIC
  src/controller_app.cpp
  src/monotonic_clock.cpp
  src/gravity_identification.cpp
  src/canal_file.cpp
  src/telemetry_record.cpp
  src/background_thread.cpp
)
add_library(dentibot::firmware ALIAS dentibot_firmware)
target_include_directories(dentibot_firmware PUBLIC include)
find_package(Threads REQUIRED)
target_link_libraries(dentibot_firmware PUBLIC dentibot::fsm dentibot::control dentibot::hal Threads::Threads)
dentibot_product_target(dentibot_firmware)

# The programs' command lines (CLI11): host code, exceptions allowed.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_library(dentibot_cli STATIC cli/src/options.cpp)
target_include_directories(dentibot_cli PUBLIC cli/include)
target_include_directories(dentibot_cli SYSTEM PUBLIC ${CLI11_INCLUDE_DIR})
dentibot_host_target(dentibot_cli)

add_subdirectory(telemetry)
add_subdirectory(blackbox)
add_subdirectory(sim_root)
add_subdirectory(robot_root)

