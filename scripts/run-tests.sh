#!/usr/bin/env bash
# Installs the dependencies, builds and runs every test suite:
#   host-debug      every test, assertions on, the qemu guests' SocketCAN and
#                   PREEMPT_RT suites included (tests/vcan)
#   host-asan       address + undefined-behaviour sanitizers at -O1, without
#                   the long closed-loop runs (label "long")
#   fuzz            each libFuzzer target for 15 s (scripts/run-fuzz.sh, docs/fuzzing.md)
#   aarch64, armhf  the whole product cross-compiled, its unit tests under
#                   qemu-user (without the labels long, spawns, qemu, benchmark)
# Each stage prints its duration.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --vcan --cross
jobs=$(nproc)
stage_start=$SECONDS
stage() { echo "=== $1 ($((SECONDS - stage_start)) s since the start)"; }
for preset in host-debug host-asan; do
  stage "${preset}: configure and build"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  stage "${preset}: test"
  ctest --preset "${preset}" -j "${jobs}"
done
stage "fuzz: each libFuzzer target for 15 s"
scripts/run-fuzz.sh 15
for preset in aarch64-test armhf-test; do
  stage "${preset}: configure and cross-build"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  stage "${preset}: unit tests under qemu-user"
  ctest --preset "${preset}" -j "${jobs}"
done
stage "all suites passed"
