#!/usr/bin/env bash
# The pre-clinical evaluation (SPEC 11.4, `dentibot-experiments preclinical`)
# over several seeds, summarised per canal model as one Markdown table
# (docs/experiments/README.md): successes, ledges, fractures and FREEZEs
# out of the seeds, the range of the enlargement ratio, and the largest true
# apical force.
#   scripts/preclinical-seeds.sh [--seeds "1 2 3 4 5"] [--bin DIR]
# Needs a built dentibot-experiments (build/host-release by default);
# writes its runs under a temporary directory and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="1 2 3 4 5" bin=build/host-release
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    *) echo "preclinical-seeds.sh: unknown option $1 (see the script's header)" >&2; exit 2 ;;
  esac
done
experiments=$bin/tools/dentibot-experiments
if [ ! -x "$experiments" ]; then
  echo "preclinical-seeds.sh: $experiments not found: build it first (cmake --build --preset host-release --target dentibot-experiments)" >&2
  exit 2
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in $seeds; do
  echo "seed $s ..." >&2
  "$experiments" preclinical --seed "$s" --out "$tmp/$s" > "$tmp/$s.log" 2>&1
done
n=$(wc -w <<<"$seeds")
echo "\`$experiments preclinical --seed N --out DIR\`, N = $seeds"
echo
echo "| model | success | ledge | fracture | FREEZE | enlargement min / max | max apical force [N] |"
echo "|---|---:|---:|---:|---:|---|---:|"
# preclinical.csv: 1 model, 2 success, 5 enlargement_ratio, 9 max_apical_force_N, 14 outcome, 22 fractured, 23 ledge
for s in $seeds; do tail -n +2 "$tmp/$s/preclinical.csv"; done | awk -F, -v n="$n" '
  {
    m = $1
    if (!(m in seen)) { order[++k] = m; seen[m] = 1; emin[m] = 1e9; emax[m] = 0; f[m] = 0 }
    ok[m] += $2; frac[m] += $(NF - 1); ledge[m] += $NF
    if (index($0, "FREEZE")) freeze[m]++
    if ($5 < emin[m]) emin[m] = $5
    if ($5 > emax[m]) emax[m] = $5
    if ($9 > f[m]) f[m] = $9
  }
  END {
    for (i = 1; i <= k; ++i) {
      m = order[i]
      printf "| %s | %d/%d | %d | %d | %d | %.3f / %.3f | %.2f |\n", m, ok[m], n, ledge[m], frac[m], freeze[m] + 0, emin[m], emax[m], f[m]
    }
  }'
