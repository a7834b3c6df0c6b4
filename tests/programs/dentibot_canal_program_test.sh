#!/usr/bin/env bash
# dentibot-canal as its users call it: a phantom, its extraction with every
# output, the model run in the simulator, the simulator's before/after scans
# compared, and bad input.
#   dentibot_canal_program_test.sh DENTIBOT_CANAL SOURCE_DIR DENTIBOT
source "$(dirname "$0")/check.sh"
dentibot=$3
stl_header() { head -c 80 "$1" | tr -d '\000'; }
png_sig() { [ "$(od -An -tx1 -N8 "$1" | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
# A short curved canal (4 mm) keeps the scans small.
echo "T1 4.0 0.38 0.12 0 0 0 0.004 0.02 0 0 0 0 0 0 0.008 0 0" > "$tmp/t1.model"

check "help lists the subcommands" 0 "phantom.*extract.*compare|extract" "$bin" --help
check "phantom" 0 "phantom T1 in .*canal length 4.000 mm" "$bin" phantom --out "$tmp/ph" --canal-file "$tmp/t1.model" --format dicom,png,tiff
check "phantom: an unknown format is refused" 2 "\"jpeg\" is not dicom, png or tiff" "$bin" phantom --out "$tmp/ph2" --format png,jpeg
check "phantom: an existing scan is never written over" 3 "exists" "$bin" phantom --out "$tmp/ph" --canal-file "$tmp/t1.model"
check "extract from the DICOM series" 0 "canal CT1: length 3\.9[6-9][0-9] mm|canal CT1: length 4\.0[0-4][0-9] mm" \
  "$bin" extract "$tmp/ph" --out "$tmp/t1.ct" --report "$tmp/t1.md" --overlay "$tmp/t1-overlay.png" \
  --mesh "$tmp/t1.stl" --mesh "$tmp/t1.vtp"
check "the model is one loadable line after its comments" 0 "^CT1 " grep -v "^#" "$tmp/t1.ct"
check "the report names the voids and the fit" 0 "other voids \| 1 \|" cat "$tmp/t1.md"
check "the overlay is a PNG" 0 "" png_sig "$tmp/t1-overlay.png"
check "the STL mesh is binary STL" 0 "canal surface" stl_header "$tmp/t1.stl"
check "the VTP mesh is VTK XML PolyData" 0 "PolyData" head -c 400 "$tmp/t1.vtp"
check "an existing model is never written over" 3 "exists" "$bin" extract "$tmp/ph" --out "$tmp/t1.ct"
check "the PNG stack needs --spacing" 2 "needs the voxel size: --spacing" "$bin" extract "$tmp/ph/png" --out "$tmp/x.ct"
check "the PNG stack with --spacing" 0 "canal CT1: length" "$bin" extract "$tmp/ph/png" --spacing 0.02 0.02 0.02 --out "$tmp/png.ct"
check "the TIFF stack with --spacing" 0 "TIFF slices, [0-9]+ files" "$bin" extract "$tmp/ph/tiff" --spacing 0.02 0.02 0.02 --out "$tmp/tiff.ct"
check "the TIFF stack's model is the PNG stack's" 0 "" cmp <(grep -v "^#" "$tmp/tiff.ct") <(grep -v "^#" "$tmp/png.ct")
check "a missing folder is named" 2 "/nonexistent: No such file" "$bin" extract /nonexistent --out "$tmp/x.ct"
mkdir "$tmp/empty"
check "a folder without a scan is named" 2 "no DICOM series and no PNG or TIFF slices" "$bin" extract "$tmp/empty" --out "$tmp/x.ct"
check "a bad spacing is refused" 2 "spacing" "$bin" extract "$tmp/ph/png" --spacing 0.02 0.02 --out "$tmp/x.ct"
check "--render without a display says how" 2 "xvfb-run" env -u DISPLAY "$bin" extract "$tmp/ph" --out "$tmp/r0.ct" --render "$tmp/r0.png"
if command -v xvfb-run >/dev/null; then
  check "--render under Xvfb" 0 "render: " xvfb-run -a "$bin" extract "$tmp/ph" --out "$tmp/r.ct" --render "$tmp/render.png"
  check "the render is a PNG" 0 "" png_sig "$tmp/render.png"
else
  echo "FAIL --render: xvfb-run is not installed (scripts/install-deps.sh installs it)"; failures=$((failures + 1))
fi
check "the extracted model runs in the simulated procedure" 0 "treatment ended by the dentist" \
  "$dentibot" sim --procedure --canal-file "$tmp/t1.ct" --file S1 --depth -1 --kf 0 --duration 30
# The simulator's scans of a canal before and after it shaped it (A1's path,
# narrower than the files), compared: the plant's enlargement, measured.
echo "N1 10.7 0.22 0.08 0 0 0 0.0003 0.008 0 0 0 0 0 0 0.002 0 0" > "$tmp/n1.model"
out=$("$dentibot" sim --procedure --canal-file "$tmp/n1.model" --file S1,S2 --depth -1 --kf 0 --duration 80 \
      --canal-scan "$tmp/scans" 2>&1)
plant=$(sed -n 's/.*ratio \([0-9.]*\)).*/\1/p' <<<"$out")
check "the simulator scanned the canal before and after" 0 "^[0-9.]+$" echo "$plant"
cmp=$("$bin" compare "$tmp/scans/before" "$tmp/scans/after" --spacing 0.02 0.02 0.02 --out "$tmp/cmp.md" 2>&1)
measured=$(sed -n 's/^enlargement ratio (volume after \/ before): \([0-9.]*\);.*/\1/p' <<<"$cmp")
check "compare prints the enlargement" 0 "^[0-9.]+$" echo "$measured"
check "the measured enlargement is the plant's within 1 %" 0 "" \
  awk -v a="$measured" -v b="$plant" 'BEGIN { d = a / b - 1; if (d < 0) d = -d; exit !(b > 1.05 && d < 0.01) }'
check "compare wrote its table" 0 "enlargement ratio" cat "$tmp/cmp.md"
check "--canal-scan never writes over a scan" 2 "exists already" \
  "$dentibot" sim --procedure --canal-file "$tmp/n1.model" --duration 1 --canal-scan "$tmp/scans"
report
