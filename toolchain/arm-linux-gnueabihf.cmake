# Cross toolchain for the 32-bit ARM RT-PREEMPT Linux target (Debian 12 armhf: ARMv7-A, VFPv3-D16, hard float).
#
# Host packages: g++-arm-linux-gnueabihf qemu-user. Target libraries are
# unpacked into DENTIBOT_TARGET_ROOT by toolchain/fetch-target-root.sh armhf (no
# multiarch on the host). Tests run under qemu-arm through
# CMAKE_CROSSCOMPILING_EMULATOR; their timings mean nothing there.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_LIBRARY_ARCHITECTURE arm-linux-gnueabihf)

if(NOT DEFINED DENTIBOT_TARGET_ROOT)
  if(DEFINED ENV{DENTIBOT_TARGET_ROOT})
    set(DENTIBOT_TARGET_ROOT "$ENV{DENTIBOT_TARGET_ROOT}")
  else()
    set(DENTIBOT_TARGET_ROOT "${CMAKE_CURRENT_LIST_DIR}/../build/target-root-armhf")
  endif()
endif()
get_filename_component(DENTIBOT_TARGET_ROOT "${DENTIBOT_TARGET_ROOT}" ABSOLUTE)
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES DENTIBOT_TARGET_ROOT)

# Same CPU flags in every translation unit (Eigen's alignment depends on
# them): Debian armhf's baseline, as the compiler's defaults are. -Wno-psabi:
# GCC notes that passing some aggregates changed in GCC 7.1; everything here
# is built by one compiler.
set(CMAKE_C_FLAGS_INIT "-march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard -Wno-psabi")
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard -Wno-psabi")

set(CMAKE_FIND_ROOT_PATH "${DENTIBOT_TARGET_ROOT}" /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(CMAKE_CROSSCOMPILING_EMULATOR
    qemu-arm -L /usr/arm-linux-gnueabihf
    -E LD_LIBRARY_PATH=/usr/arm-linux-gnueabihf/lib:${DENTIBOT_TARGET_ROOT}/usr/lib/arm-linux-gnueabihf)
