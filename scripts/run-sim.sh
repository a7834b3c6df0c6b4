#!/usr/bin/env bash
# Installs the dependencies, builds the release preset and runs the main job:
# a simulated procedure (SPEC 8) on the acrylic canal A1 with an S1 file while
# the patient moves on the alignment circle at 2.5 mm/s -- no hardware
# needed. It prints the state timeline and writes out/sim/. The flexibility
# gain is 0 here: with the published 0.8 N/mm the hybrid scheme is unstable
# in a rigid canal (docs/experiments/README.md). Extra arguments are passed
# on to `dentibot sim` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release --target dentibot dentibot-sim
exec build/host-release/firmware/robot_root/dentibot sim --procedure --canal A1 --file S1,S2,F1,F2 --depth -1 --kf 0 \
  --duration 150 --out out/sim "$@"
