#!/usr/bin/env bash
# The supervision GUI beside a simulated procedure, live (docs/gui.md):
# installs what it needs, builds dentibot and dentibot-gui, opens the window
# listening on 127.0.0.1:7600, and runs the README's main job paced to the
# wall clock with its telemetry sent there. The window stays open after the
# procedure, showing the feed as STALE; close it to quit. Needs a desktop
# (DISPLAY or WAYLAND_DISPLAY). Extra arguments go to `dentibot sim`
# (--seed N, for one; the duration is the main job's 150 s).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset host-release -DDENTIBOT_BUILD_GUI=ON >/dev/null
cmake --build --preset host-release --target dentibot dentibot-sim dentibot-gui
if [ -z "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  echo "run-gui: no display (DISPLAY is not set): run it on a desktop, or headless under xvfb-run -a" >&2
  exit 2
fi
gui=build/host-release/gui/dentibot-gui
dentibot=build/host-release/firmware/robot_root/dentibot
"$gui" --listen 127.0.0.1:7600 --canal A1 &
gui_pid=$!
trap 'kill "$gui_pid" 2>/dev/null || true' EXIT
sleep 1
mkdir -p out/gui-sim
"$dentibot" sim --procedure --canal A1 --file SX,S1,S2 --depth -1 --kf 0 --duration 150 \
  --real-time --telemetry 127.0.0.1:7600 --out out/gui-sim "$@"
echo "run-gui: the procedure ended; the window shows the feed as stale until it is closed"
wait "$gui_pid"
