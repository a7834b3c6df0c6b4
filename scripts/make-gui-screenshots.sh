#!/usr/bin/env bash
# The screenshots of docs/gui.md, headless under Xvfb: the four-file
# treatment of docs/procedure.md recorded and replayed at four moments (checked by tests/programs/
# gui_shot_check), and the live window beside `dentibot sim --real-time`
# while the feed runs and after it stopped (the status log gives how soon
# STALE was flagged). Writes docs/gui/ (replaces its PNGs) and prints the
# checks' and the log's lines.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset host-release -DDENTIBOT_BUILD_GUI=ON >/dev/null
cmake --build --preset host-release --target dentibot dentibot-sim dentibot-gui dentibot-blackbox gui_shot_check
b=build/host-release
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
x() { xvfb-run -a -s "-screen 0 1600x1000x24" "$@"; }
# A4 at seed 5 on the plant whose lateral friction reaches the handpiece rigidly, with the Reverse on
# the torque threshold alone: its S2 round freezes, which the window's FREEZE view needs (on the
# default plant the treatment ends well; docs/file-model.md).
"$b/firmware/robot_root/dentibot" sim --procedure --canal A4 --file SX,S1,S2 --depth -1 --kf 0 --duration 300 \
  --seed 5 --side-friction rigid --reverse-prediction 0 \
  --blackbox "$work/main.dbbx" --out "$work/sim" >/dev/null || test $? -eq 1  # exit 1: its S2 round froze
mkdir "$work/replay" "$work/live"
x "$b/gui/dentibot-gui" --replay "$work/main.dbbx" --screenshots "$work/replay" --at 6,42.5,118,157.3 | grep "^screenshot "
"$b/tools/dentibot-blackbox" "$work/main.dbbx" csv --fields tick,out.state --out "$work/states.csv" >/dev/null
"$b/tests/gui_shot_check" "$work/replay" "$work/states.csv"
x "$b/gui/dentibot-gui" --listen 127.0.0.1:7657 --canal A1 --status-log "$work/status.csv" --for 9 \
  --screenshots "$work/live" --at 5,8.5 >"$work/live.out" 2>&1 &
gui=$!
sleep 1.5
"$b/firmware/robot_root/dentibot" sim --procedure --canal A1 --file S1 --depth -1 --kf 0 --duration 5 --real-time \
  --telemetry 127.0.0.1:7657 --out "$work/livesim" >/dev/null
wait "$gui"
grep "^screenshot " "$work/live.out"
cat "$work/status.csv"
mkdir -p docs/gui
rm -f docs/gui/*.png
cp "$work/replay/shot-0006.00.png" docs/gui/replay-insertion.png
cp "$work/replay/shot-0042.50.png" docs/gui/replay-reverse.png
cp "$work/replay/shot-0118.00.png" docs/gui/replay-apex-warning.png
cp "$work/replay/shot-0157.30.png" docs/gui/replay-frozen.png
cp "$work/live/shot-0005.00.png" docs/gui/live.png
cp "$work/live/shot-0008.50.png" docs/gui/live-stale.png
echo "wrote docs/gui/*.png"
