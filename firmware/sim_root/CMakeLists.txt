# The simulator's composition root: the controller core against the plant.
add_library(dentibot_sim_root STATIC
  src/sim_run.cpp
  src/sim_rig.cpp
  src/sim_fault_injector.cpp
  src/sim_metrics.cpp
)
add_library(dentibot::sim_root ALIAS dentibot_sim_root)
target_include_directories(dentibot_sim_root PUBLIC include)
target_link_libraries(dentibot_sim_root PUBLIC dentibot::firmware dentibot::telemetry dentibot::sim dentibot::drivers)
dentibot_product_target(dentibot_sim_root)

# The program's front end parses its command line with CLI11 (exceptions,
# start-up only); the run itself is in the libraries.
add_executable(dentibot-sim src/sim_main.cpp)
target_link_libraries(dentibot-sim PRIVATE dentibot::sim_root dentibot_cli)
dentibot_host_target(dentibot-sim)
install(TARGETS dentibot-sim RUNTIME DESTINATION bin)
