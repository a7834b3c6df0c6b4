# Fails when the robot's program contains simulator code: any symbol of the
# dentibot::sim namespace or of the simulator's composition root.
#   cmake -DNM=<nm> -DBINARY=<dentibot> -P check_no_sim_code.cmake
set(pattern "dentibot::sim::|runSimulation|SimRunConfig|Meca500Emulator|AtiBoard")
execute_process(COMMAND ${NM} -C ${BINARY} COMMAND grep -E "${pattern}" OUTPUT_VARIABLE hits RESULT_VARIABLE rc)
if(hits)
  string(SUBSTRING "${hits}" 0 600 first)
  message(FATAL_ERROR "${BINARY} holds simulator symbols, e.g.:\n${first}")
endif()
# And it is the controller: the core's symbols are there.
execute_process(COMMAND ${NM} -C ${BINARY} COMMAND grep -c "dentibot::firmware::ControllerApp::runTask"
                OUTPUT_VARIABLE core OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT core GREATER 0)
  message(FATAL_ERROR "${BINARY} does not contain the controller core (ControllerApp::runTask); nm failed?")
endif()
message(STATUS "${BINARY}: the controller core, no simulator code")
