# The robot's composition root: devices built from the configuration, RT
# set-up, watchdog, bring-up; the `dentibot` program.
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
find_package(Threads REQUIRED)
add_library(dentibot_robot_root STATIC
  src/robot_config.cpp
  src/robot_run.cpp
  src/rt_setup.cpp
  src/watchdog.cpp
  src/latency.cpp
)
add_library(dentibot::robot_root ALIAS dentibot_robot_root)
target_include_directories(dentibot_robot_root PUBLIC include)
target_include_directories(dentibot_robot_root SYSTEM PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(dentibot_robot_root PUBLIC dentibot::firmware dentibot::telemetry dentibot::blackbox dentibot::drivers Threads::Threads)
dentibot_product_target(dentibot_robot_root)

# The program's front end parses its command line with CLI11 (exceptions,
# start-up only); everything it runs is in the libraries above.
add_executable(dentibot src/main.cpp)
target_link_libraries(dentibot PRIVATE dentibot::robot_root dentibot_cli)
dentibot_host_target(dentibot)
install(TARGETS dentibot RUNTIME DESTINATION bin)
