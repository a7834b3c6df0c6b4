#!/usr/bin/env bash
# Installs the dependencies, builds the release preset and runs the main job:
# a simulated closed-loop run of the controller (no hardware needed).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release --target dentibot
exec build/host-release/firmware/dentibot sim --out out/sim "$@"
