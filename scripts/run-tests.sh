#!/usr/bin/env bash
# Installs the dependencies, builds and runs every test suite: host-debug
# (assertions on) and host-asan (address + undefined-behaviour sanitizers).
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
