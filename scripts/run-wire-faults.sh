#!/usr/bin/env bash
# Faults on the wire, one round each: the robot's program, unchanged, runs
# against dentibot-plant (scripts/run-bench-sim.sh), which injects the fault
# 5 s into the controller's loop (during the first insertion) and reports
# the reaction the controller's telemetry shows and its latency. Each row is
# judged against the reaction docs/wire-faults.md documents and its bound;
# each round's black box must replay bit for bit.
#   scripts/run-wire-faults.sh [--bin BUILD_DIR] [--out DIR] [--no-build] [KIND ...]
# Writes DIR/faults.csv and DIR/faults.md (default out/wire-faults/); each
# round's logs in DIR/KIND/. Exit status: 0 every row as documented; 1 not.
set -uo pipefail
cd "$(dirname "$0")/.."
bin=build/host-release out=out/wire-faults build=1 kinds=()
while [ $# -gt 0 ]; do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    -*) echo "run-wire-faults.sh: unknown option $1 (--bin --out --no-build)" >&2; exit 2 ;;
    *) kinds+=("$1"); shift ;;
  esac
done
# The documented reaction of each fault: verdict, reason (a regex) and the
# bound on its latency in ms (docs/wire-faults.md says why each); "none":
# harmless, the verdict stays OK for the 3 s the plant watches.
declare -A verdict reason bound
expect() { verdict[$1]=$2; reason[$1]=$3; bound[$1]=$4; }
expect tcp-disconnect   freeze "stale-arm|arm-error" 40
expect tcp-half-open    freeze "stale-arm"           40
expect arm-stall        freeze "stale-arm"           40
expect arm-garbage      none   ""                    3000
expect arm-over-long    none   ""                    3000
expect can-lost         freeze "stale-wrench"        40
expect can-duplicated   none   ""                    3000
expect can-reordered    none   ""                    3000
expect can-truncated    none   ""                    3000
expect ati-reset        freeze "stale-wrench|wrench-device" 40
expect pots-stale       freeze "stale-ptm"           40
expect foot-switch-gone hrc    "operator-input-lost" 20
[ ${#kinds[@]} -gt 0 ] || kinds=(tcp-disconnect tcp-half-open arm-stall arm-garbage arm-over-long can-lost can-duplicated
                                  can-reordered can-truncated ati-reset pots-stale foot-switch-gone)
if [ "$build" = 1 ]; then
  scripts/install-deps.sh
  cmake --preset host-release >/dev/null
  cmake --build --preset host-release --target dentibot dentibot-plant dentibot-telemetry
fi
mkdir -p "$out"
# The bounds are the robot's: its two-tick data age and 20 ms lateness,
# not the bench profile that config/plant.toml adds for a non-real-time
# host (docs/timing-faults.md). The rounds run on a copy without it.
config=$out/plant-robot-timing.toml
grep -vE '^(max_data_age_ms|max_tick_lateness_ms) *=' config/plant.toml > "$config" \
  || { echo "run-wire-faults.sh: cannot write $config" >&2; exit 3; }
csv=$out/faults.csv md=$out/faults.md
echo "fault,expected,bound_ms,verdict,reason,latency_ms,state,replay,as_documented" > "$csv"
{
  echo "| fault | expected | bound | seen | latency | state then | replay | as documented |"
  echo "|---|---|---:|---|---:|---|---|---|"
} > "$md"
failed=0
n=0
for k in "${kinds[@]}"; do
  n=$((n + 1))
  [ -n "${verdict[$k]:-}" ] || { echo "run-wire-faults.sh: no documented reaction for $k" >&2; exit 2; }
  echo "[$n/${#kinds[@]}] $k"
  # This machine is not real-time: a round whose controller froze on a
  # timing fault before the fault came says nothing of it, and is run again
  # (twice at most).
  for attempt in 1 2 3; do
    rm -rf "$out/$k"
    scripts/run-bench-sim.sh --no-build --bin "$bin" --config "$config" --file S1 --fault "$k@5" --timeout 150 --out "$out/$k" \
      > "$out/$k.txt" 2>&1
    line=$(grep -m1 "^fault: " "$out/$k/plant.log" || true)
    [[ $line == *"this round says nothing of it"* ]] || break
    echo "    (attempt $attempt: $line)"
  done
  replay=$(grep -m1 "^replay:" "$out/$k/replay.log" 2>/dev/null | sed 's/^replay: //' || true)
  [ -n "$replay" ] || replay="none"
  seen_v="" seen_r="" latency="" state=""
  if [[ $line =~ :\ ([a-z]+)\ \(([a-z-]+)\)\ after\ ([0-9.]+)\ ms\;\ the\ controller\'s\ state\ ([a-z-]+) ]]; then
    seen_v=${BASH_REMATCH[1]}; seen_r=${BASH_REMATCH[2]}; latency=${BASH_REMATCH[3]}; state=${BASH_REMATCH[4]}
  elif [[ $line =~ no\ reaction\ within\ 3\ s\ \(verdict\ ok,\ state\ ([a-z-]+)\) ]]; then
    seen_v=none; seen_r=""; state=${BASH_REMATCH[1]}
  fi
  ok=no
  if [ "${verdict[$k]}" = none ]; then
    [ "$seen_v" = none ] && [[ $replay == all*reproduced* ]] && ok=yes
  elif [ "$seen_v" = "${verdict[$k]}" ] && [[ $seen_r =~ ^(${reason[$k]})$ ]] &&
       awk -v l="$latency" -v b="${bound[$k]}" 'BEGIN { exit !(l != "" && l + 0 <= b + 0) }' &&
       [[ $replay == all*reproduced* ]]; then
    ok=yes
  fi
  [ "$ok" = yes ] || failed=$((failed + 1))
  [ -n "$line" ] || line="(no report: $(tail -1 "$out/$k.txt"))"
  echo "    $line; replay: $replay; as documented: $ok"
  echo "$k,${verdict[$k]} (${reason[$k]}),${bound[$k]},${seen_v:-none},${seen_r:-none},${latency:-},${state:-},\"$replay\",$ok" >> "$csv"
  if [ "${verdict[$k]}" = none ]; then expected="none: OK throughout"; bound_text="3 s watched"; else
    expected="${verdict[$k]^^} (${reason[$k]//|/ or })"; bound_text="${bound[$k]} ms"; fi
  if [ "$seen_v" = none ]; then seen="none: OK for 3 s"; lat="-"; else seen="${seen_v^^} (${seen_r:-?})"; lat="${latency:--} ms"; fi
  echo "| $k | $expected | $bound_text | $seen | $lat | ${state:--} | ${replay%% (*} | $ok |" >> "$md"
done
echo "wrote $csv, $md"
[ "$failed" -eq 0 ]
