# The telemetry sender (outside the control loop): the records of the
# controller's ring as UDP datagrams (docs/telemetry.md). The robot and the
# simulator both publish through it.
find_package(Threads REQUIRED)
add_library(dentibot_telemetry STATIC src/telemetry_publisher.cpp)
add_library(dentibot::telemetry ALIAS dentibot_telemetry)
target_include_directories(dentibot_telemetry PUBLIC include)
target_link_libraries(dentibot_telemetry PUBLIC dentibot::firmware dentibot::drivers Threads::Threads)
dentibot_product_target(dentibot_telemetry)
