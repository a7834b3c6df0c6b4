# Cross toolchain for the aarch64 RT-PREEMPT Linux target (Debian 12 arm64).
#
# Host packages: g++-aarch64-linux-gnu qemu-user. Target libraries are
# unpacked into DENTIBOT_TARGET_ROOT by toolchain/fetch-target-root.sh arm64 (no
# multiarch on the host). Tests run under qemu-aarch64 through
# CMAKE_CROSSCOMPILING_EMULATOR; their timings mean nothing there.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

if(NOT DEFINED DENTIBOT_TARGET_ROOT)
  if(DEFINED ENV{DENTIBOT_TARGET_ROOT})
    set(DENTIBOT_TARGET_ROOT "$ENV{DENTIBOT_TARGET_ROOT}")
  else()
    set(DENTIBOT_TARGET_ROOT "${CMAKE_CURRENT_LIST_DIR}/../build/target-root-arm64")
  endif()
endif()
get_filename_component(DENTIBOT_TARGET_ROOT "${DENTIBOT_TARGET_ROOT}" ABSOLUTE)
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES DENTIBOT_TARGET_ROOT)

# Same CPU flags in every translation unit (Eigen's alignment depends on them).
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a72")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a72")

set(CMAKE_FIND_ROOT_PATH "${DENTIBOT_TARGET_ROOT}" /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(CMAKE_CROSSCOMPILING_EMULATOR
    qemu-aarch64 -L /usr/aarch64-linux-gnu
    -E LD_LIBRARY_PATH=/usr/aarch64-linux-gnu/lib:${DENTIBOT_TARGET_ROOT}/usr/lib/aarch64-linux-gnu)
