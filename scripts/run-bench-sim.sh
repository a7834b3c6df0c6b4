#!/usr/bin/env bash
# The wire-level bench: the robot's program, unchanged, runs a simulated
# treatment against the plant served as its own process (dentibot-plant) on
# the wall clock -- the Meca500 on loopback TCP, the ATI board and the
# handpiece drive on a Unix-socket CAN bus, the pots as an IIO tree with its
# buffered device, the foot switch as a FIFO that the simulated dentist
# presses. It starts both, waits until the dentist ends the treatment, stops
# the robot program (a controlled stop) and then the plant, and prints both
# summaries and the state timeline. docs/wire-bench.md.
#   scripts/run-bench-sim.sh [--file SX,S1,S2] [--seed N] [--sensors ideal|realistic] [--config FILE]
#                            [--timeout S] [--bin BUILD_DIR] [--out DIR] [--plant-priority N] [--fault KIND@T]
#                            [--no-build]
# --fault KIND@T: the plant injects a fault on the wire T s into the
# controller's loop (dentibot-plant --help lists them) and the script ends
# when the plant has reported the controller's reaction (scripts/run-wire-faults.sh
# runs every kind).
# --plant-priority N runs the plant SCHED_FIFO N where that is permitted (the
# robot program's own priority is its configuration's [rt] priority).
# Everything is written to out/bench-sim/ (robot.log, plant.log, telemetry.csv, replay.log); the
# robot records its black box where config/plant.toml says (out/bench-sim/blackbox/) and the
# script replays it after the run.
set -euo pipefail
cd "$(dirname "$0")/.."
files=SX,S1,S2 seed=1 sensors=realistic config=config/plant.toml timeout=300 build=1 bin=build/host-release
out=out/bench-sim plant_priority=0 fault=""
while [ $# -gt 0 ]; do
  case $1 in
    --file) files=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --sensors) sensors=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --plant-priority) plant_priority=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --fault) fault=$2; shift 2 ;;
    *) echo "run-bench-sim.sh: unknown option $1 (--file --seed --sensors --config --timeout --bin --out --plant-priority --fault --no-build)" >&2
       exit 2 ;;
  esac
done
if [ "$build" = 1 ]; then
  scripts/install-deps.sh
  cmake --preset host-release >/dev/null
  cmake --build --preset host-release --target dentibot dentibot-plant dentibot-telemetry
fi
robot=$bin/firmware/robot_root/dentibot
plant=$bin/firmware/sim_root/dentibot-plant
viewer=$bin/tools/dentibot-telemetry
mkdir -p "$out"
rm -f "$out/robot.log" "$out/plant.log" "$out/telemetry.csv"
"$robot" check-config "$config" > /dev/null
# Telemetry: the first destination for the viewer, the second for the plant's dentist.
dests=$(sed -n 's/^destinations *= *\[\(.*\)\].*/\1/p' "$config" | tr -d ' "')
viewer_at=${dests%%,*}
dentist_at=${dests#*,}; dentist_at=${dentist_at%%,*}
[ -n "$dentist_at" ] && [ "$dentist_at" != "$viewer_at" ] || { echo "run-bench-sim.sh: $config: [telemetry] destinations needs two addresses (viewer, the plant's dentist)" >&2; exit 2; }
# The folders the configuration names for the sockets, the IIO tree and the FIFO.
for key in interface sysfs_root dev_root path; do
  v=$(sed -n "s/^$key *= *\"\(unix:\)\{0,1\}\([^\"]*\)\".*/\2/p" "$config" | head -1)
  [ -n "$v" ] && mkdir -p "$(dirname "$v")"
done
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
rt=()
if [ "$plant_priority" -gt 0 ] && chrt -f "$plant_priority" true 2>/dev/null; then rt=(chrt -f "$plant_priority"); fi
fault_opt=()
[ -n "$fault" ] && fault_opt=(--fault "$fault")
"${rt[@]}" "$plant" --config "$config" --file "$files" --seed "$seed" --sensors "$sensors" --dentist-telemetry "$dentist_at" \
  "${fault_opt[@]}" > "$out/plant.log" 2>&1 &
plant_pid=$!; pids+=("$plant_pid")
if [ -x "$viewer" ]; then
  "$viewer" --listen "$viewer_at" --csv "$out/telemetry.csv" -q > "$out/telemetry.log" 2>&1 &
  pids+=($!)
fi
sleep 0.5
kill -0 "$plant_pid" 2>/dev/null || { echo "run-bench-sim.sh: dentibot-plant did not start:"; cat "$out/plant.log"; exit 3; }
"$robot" run --config "$config" > "$out/robot.log" 2>&1 &
robot_pid=$!; pids+=("$robot_pid")
echo "dentibot run (pid $robot_pid) against dentibot-plant (pid $plant_pid); files $files, seed $seed; logs in $out/"
start=$SECONDS
# The end: the dentist ends the treatment or takes over from a frozen
# controller (0.5 s after the FREEZE, as in-process), or (--fault) the plant
# has reported the controller's reaction to the fault.
ended() {
  if [ -n "$fault" ]; then
    grep -q "^fault: " "$out/plant.log"
  else
    grep -qE "treatment ended by the dentist|the dentist takes over" "$out/plant.log"
  fi
}
until ended; do
  if ! kill -0 "$robot_pid" 2>/dev/null; then echo "run-bench-sim.sh: dentibot run ended before the treatment did"; break; fi
  if [ $((SECONDS - start)) -ge "$timeout" ]; then echo "run-bench-sim.sh: no end of treatment within $timeout s"; break; fi
  sleep 0.5
done
kill -INT "$robot_pid" 2>/dev/null || true
robot_status=0; wait "$robot_pid" || robot_status=$?
kill -INT "$plant_pid" 2>/dev/null || true
wait "$plant_pid" || true
for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
wait 2>/dev/null || true
trap - EXIT
echo "--- dentibot run (exit $robot_status):"
grep -v "^  t " "$out/robot.log" | sed -n '/^running the procedure/,$p'
grep -m1 -E "^  t .* freeze " "$out/robot.log" | sed 's/^/first FREEZE: /' || true
echo "--- dentibot-plant:"
grep -E "the dentist presses|treatment ended|the dentist takes over|^state timeline|^  +[0-9.]+ s  [a-z-]+ +-> |^plant truth|^dentibot-plant: stopped" "$out/plant.log"
# The run's black box, rerun through the controller core (docs/blackbox.md).
replay_status=0
bb=$(sed -n 's/^black box: \(.*\.dbbx\) (synced.*/\1/p' "$out/robot.log" | head -1)
if [ -n "$bb" ]; then
  echo "--- dentibot replay $bb:"
  "$robot" replay "$bb" > "$out/replay.log" 2>&1 || replay_status=$?
  grep -E "tick records|^replay:" "$out/replay.log"
fi
if [ -n "$fault" ]; then
  grep "^fault: " "$out/plant.log" || { echo "run-bench-sim.sh: no report of the fault's reaction"; exit 1; }
  [ "$replay_status" -eq 0 ]
else
  grep -q "treatment ended by the dentist" "$out/plant.log" && [ "$robot_status" -eq 0 ] && [ "$replay_status" -eq 0 ]
fi
