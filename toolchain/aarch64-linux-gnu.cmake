# Cross toolchain for the aarch64 RT-PREEMPT Linux target (Debian 12 arm64).
#
# Host packages: g++-aarch64-linux-gnu qemu-user. Target libraries are
# unpacked into DENTIBOT_TARGET_ROOT by toolchain/fetch-target-root.sh arm64 (no
# multiarch on the host). Tests run under qemu-aarch64 through
# CMAKE_CROSSCOMPILING_EMULATOR; their timings mean nothing there.
set(DENTIBOT_TRIPLET aarch64-linux-gnu)
set(DENTIBOT_PROCESSOR aarch64)
set(DENTIBOT_DEBIAN_ARCH arm64)
set(DENTIBOT_QEMU qemu-aarch64)
set(DENTIBOT_CPU_FLAGS "-mcpu=cortex-a72")
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
