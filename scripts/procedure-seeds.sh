#!/usr/bin/env bash
# The simulated treatment of the README's main job over several seeds, as
# one Markdown table (docs/procedure.md): per seed the rounds that reached
# their working length, Reverse events, HrcWait visits, when the dentist
# ended the treatment, the FREEZE if any, the true max apical force, the
# file, and how the file lined up with the canal's path (plant truth).
#   scripts/procedure-seeds.sh [--canal A1] [--file SX,S1,S2] [--seeds "1 2 3 4 5"] [--duration 600] [--bin DIR]
# Needs a built dentibot (build/host-release by default); writes its runs'
# outputs under a temporary directory and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/sim-seeds.sh
canal=A1 files=SX,S1,S2 seeds="1 2 3 4 5" duration=600 bin=build/host-release
while [ $# -gt 0 ]; do
  case "$1" in
    --canal) canal=$2; shift 2 ;;
    --file) files=$2; shift 2 ;;
    *) sim_seeds_option procedure-seeds.sh "$1" "${2-}"; shift 2 ;;
  esac
done
sim_seeds_start procedure-seeds.sh "$bin"
rounds=$(awk -F, '{ print NF }' <<<"$files")
echo "\`$dentibot sim --procedure --canal $canal --file $files --depth -1 --kf 0 --duration $duration --seed N --out DIR\`"
echo
echo "| seed | rounds to their working length | Reverse events | HrcWait visits | treatment ended | FREEZE | max apical force [N] | file | offset RMS / max [mm] | tilt RMS / max [deg] | deepest true tip [mm] |"
echo "|---:|---:|---:|---:|---:|---|---:|---|---:|---:|---:|"
for s in $seeds; do
  out=$tmp/$s
  mkdir -p "$out"
  status=0
  "$dentibot" sim --procedure --canal "$canal" --file "$files" --depth -1 --kf 0 --duration "$duration" --seed "$s" \
    --out "$out" > "$out/log.txt" 2>&1 || status=$?
  if [ "$status" -gt 1 ]; then
    echo "procedure-seeds.sh: seed $s: dentibot sim exited with $status:" >&2
    tail -5 "$out/log.txt" >&2
    exit 1
  fi
  log=$out/log.txt
  apex=$(grep -c "(apex-reached" "$log" || true)
  reverse=$(grep -c -- "-> reverse " "$log" || true)
  hrc=$(grep -c -- "-> hrc-wait " "$log" || true)
  ended=$(awk '/treatment ended by the dentist/ { printf "%.2f s", $1 }' "$log")
  freeze=$(awk '/-> frozen / { printf "%.2f s", $1 }' "$log")
  reason=$(awk -F, 'NR == 2 { print $16 }' "$out/summary.csv")
  [ -n "$freeze" ] && freeze="$freeze ($reason)"
  final=$(grep "^final state" "$log")
  force=$(sed -E 's/.*max apical force ([0-9.]+) N.*/\1/' <<<"$final")
  file=$(sed -E 's/.*; (file [a-z]+)$/\1/' <<<"$final")
  awk -F, -v s="$s" -v a="$apex/$rounds" -v r="$reverse" -v h="$hrc" -v e="${ended:-—}" -v f="${freeze:-none}" \
    -v af="$force" -v fl="${file#file }" 'NR == 2 {
      printf "| %s | %s | %s | %s | %s | %s | %s | %s | %.3f / %.3f | %.2f / %.2f | %.2f |\n",
             s, a, r, h, e, f, af, fl, $24, $25, $26, $27, $28 }' "$out/summary.csv"
done
