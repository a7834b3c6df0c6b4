#!/usr/bin/env bash
# Ledges injected into the pre-clinical procedure (docs/fracture.md,
# "Ledges"): per canal model and injection time, `dentibot sim --ledge-at T`
# forms a ledge at the file tip's depth the first moment from T on that the
# file turns forward in the canal, and the table gives where it formed,
# whether and when the supervisor froze and on what, the largest true
# apical force and axial torque (the whole run), and whether S2 was
# passed. The last row sums them up.
#   scripts/injected-ledges.sh [--models "A1 ... B5"] [--at "30 60 90"]
#                              [--seeds "1"] [--jobs J] [--bin DIR] [-- OPTIONS]
# Defaults: every model, T = 30, 60 and 90 s, seed 1, J 2. OPTIONS go to
# every `dentibot sim` run (for example --ledge-check off). Needs a built
# dentibot (build/host-release by default); writes its runs' outputs under
# a temporary directory and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/sim-seeds.sh
seeds=1 duration=600 bin=build/host-release extra="" models="A1 A2 A3 A4 A5 B1 B2 B3 B4 B5" at="30 60 90" jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --) shift; extra="$*"; break ;;
    --models) models=$2; shift 2 ;;
    --at) at=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) sim_seeds_option injected-ledges.sh "$1" "${2-}"; shift 2 ;;
  esac
done
for t in $at; do
  if ! [[ $t =~ ^[0-9]+([.][0-9]+)?$ ]]; then
    echo "injected-ledges.sh: --at takes times in seconds, not '$t'" >&2
    exit 2
  fi
done
if ! [[ $jobs =~ ^[1-9][0-9]*$ ]]; then
  echo "injected-ledges.sh: --jobs takes a positive integer, not '$jobs'" >&2
  exit 2
fi
sim_seeds_start injected-ledges.sh "$bin"

# One run: its table row on stdout.
run_one() {
  local m=$1 s=$2 t=$3 out files
  out=$tmp/$m-$s-$t
  mkdir -p "$out"
  files=SX,S1,S2
  [ "${m:0:1}" = B ] && files=SX,S1,S2,F1,F2,F3
  # shellcheck disable=SC2086
  "$dentibot" sim --procedure --canal "$m" --file "$files" --depth -1 --kf 0 --seed "$s" --duration "$duration" \
    --ledge-at "$t" $extra > "$out/log.txt" 2>&1 || true
  if ! grep -q '^final state' "$out/log.txt"; then
    echo "injected-ledges.sh: the run of $m at seed $s, ledge at $t s, did not finish (see $out/log.txt)" >&2
    return 1
  fi
  awk -v model="$m" -v seed="$s" -v at="$t" '
    /a LEDGE formed/ { ledge = $1; for (i = 1; i <= NF; ++i) if ($i == "tip") depth = $(i + 1) }
    /^ *[0-9.]+ s  freeze \(/ && freeze == "" { freeze = $1; reason = $4; gsub(/[()]/, "", reason) }
    /^final state/ {
      state = $3; sub(/;/, "", state)
      for (i = 1; i <= NF; ++i) {
        if ($i == "apical") force = $(i + 2)
        if ($i == "axial" && $(i + 1) == "torque") torque = $(i + 2)
      }
    }
    END {
      if (ledge == "") { ledge = "-"; depth = "-" }
      after = (freeze != "" && ledge != "-") ? sprintf("%.2f", freeze - ledge) : "-"
      printf "%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s\n", model, seed, at, ledge, depth, (freeze == "") ? "-" : freeze,
             (reason == "") ? "-" : reason, after, state, force, torque,
             (force + 0 >= 3.9 || torque + 0 >= 12) ? "yes" : "no"
    }' "$out/log.txt"
  rm -rf "$out"
}
export -f run_one
export tmp dentibot duration extra

echo "\`scripts/injected-ledges.sh\`: \`$dentibot sim --procedure --canal M --file SX,S1,S2[,F1,F2,F3] --depth -1 --kf 0 --seed N --duration $duration --ledge-at T${extra:+ $extra}\` for M = $models, N = $seeds, T = $at s"
echo
echo "| model | seed | ledge from [s] | formed at [s] | its step [mm] | FREEZE at [s] | reason | FREEZE after the ledge [s] | final state | max apical force [N] | max axial torque [mN·m] | S2 exceeded |"
echo "|---|---:|---:|---:|---:|---:|---|---:|---|---:|---:|---|"
rows=$tmp/rows
for m in $models; do
  for s in $seeds; do
    for t in $at; do echo "$m $s $t"; done
  done
done | sim_seeds_parallel "$jobs" run_one > "$rows"
sort -t'|' -k1,1 -k2,2n -k3,3n "$rows" | awk -F'|' '{ printf "|"; for (i = 1; i <= NF; ++i) printf " %s |", $i; printf "\n" }'
awk -F'|' '
  { n++; if ($4 != "-") formed++; if ($7 == "ledge") { found++; d = $8 + 0; if (lo == "" || d < lo) lo = d; if (d > hi) hi = d }
    if ($12 == "yes") s2++; if ($10 + 0 > f) f = $10 + 0 }
  END {
    printf "| %d runs | | | %d formed | | %d froze on `ledge` | | %s | | %.2f | | %d |\n", n, formed, found,
           (found > 0) ? sprintf("%.2f–%.2f", lo, hi) : "-", f, s2
  }' "$rows"
