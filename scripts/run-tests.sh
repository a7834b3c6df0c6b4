#!/usr/bin/env bash
# Installs the dependencies, builds and runs every test suite: host-debug
# (assertions on), host-asan (address + undefined-behaviour sanitizers), then
# each libFuzzer target for 15 s (scripts/run-fuzz.sh, docs/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc)
for preset in host-debug host-asan; do
  echo "=== ${preset}: configure and build"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  echo "=== ${preset}: test"
  ctest --preset "${preset}" -j "${jobs}"
done
echo "=== fuzz: each libFuzzer target for 15 s"
scripts/run-fuzz.sh 15
