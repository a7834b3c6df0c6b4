#!/usr/bin/env bash
# The CT pipeline against simulated micro-CT phantoms of known canals: for
# each canal model (and a tilted scan of A1), dentibot-canal phantom, then
# extract with --truth, into out/canal-phantoms/phantoms.csv and .md (the
# table of docs/canal-pipeline.md).
#   scripts/run-canal-phantoms.sh [MODEL ...]   (default: A1 A4 B1 B3 B5, and A1 tilted by 8 degrees)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset host-release -DDENTIBOT_BUILD_CT_TOOLS=ON >/dev/null
cmake --build --preset host-release --target dentibot-canal
canal=build/host-release/tools/dentibot-canal
out=out/canal-phantoms
rm -rf "$out"
mkdir -p "$out"
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(A1 A4 B1 B3 B5 A1@8)
csv=$out/phantoms.csv
echo "model,tilt_deg,true_length_mm,length_mm,length_error_pct,true_volume_mm3,volume_mm3,volume_error_pct,centre_line_max_um,centre_line_voxels,fit_rms_um,axis_deg" > "$csv"
for m in "${models[@]}"; do
  name=${m%@*}; tilt=0
  [ "$m" != "$name" ] && tilt=${m#*@}
  dir=$out/$name-tilt$tilt
  echo "== $name, tilt $tilt deg" >&2
  "$canal" phantom --out "$dir/scan" --model "$name" --tilt-deg "$tilt" --format dicom >/dev/null
  res=$("$canal" extract "$dir/scan" --out "$dir/model.txt" --report "$dir/report.md" --truth "$dir/scan/scan.txt")
  echo "$res" >&2
  line=$(sed -n 's/.*length \([0-9.]*\) mm (\([-+0-9.]*\) %), volume \([0-9.]*\) mm^3 (\([-+0-9.]*\) %), centre line within \([0-9.]*\) um (\([0-9.]*\) voxels).*/\1,\2,\3,\4,\5,\6/p' <<<"$res")
  IFS=, read -r tl le tv ve cl cv <<<"$line"
  len=$(sed -n 's/^canal [^:]*: length \([0-9.]*\) mm, volume \([0-9.]*\) mm^3.*/\1,\2/p' <<<"$res")
  fit=$(sed -n 's/.*axis \([0-9.]*\) deg from the slice normal.*residual rms \([0-9.]*\) um.*/\2,\1/p' <<<"$res")
  echo "$name,$tilt,$tl,${len%,*},$le,$tv,${len#*,},$ve,$cl,$cv,$fit" >> "$csv"
  rm -rf "$dir/scan"  # the scans are large; the model and report stay
done
{
  echo "| model | scan tilt [deg] | length true / extracted [mm] | error | volume true / extracted [mm³] | error | centre line, max deviation | fit residual rms [µm] | axis found [deg from the slices' normal] |"
  echo "|---|---:|---|---:|---|---:|---|---:|---:|"
  tail -n +2 "$csv" | while IFS=, read -r m t tl l le tv v ve cl cv fr ax; do
    echo "| $m | $t | $tl / $l | $le % | $tv / $v | $ve % | $cl µm ($cv voxels) | $fr | $ax |"
  done
} > "$out/phantoms.md"
cat "$out/phantoms.md"
