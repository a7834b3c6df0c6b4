#!/usr/bin/env bash
# Installs the build and test dependencies from Debian 12's packages.
#   scripts/install-deps.sh            build, run and test on this host
#   scripts/install-deps.sh --vcan     also the qemu guest of the SocketCAN and PREEMPT_RT suites
#                                      (tests/vcan: qemu, a static busybox, can-utils, cyclictest)
#   scripts/install-deps.sh --cross    also the aarch64 and armhf cross compilers, qemu-user, and the
#                                      target libraries unpacked under build/ (toolchain/fetch-target-root.sh)
#   scripts/install-deps.sh --without-ct   all but the host desktop programs' packages: the CT
#                                      pipeline's ITK and VTK, the GUI's Qt 6, Xvfb (for the cross
#                                      builds and the main job, which build neither)
#   scripts/install-deps.sh --only-ct  only those (.ci's test run installs them beside the cross builds)
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(build-essential cmake ninja-build pkg-config
      libeigen3-dev libccd-dev libgtest-dev libgmock-dev libbenchmark-dev
      liborocos-kdl-dev gnuplot-nox libcli11-dev libtomlplusplus-dev zlib1g-dev libpng-dev)
# The host desktop programs: the preoperative CT pipeline (tools/canal: ITK,
# VTK), the supervision GUI (gui/: Qt 6 widgets, VTK), and Xvfb with a font
# for their offscreen renders and headless tests.
ct_pkgs=(libinsighttoolkit5-dev libvtk9-dev qt6-base-dev fonts-dejavu-core xvfb xauth)
cross=0
ct=1
for arg in "$@"; do
  case "$arg" in
    --without-ct) ct=0 ;;
    --only-ct) pkgs=(); ct=1 ;;
    --vcan) pkgs+=(qemu-system-x86 busybox-static can-utils rt-tests iproute2 cpio kmod binutils xz-utils) ;;
    --cross) pkgs+=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user); cross=1 ;;
    *) echo "install-deps: unknown option $arg (--vcan, --cross, --without-ct, --only-ct)" >&2; exit 2 ;;
  esac
done
[ $ct = 1 ] && pkgs+=("${ct_pkgs[@]}")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if [ $cross = 1 ]; then
  for arch in arm64 armhf; do
    [ -f "build/target-root-$arch/usr/include/gtest/gtest.h" ] && [ -f "build/target-root-$arch/usr/include/zlib.h" ] &&
      [ -f "build/target-root-$arch/usr/include/libpng16/png.h" ] ||
      toolchain/fetch-target-root.sh "$arch"
  done
fi
