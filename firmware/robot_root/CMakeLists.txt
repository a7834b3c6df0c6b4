# The robot's composition root: devices built from the configuration, RT
# set-up, watchdog, bring-up; the `dentibot` program.
add_library(dentibot_robot_root STATIC
  src/robot_placeholder.cpp
)
add_library(dentibot::robot_root ALIAS dentibot_robot_root)
target_include_directories(dentibot_robot_root PUBLIC include)
target_link_libraries(dentibot_robot_root PUBLIC dentibot::firmware dentibot::drivers)
dentibot_product_target(dentibot_robot_root)

add_executable(dentibot src/main.cpp)
target_link_libraries(dentibot PRIVATE dentibot::robot_root)
dentibot_host_target(dentibot)
install(TARGETS dentibot RUNTIME DESTINATION bin)
