#!/usr/bin/env bash
# Installs the dependencies, builds and runs every test suite:
#   host-debug      every test, assertions on, the qemu guests' SocketCAN and
#                   PREEMPT_RT suites included (tests/vcan)
#   host-asan       address + undefined-behaviour sanitizers at -O1, without
#                   the long closed-loop runs (label "long")
#   fuzz            each libFuzzer target for 12 s (scripts/run-fuzz.sh, docs/fuzzing.md)
#   aarch64, armhf  the whole product cross-compiled, its unit tests under
#                   qemu-user (without the labels long, spawns, qemu, benchmark)
# Each stage prints its duration.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --vcan --cross
jobs=$(nproc)
stage_start=$SECONDS
stage() { echo "=== $1 ($((SECONDS - stage_start)) s since the start)"; }
# build_and_test PRESET WHAT: configure, build and run the preset's tests.
build_and_test() {
  stage "$1: configure and build"
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1" -j "${jobs}"
  stage "$1: $2"
  ctest --preset "$1" -j "${jobs}"
}
build_and_test host-debug "test"
build_and_test host-asan "test"
stage "fuzz: each libFuzzer target for 12 s"
scripts/run-fuzz.sh 12
build_and_test aarch64-test "unit tests under qemu-user"
build_and_test armhf-test "unit tests under qemu-user"
stage "all suites passed"
