# libFuzzer targets (the fuzz preset: clang, -fsanitize=fuzzer,address,undefined).
# scripts/run-fuzz.sh builds and runs each for a bounded time on its corpus
# under tests/fuzz/corpus/<target>/; docs/fuzzing.md says how to run them long.
set(DENTIBOT_FUZZ_TARGETS fuzz_meca500_codec fuzz_meca500_driver fuzz_can_drivers fuzz_canal_model fuzz_robot_config
    fuzz_candump_log fuzz_tcp_framing fuzz_telemetry_record fuzz_blackbox_file)
# The emulator's request codec is compiled in alone (not the whole simulator).
add_executable(fuzz_meca500_codec fuzz_meca500_codec.cpp ${PROJECT_SOURCE_DIR}/sim/src/meca500_text.cpp)
target_include_directories(fuzz_meca500_codec PRIVATE ${PROJECT_SOURCE_DIR}/sim/include)
target_link_libraries(fuzz_meca500_codec PRIVATE dentibot::drivers)
add_executable(fuzz_meca500_driver fuzz_meca500_driver.cpp)
target_link_libraries(fuzz_meca500_driver PRIVATE dentibot::drivers)
add_executable(fuzz_can_drivers fuzz_can_drivers.cpp)
target_link_libraries(fuzz_can_drivers PRIVATE dentibot::drivers)
add_executable(fuzz_canal_model fuzz_canal_model.cpp)
target_link_libraries(fuzz_canal_model PRIVATE dentibot::firmware)
add_executable(fuzz_robot_config fuzz_robot_config.cpp)
target_link_libraries(fuzz_robot_config PRIVATE dentibot::robot_root)
# The bench monitor's decoding is a host tool's library: its sources are
# compiled in here (the fuzz preset builds no tools).
add_executable(fuzz_candump_log fuzz_candump_log.cpp ${PROJECT_SOURCE_DIR}/tools/canmon/bus_monitor.cpp
               ${PROJECT_SOURCE_DIR}/tools/canmon/can_frame_bits.cpp)
target_include_directories(fuzz_candump_log PRIVATE ${PROJECT_SOURCE_DIR}/tools/canmon)
target_link_libraries(fuzz_candump_log PRIVATE dentibot::drivers)
# The telemetry receiver's accounting is a host tool's library: compiled in.
add_executable(fuzz_telemetry_record fuzz_telemetry_record.cpp ${PROJECT_SOURCE_DIR}/tools/telemetry/telemetry_feed.cpp)
target_include_directories(fuzz_telemetry_record PRIVATE ${PROJECT_SOURCE_DIR}/tools/telemetry)
target_link_libraries(fuzz_telemetry_record PRIVATE dentibot::firmware)
add_executable(fuzz_blackbox_file fuzz_blackbox_file.cpp)
target_link_libraries(fuzz_blackbox_file PRIVATE dentibot::blackbox)
add_executable(fuzz_tcp_framing fuzz_tcp_framing.cpp)
target_link_libraries(fuzz_tcp_framing PRIVATE dentibot::drivers)
foreach(t IN LISTS DENTIBOT_FUZZ_TARGETS)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../unit)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_all DEPENDS ${DENTIBOT_FUZZ_TARGETS})
