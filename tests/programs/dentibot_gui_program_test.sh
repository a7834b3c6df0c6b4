#!/usr/bin/env bash
# dentibot-gui as its users call it: bad input, a recorded procedure
# replayed headless under Xvfb with screenshots checked (the canal and the
# file visible where drawn, the state label the black box's), and the live
# feed from `dentibot sim --real-time --telemetry` flagged STALE within
# 200 ms of its last record.
#   dentibot_gui_program_test.sh DENTIBOT_GUI SOURCE_DIR DENTIBOT DENTIBOT_BLACKBOX GUI_SHOT_CHECK
source "$(dirname "$0")/check.sh"
dentibot=$3
blackbox=$4
shot_check=$5
if ! command -v xvfb-run >/dev/null; then
  echo "FAIL xvfb-run is not installed (scripts/install-deps.sh installs it)"; exit 1
fi
x() { xvfb-run -a -s "-screen 0 1600x1000x24" "$@"; }

check "one of --replay and --listen" 2 "give one of --replay FILE and --listen ADDR:PORT" "$bin"
check "a missing black box is named" 2 "/nonexistent.dbbx" "$bin" --replay /nonexistent.dbbx
echo "not a black box" > "$tmp/junk.dbbx"
check "what is not a black box is refused" 2 "junk.dbbx" "$bin" --replay "$tmp/junk.dbbx"
check "a bad address is refused" 2 "--listen" "$bin" --listen 127.0.0.1
check "an unknown canal is named" 2 "--canal Z9: neither a pre-clinical model" env DISPLAY=:99 "$bin" --listen 127.0.0.1:7611 --canal Z9
check "a replay takes its canal from the file" 2 "a replay takes its geometry and canal from the black box" \
  "$bin" --replay "$tmp/junk.dbbx" --canal A1
check "a stale bound beyond 1 s is refused" 2 "stale-after-ms" "$bin" --listen 127.0.0.1:7611 --stale-after-ms 5000
echo "solid x" > "$tmp/mesh.obj"
check "a mesh of another format is refused" 2 "a canal mesh is .stl, .vtp" "$bin" --listen 127.0.0.1:7611 --mesh "$tmp/mesh.obj"

# A procedure recorded by the simulator, replayed headless.
check "the simulator records a procedure" 0 "black box .*run.dbbx: [0-9]+ ticks recorded, 0 lost" \
  "$dentibot" sim --procedure --canal A1 --file S1 --depth -1 --kf 0 --duration 30 --blackbox "$tmp/run.dbbx" --out "$tmp/sim"
check "without a display it says how" 2 "xvfb-run" env -u DISPLAY -u WAYLAND_DISPLAY "$bin" --replay "$tmp/run.dbbx"
check "a screenshot after the run's end is refused" 2 "--at 99.00: after the run's end" \
  "$bin" --replay "$tmp/run.dbbx" --screenshots "$tmp" --at 99
mkdir "$tmp/shots"
check "screenshots of the replay" 0 "screenshot .*shot-0012.00.png at t 12.00 s: state cleaning-shaping" \
  x "$bin" --replay "$tmp/run.dbbx" --screenshots "$tmp/shots" --at 2,6,12
check "screenshots are never written over" 2 "exists" x "$bin" --replay "$tmp/run.dbbx" --screenshots "$tmp/shots" --at 2
"$blackbox" "$tmp/run.dbbx" csv --fields tick,out.state --out "$tmp/states.csv" >/dev/null 2>&1
check "the canal and the file are visible and the state is the recorded one" 0 "3 screenshots, 0 failures" \
  "$shot_check" "$tmp/shots" "$tmp/states.csv"

# The checks can fail: a state the black box did not record, and a file
# region moved to where nothing is drawn (the canal view's top left corner).
mkdir "$tmp/bad"
cp "$tmp/shots/"*.png "$tmp/bad/"
awk -F, 'NR == 1 { print; next } { print $1 ",5" }' "$tmp/states.csv" > "$tmp/states-wrong.csv"
check "a state label that is not the recorded state fails the check" 1 "the state label says \"insertion\", the black box" \
  "$shot_check" "$tmp/shots" "$tmp/states-wrong.csv"
awk -F, 'BEGIN { OFS = "," } NR == 1 { print; next } { $11 = $18 + 10; $12 = 30; $13 = $18 + 60; $14 = 80; print }' \
  "$tmp/shots/shots.csv" > "$tmp/bad/shots.csv"
check "a file region where no file is drawn fails the check" 1 "the file is not visible in its region" \
  "$shot_check" "$tmp/bad" "$tmp/states.csv"

# Live: the simulator's telemetry for 3 s, then nothing.
port=$((20000 + $$ % 20000))
mkdir "$tmp/live-shots"
x "$bin" --listen "127.0.0.1:$port" --canal A1 --status-log "$tmp/status.csv" --for 7 \
  --screenshots "$tmp/live-shots" --at 3,6.5 >"$tmp/gui.out" 2>&1 &
gui=$!
sleep 1.5
"$dentibot" sim --procedure --canal A1 --file S1 --duration 3 --real-time --telemetry "127.0.0.1:$port" --out "$tmp/live" >/dev/null 2>&1
wait "$gui"
check "the live window received the feed" 0 "record" cat "$tmp/gui.out"
check "the live feed was shown live" 0 ",flagged,live," cat "$tmp/status.csv"
stale_age() { awk -F, '$2 == "flagged" && $3 == "stale" { print $4; exit }' "$tmp/status.csv"; }
within() { awk -v a="$(stale_age)" 'BEGIN { if (a == "" || a > 0.2) { print "flagged stale after " a " s"; exit 1 } print "flagged stale " a " s after the last record" }'; }
check "a feed that stops is flagged stale within 200 ms" 0 "flagged stale 0\.[0-9]+ s after the last record" within
check "the live screenshot while the feed runs says LIVE" 0 "^3\.000,.*\"LIVE 127" cat "$tmp/live-shots/shots.csv"
check "the one after it stopped says STALE" 0 "^6\.500,.*\"STALE - no record for" cat "$tmp/live-shots/shots.csv"
report
