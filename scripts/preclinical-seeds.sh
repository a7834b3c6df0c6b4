#!/usr/bin/env bash
# The pre-clinical evaluation (SPEC 11.4, `dentibot-experiments preclinical`)
# over several seeds, summarised per canal model as one Markdown table
# (docs/experiments/README.md): successes, ledges, fractures and FREEZEs (with their reasons)
# out of the seeds, the range of the enlargement ratio, and the largest true
# apical force.
#   scripts/preclinical-seeds.sh [--seeds "1 2 3 4 5"] [--bin DIR] [-- OPTIONS]
# OPTIONS go to every `dentibot-experiments preclinical` run (for example
# --reverse-prediction 0).
# Needs a built dentibot-experiments (build/host-release by default);
# writes its runs under a temporary directory and removes it.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/experiment-seeds.sh
experiment_seeds preclinical-seeds.sh preclinical -- "$@"
n=$(wc -w <<<"$seeds")
echo "\`$command_line\`, N = $seeds"
echo
echo "| model | success | ledge | fracture | FREEZE | FREEZE reasons | enlargement min / max | max apical force [N] | largest S3 speed judged [mm/s, deg/s] |"
echo "|---|---:|---:|---:|---:|---|---|---:|---|"
# preclinical.csv: 1 model, 2 success, 5 enlargement_ratio, 9 max_apical_force_N, 14 outcome, 22 fractured, 23 ledge,
# 24 max_s3_speed_mm_s, 25 max_s3_angular_speed_deg_s (the speeds S3 judged while the loop tracked the tooth)
for s in $seeds; do tail -n +2 "$tmp/$s/preclinical.csv"; done | awk -F, -v n="$n" '
  {
    m = $1
    if (!(m in seen)) { order[++k] = m; seen[m] = 1; emin[m] = 1e9; emax[m] = 0; f[m] = 0; v[m] = 0; w[m] = 0 }
    ok[m] += $2; frac[m] += $22; ledge[m] += $23
    if ($24 > v[m]) v[m] = $24
    if ($25 > w[m]) w[m] = $25
    if (index($0, "FREEZE")) {
      freeze[m]++
      # the outcome reads "FREEZE at T s (reason)"
      r = $0; sub(/.*FREEZE at [0-9.]+ s \(/, "", r); sub(/\).*/, "", r)
      reasons[m] = reasons[m] (reasons[m] == "" ? "" : ", ") r
    }
    if ($5 < emin[m]) emin[m] = $5
    if ($5 > emax[m]) emax[m] = $5
    if ($9 > f[m]) f[m] = $9
  }
  END {
    for (i = 1; i <= k; ++i) {
      m = order[i]
      printf "| %s | %d/%d | %d | %d | %d | %s | %.3f / %.3f | %.2f | %.3f, %.3f |\n", m, ok[m], n, ledge[m], frac[m], freeze[m] + 0, reasons[m], emin[m], emax[m], f[m], v[m], w[m]
    }
  }'
