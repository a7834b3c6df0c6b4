#!/usr/bin/env bash
# What the wrench sensor shows of a ledge's step (docs/fracture.md,
# "Ledges"): the pre-clinical procedure on each canal model over several
# seeds and, per run, the longest stretch of ticks in a row in which the
# file cuts (Cleaning & Shaping, turning forward) while it is pushed back
# (-f_z at {F}, the sensor's, gravity compensated) by at least P newtons
# with |tau_z| at most T mN·m: a push that nothing cuts. Before the ledge
# (or over the whole run without one) and after it, with the time from the
# ledge to the first such stretch of at least the given ticks. The last
# rows give the longest stretch over the runs without a ledge, and over
# the runs with one before and after it.
#   scripts/ledge-stalls.sh [--models "A1 ... B5"] [--seeds "1 2 ... 20"]
#                           [--push P] [--torque T] [--ticks N] [--jobs J]
#                           [--bin DIR] [-- OPTIONS]
# Defaults: every model, seeds 1-20, P 0.5 N, T 0.3 mN·m, N 25, J 2 (the
# supervisor's ledge check: run with -- --ledge-check off to see past it).
# OPTIONS go to every `dentibot sim` run. Needs a built dentibot
# (build/host-release by default); writes its runs' outputs under a
# temporary directory and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/sim-seeds.sh
seeds=$(seq -s ' ' 1 20) duration=600 bin=build/host-release extra=""
models="A1 A2 A3 A4 A5 B1 B2 B3 B4 B5" push=0.5 torque=0.3 ticks=25 jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --) shift; extra="$*"; break ;;
    --models) models=$2; shift 2 ;;
    --push) push=$2; shift 2 ;;
    --torque) torque=$2; shift 2 ;;
    --ticks) ticks=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) sim_seeds_option ledge-stalls.sh "$1" "${2-}"; shift 2 ;;
  esac
done
for v in "$push" "$torque"; do
  if ! [[ $v =~ ^[0-9]+([.][0-9]+)?$ ]]; then
    echo "ledge-stalls.sh: --push and --torque take a number, not '$v'" >&2
    exit 2
  fi
done
for v in "$ticks" "$jobs"; do
  if ! [[ $v =~ ^[1-9][0-9]*$ ]]; then
    echo "ledge-stalls.sh: --ticks and --jobs take a positive integer, not '$v'" >&2
    exit 2
  fi
done
sim_seeds_start ledge-stalls.sh "$bin"

# One run: its table row on stdout (model, seed, ledge, depth, longest
# before, longest after, first long one after the ledge).
run_one() {
  local m=$1 s=$2 out files ledge depth
  out=$tmp/$m-$s
  mkdir -p "$out"
  files=SX,S1,S2
  [ "${m:0:1}" = B ] && files=SX,S1,S2,F1,F2,F3
  # shellcheck disable=SC2086
  "$dentibot" sim --procedure --canal "$m" --file "$files" --depth -1 --kf 0 --seed "$s" --duration "$duration" \
    $extra --out "$out" > "$out/log.txt" 2>&1 || true
  if [ ! -s "$out/trace.csv" ]; then
    echo "ledge-stalls.sh: the run of $m at seed $s wrote no trace (see $out/log.txt)" >&2
    return 1
  fi
  ledge=$(awk '/a LEDGE formed/ { print $1; exit }' "$out/log.txt")
  depth=$(awk '/a LEDGE formed/ { for (i = 1; i <= NF; ++i) if ($i == "tip") print $(i + 1); exit }' "$out/log.txt")
  # trace.csv: 1 t_s, 34 f_z_N, 37 tau_z_mNm, 38 state, 41 spin_rpm
  awk -F, -v model="$m" -v seed="$s" -v ledge="${ledge:--}" -v depth="${depth:--}" -v P="$push" -v T="$torque" \
    -v N="$ticks" '
    NR == 1 { next }
    {
      after = (ledge != "-" && $1 >= ledge)
      if (after != was_after) { n = 0; was_after = after }
      tau = $37 < 0 ? -$37 : $37
      if ($38 == "cleaning-shaping" && $41 > 0 && -$34 >= P && tau <= T) ++n; else n = 0
      if (!after && n > before) before = n
      if (after && n > longest) longest = n
      if (after && n >= N && first == "") first = sprintf("%.2f", $1 - ledge)
    }
    END {
      printf "| %s | %s | %s | %s | %d | %s | %s |\n", model, seed, ledge, depth, before,
             (ledge == "-") ? "-" : longest, (first == "") ? "-" : first
    }' "$out/trace.csv"
  rm -rf "$out"
}
export -f run_one
export tmp dentibot duration extra push torque ticks

echo "\`scripts/ledge-stalls.sh\`: \`$dentibot sim --procedure --canal M --file SX,S1,S2[,F1,F2,F3] --depth -1 --kf 0 --seed N --duration $duration${extra:+ $extra}\` for M = $models, N = $(awk '{print $1 "–" $NF}' <<<"$seeds"); a stretch: cutting, push ≥ $push N, |τ_z| ≤ $torque mN·m, ticks in a row"
echo
echo "| model | seed | ledge at [s] | its step [mm] | longest stretch before it (or in the run) [ticks] | longest after it [ticks] | first of ≥ $ticks ticks after it [s] |"
echo "|---|---:|---:|---:|---:|---:|---:|"
rows=$tmp/rows
for m in $models; do
  for s in $seeds; do echo "$m $s"; done
done | sim_seeds_parallel "$jobs" run_one > "$rows"
sort -t'|' -k2,2 -k3,3n "$rows"
awk -F'|' -v N="$ticks" '
  { before = $6 + 0; if ($4 ~ /-/) { c0++; if (before > m0) m0 = before; next }
    c1++; if (before > m1) m1 = before; after = $7 + 0; if (after > a1) a1 = after
    if (lo == "" || after < lo) lo = after
    if ($8 !~ /-/) found++ }
  END {
    printf "| runs without a ledge: %d | | | | %d | | |\n", c0, m0
    if (c1 > 0) printf "| runs with a ledge: %d | | | | %d | %d–%d | %d of %d |\n", c1, m1, lo, a1, found, c1
  }' "$rows"
