# Cross toolchain for the 32-bit ARM RT-PREEMPT Linux target (Debian 12 armhf: ARMv7-A, VFPv3-D16, hard float).
#
# Host packages: g++-arm-linux-gnueabihf qemu-user. Target libraries are
# unpacked into DENTIBOT_TARGET_ROOT by toolchain/fetch-target-root.sh armhf (no
# multiarch on the host). Tests run under qemu-arm through
# CMAKE_CROSSCOMPILING_EMULATOR; their timings mean nothing there.
set(DENTIBOT_TRIPLET arm-linux-gnueabihf)
set(DENTIBOT_PROCESSOR arm)
set(DENTIBOT_DEBIAN_ARCH armhf)
set(DENTIBOT_QEMU qemu-arm)
# Debian armhf's baseline, as the compiler's defaults are. -Wno-psabi: GCC
# notes that passing some aggregates changed in GCC 7.1; everything here is
# built by one compiler.
set(DENTIBOT_CPU_FLAGS "-march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard -Wno-psabi")
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
