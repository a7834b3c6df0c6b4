# The black box (docs/blackbox.md): the tap on the controller core's
# devices, the tick record and its file, the writer thread, the reader and
# the replay. The robot and the simulator both record through it; `dentibot
# replay` and `dentibot-blackbox` read it.
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# The build identity, regenerated at every build (cmake/build_identity.cmake).
set(DENTIBOT_BUILD_IDENTITY_CPP ${CMAKE_CURRENT_BINARY_DIR}/build_identity.cpp)
add_custom_target(dentibot_build_identity
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${DENTIBOT_BUILD_IDENTITY_CPP}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -DBUILD_TYPE=$<IF:$<CONFIG:>,none,$<CONFIG>> -DPROCESSOR=${CMAKE_SYSTEM_PROCESSOR}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_identity.cmake
  BYPRODUCTS ${DENTIBOT_BUILD_IDENTITY_CPP}
  COMMENT "build identity")

add_library(dentibot_blackbox STATIC
  src/tick_record.cpp
  src/config_text.cpp
  src/recorder.cpp
  src/blackbox_file.cpp
  src/replay.cpp
  ${DENTIBOT_BUILD_IDENTITY_CPP}
)
add_dependencies(dentibot_blackbox dentibot_build_identity)
add_library(dentibot::blackbox ALIAS dentibot_blackbox)
target_include_directories(dentibot_blackbox PUBLIC include)
target_link_libraries(dentibot_blackbox PUBLIC dentibot::firmware ZLIB::ZLIB Threads::Threads)
dentibot_product_target(dentibot_blackbox)
