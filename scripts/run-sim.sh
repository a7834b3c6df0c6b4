#!/usr/bin/env bash
# Installs the dependencies, builds the release preset and runs the main job:
# a simulated procedure (SPEC 8) on the acrylic canal A1 with its published
# files SX, S1 and S2 while the patient moves on the alignment circle at 2.5 mm/s
# -- no hardware needed. It prints the state timeline and writes out/sim/,
# with the run's black box (out/sim/blackbox.dbbx, replayed at the end:
# docs/blackbox.md). The flexibility gain is 0 here: with the published
# 0.8 N/mm the hybrid scheme is unstable in a rigid canal
# (docs/experiments/README.md). Extra arguments are passed on to
# `dentibot sim` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
# The main job needs neither the CT pipeline nor the GUI: without ITK, VTK
# and Qt it installs and builds faster (scripts/run-canal-phantoms.sh and
# scripts/run-gui.sh turn them back on).
scripts/install-deps.sh --without-ct
cmake --preset host-release -DDENTIBOT_BUILD_CT_TOOLS=OFF -DDENTIBOT_BUILD_GUI=OFF >/dev/null
cmake --build --preset host-release --target dentibot dentibot-sim
dentibot=build/host-release/firmware/robot_root/dentibot
mkdir -p out/sim
rm -f out/sim/blackbox.dbbx  # this script's own record of its previous run
status=0
"$dentibot" sim --procedure --canal A1 --file SX,S1,S2 --depth -1 --kf 0 \
  --duration 150 --out out/sim --blackbox out/sim/blackbox.dbbx "$@" || status=$?
if [ -f out/sim/blackbox.dbbx ]; then
  "$dentibot" replay out/sim/blackbox.dbbx | grep "^replay:" || status=$?
fi
exit "$status"
