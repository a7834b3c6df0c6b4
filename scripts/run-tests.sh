#!/usr/bin/env bash
# Installs the dependencies, builds and runs every test suite:
#   host-release    every program and test optimised, the CT pipeline and the
#                   GUI included; first, alone on the machine, one treatment
#                   round of dentibot run against dentibot-plant (label
#                   "wire"), then every other test, the qemu guests' SocketCAN
#                   and PREEMPT_RT suites included (tests/vcan)
#   host-asan       address + undefined-behaviour sanitizers at -O0 (line tables
#                   only, -g1: their reports still name file and line), without
#                   the long closed-loop runs (labels "long", "sanitizer-slow")
#   fuzz            each libFuzzer target for 8 s (scripts/run-fuzz.sh, docs/fuzzing.md)
#   aarch64, armhf  the whole product cross-compiled, its unit tests under
#                   qemu-user (without the labels long, spawns, qemu, benchmark)
# The cross stages run first, while the CT pipeline's ITK and VTK (host
# stages only) install beside them. Each stage prints its duration. The
# host-debug preset (-Og) is for debugging at the desk; CI's sanitizer tree
# already builds the code unoptimised.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --vcan --cross --without-ct
mkdir -p build
ct_log=build/install-ct.log
scripts/install-deps.sh --only-ct >"$ct_log" 2>&1 &
ct_pid=$!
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
build_and_test aarch64-test "unit tests under qemu-user"
build_and_test armhf-test "unit tests under qemu-user"
stage "waiting for the CT pipeline's packages"
if ! wait "$ct_pid"; then
  cat "$ct_log" >&2
  echo "run-tests: installing the CT pipeline's packages failed ($ct_log)" >&2
  exit 1
fi
# The optimised tree: the wire-level bench alone on the machine first
# (nothing else running, the CT packages installed): one treatment round of
# the robot program against dentibot-plant on the wall clock, optimised as it
# must be to meet its task budgets (tests/programs/dentibot_plant_program_test.sh,
# docs/wire-bench.md); then every other test.
stage "host-release: configure and build"
cmake --preset host-release -DDENTIBOT_BUILD_CT_TOOLS=ON -DDENTIBOT_BUILD_GUI=ON >/dev/null
cmake --build --preset host-release -j "${jobs}"
stage "wire: one treatment round, dentibot run against dentibot-plant"
ctest --test-dir build/host-release -L wire --output-on-failure
stage "host-release: every other test"
ctest --test-dir build/host-release -LE wire -j "${jobs}" --output-on-failure
build_and_test host-asan "test"
stage "fuzz: each libFuzzer target for 8 s"
scripts/run-fuzz.sh 8
stage "all suites passed"
