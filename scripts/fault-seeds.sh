#!/usr/bin/env bash
# The fault campaign (`dentibot-experiments faults --count 1000`) over
# several seeds, summarised as three Markdown tables (docs/obstruction.md,
# docs/fracture.md, docs/experiments/README.md): per class the faults,
# detections and S2 excesses in the plant's truth summed over the seeds; the
# canal obstructions by torque ramp, with the largest true axial torque; and
# the file fractures by the torque they broke under; the stuck pots by how far
# the string's true length moved in the first 0.5 s.
#   scripts/fault-seeds.sh [--seeds "1 2 3 4 5"] [--bin DIR] [-- OPTIONS]
# OPTIONS go to every run (for example --reverse-prediction 0). Needs a
# built dentibot-experiments (build/host-release by default); its runs go to
# a temporary directory, removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/experiment-seeds.sh
experiment_seeds fault-seeds.sh faults --count 1000 -- "$@"
echo "\`$command_line\`, N = $seeds"
echo
echo "| class | faults | detected | false alarm before | S2 exceeded in truth |"
echo "|---|---:|---:|---:|---:|"
# faults.csv: 2 class, 6 false_alarm_before, 7 detected, 10 s2_violated_in_truth,
# 11 peak_axial_torque_mNm, 12 peak_apical_force_N, 14 obstruction_ramp_mNm_per_ms
for s in $seeds; do tail -n +2 "$tmp/$s/faults.csv"; done | awk -F, '
  { c = $2; if (!(c in n)) order[++k] = c; n[c]++; fa[c] += $6; det[c] += $7; s2[c] += $10 }
  END {
    for (i = 1; i <= k; i++) { c = order[i]; printf "| %s | %d | %d | %d | %d |\n", c, n[c], det[c], fa[c], s2[c]; tn += n[c]; ts += s2[c] }
    printf "| all | %d | | | %d |\n", tn, ts
  }'
echo
echo "| obstruction ramp [mN·m/ms] | obstructions | S2 exceeded in truth | peak axial torque, max [mN·m] | excess over 12 mN·m, max [mN·m] |"
echo "|---:|---:|---:|---:|---:|"
for s in $seeds; do tail -n +2 "$tmp/$s/faults.csv"; done | awk -F, '
  $2 == "canal-obstruction" { r = $14; if (!(r in n)) rates[++k] = r; n[r]++; s2[r] += $10; if ($11 > pk[r]) pk[r] = $11 }
  END {
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (rates[j] + 0 < rates[i] + 0) { t = rates[i]; rates[i] = rates[j]; rates[j] = t }
    for (i = 1; i <= k; i++) { r = rates[i]; e = pk[r] - 12; if (e < 0) e = 0; printf "| %s | %d | %d | %.2f | %.2f |\n", r, n[r], s2[r], pk[r], e }
  }'
echo
echo "| fracture load [mN·m] | fractures | broke within the run | detected | ticks to FREEZE, max | S2 exceeded in truth |"
echo "|---:|---:|---:|---:|---:|---:|"
for s in $seeds; do tail -n +2 "$tmp/$s/faults.csv"; done | awk -F, '
  $2 == "file-fracture" { l = $16; if (!(l in n)) loads[++k] = l; n[l]++; took[l] += $15; det[l] += $7; s2[l] += $10; if ($7 == 1 && $8 > mx[l]) mx[l] = $8 }
  END {
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (loads[j] + 0 < loads[i] + 0) { t = loads[i]; loads[i] = loads[j]; loads[j] = t }
    for (i = 1; i <= k; i++) { l = loads[i]; printf "| %s | %d | %d | %d | %s | %d |\n", l, n[l], took[l], det[l], (det[l] > 0 ? mx[l] : "-"), s2[l] }
  }'
echo
echo "| stuck pot: true travel in 0.5 s [mm] | stuck pots | detected within 0.5 s | detected within the run | true position change in 0.5 s or until detected, max [mm] | true position change until detected or the run's end, max [mm] | S2 exceeded in truth |"
echo "|---|---:|---:|---:|---:|---:|---:|"
# 8 ticks_to_safe_verdict (100 Hz), 19 stuck_travel_half_second_mm, 21 stuck_error_growth_until_non_ok_mm,
# 22 stuck_error_growth_half_second_mm
for s in $seeds; do tail -n +2 "$tmp/$s/faults.csv"; done | awk -F, '
  $2 == "pot-stuck" {
    b = ($19 < 0.2) ? 1 : ($19 < 0.4) ? 2 : ($19 < 1.0) ? 3 : 4
    n[b]++; det[b] += $7; if ($7 == 1 && $8 <= 50) half[b]++; s2[b] += $10; if ($21 > e[b]) e[b] = $21; if ($22 > h[b]) h[b] = $22
  }
  END {
    split("below 0.2,0.2 to 0.4,0.4 to 1.0,1.0 or more", name, ",")
    for (b = 1; b <= 4; b++) printf "| %s | %d | %d | %d | %.2f | %.2f | %d |\n", name[b], n[b], half[b], det[b], h[b], e[b], s2[b]
  }'
