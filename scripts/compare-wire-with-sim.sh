#!/usr/bin/env bash
# The controller's own tracking error (the record's error: desired minus
# estimated pose of the tooth in {F}) in a wire-level run and in the same
# treatment in-process, as RMS over the loop's first seconds: lateral (x, y),
# axial (z) and rotation. docs/wire-bench.md.
#   scripts/compare-wire-with-sim.sh TELEMETRY_CSV WIRE_SECONDS TRACE_CSV SIM_SECONDS
# TELEMETRY_CSV: dentibot-telemetry --csv of the wire run (out/bench-sim/telemetry.csv);
# TRACE_CSV: dentibot sim --out DIR's DIR/trace.csv; each up to its SECONDS
# since the loop's first record (for example the end of the last round whose
# states both runs went through alike).
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: compare-wire-with-sim.sh TELEMETRY_CSV WIRE_SECONDS TRACE_CSV SIM_SECONDS" >&2
  exit 2
fi
for f in "$1" "$3"; do
  [ -r "$f" ] || { echo "compare-wire-with-sim.sh: $f: cannot be read" >&2; exit 2; }
done
# rms FILE SECONDS X Y Z RX RY RZ: the columns by name.
rms() {
  awk -F, -v T="$2" -v cx="$3" -v cy="$4" -v cz="$5" -v crx="$6" -v cry="$7" -v crz="$8" '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
              if (!(cx in c) || !(crz in c) || !("t_s" in c)) { print "missing columns" > "/dev/stderr"; exit 2 }
              next }
    NR == 2 { t0 = $c["t_s"] }
    { t = $c["t_s"] - t0; if (t > T) exit
      lat += $c[cx]^2 + $c[cy]^2; ax += $c[cz]^2; rot += $c[crx]^2 + $c[cry]^2 + $c[crz]^2; n++ }
    END { if (n == 0) { print "no rows" > "/dev/stderr"; exit 2 }
          printf "%d %.4f %.4f %.4f\n", n, sqrt(lat / n), sqrt(ax / n), sqrt(rot / n) }' "$1"
}
read -r wn wl wa wr < <(rms "$1" "$2" e_x_mm e_y_mm e_z_mm e_rx_deg e_ry_deg e_rz_deg)
read -r sn sl sa sr < <(rms "$3" "$4" est_ex_mm est_ey_mm est_ez_mm est_erx_deg est_ery_deg est_erz_deg)
echo "| tracking error RMS (the controller's) | wire ($wn ticks) | in-process ($sn ticks) | wire / in-process |"
echo "|---|---:|---:|---:|"
awk -v a="$wl" -v b="$sl" 'BEGIN { printf "| lateral (x, y) [mm] | %.3f | %.3f | %.3f |\n", a, b, a / b }'
awk -v a="$wa" -v b="$sa" 'BEGIN { printf "| axial (z) [mm] | %.3f | %.3f | %.3f |\n", a, b, a / b }'
awk -v a="$wr" -v b="$sr" 'BEGIN { printf "| rotation [deg] | %.3f | %.3f | %.3f |\n", a, b, a / b }'
