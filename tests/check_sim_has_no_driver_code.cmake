# Fails when a file of sim/ uses the drivers' code: an include of a
# dentibot/drivers/ header or a name of the dentibot::drivers namespace. The
# emulators speak the devices' protocols with their own encoders and
# decoders, so that a mistake shared with a driver cannot cancel out.
#   cmake -DSIM_DIR=<source>/sim -P check_sim_has_no_driver_code.cmake
file(GLOB_RECURSE files "${SIM_DIR}/*.h" "${SIM_DIR}/*.cpp" "${SIM_DIR}/CMakeLists.txt")
list(LENGTH files count)
if(count LESS 10)
  message(FATAL_ERROR "found only ${count} files under ${SIM_DIR}: wrong directory?")
endif()
set(offending "")
foreach(f IN LISTS files)
  file(STRINGS "${f}" hits REGEX "#[ \t]*include[ \t]*[<\"]dentibot/drivers/|drivers::|dentibot::drivers|dentibot_drivers")
  foreach(h IN LISTS hits)
    file(RELATIVE_PATH rel "${SIM_DIR}/.." "${f}")
    string(APPEND offending "  ${rel}: ${h}\n")
  endforeach()
endforeach()
if(offending)
  message(FATAL_ERROR "sim/ uses the drivers' code:\n${offending}")
endif()
message(STATUS "${count} files of sim/, none using the drivers' code")
