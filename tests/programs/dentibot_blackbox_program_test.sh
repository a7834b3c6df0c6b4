#!/usr/bin/env bash
# The black box from the command line: dentibot sim --blackbox records,
# dentibot replay reruns it (and says where a damaged one stops being
# whole), dentibot-blackbox shows, exports and plots it; the exit statuses
# and the messages that name what is wrong.
#   dentibot_blackbox_program_test.sh DENTIBOT-BLACKBOX SOURCE_DIR DENTIBOT
set -uo pipefail
. "$(dirname "$0")/check.sh"
dentibot=$3

for cmd in info csv plot "Exit status"; do check "help: $cmd" 0 "$cmd" "$bin" --help; done
check "help: replay" 0 "replay" "$dentibot" --help
check "a command is required" 2 "say what to do with it: info, csv or plot" "$bin" "$tmp/none.dbbx"
check "a file is required" 2 "give the black box FILE" "$bin" info
# docs/blackbox.md's table of the tick record is the layout of this build.
"$bin" --layout > "$tmp/layout.md"
check "docs/blackbox.md holds the record's layout" 0 "^$" \
  diff <(sed -n '/^| offset | type | field |$/,/^$/p' docs/blackbox.md | sed '/^$/d') "$tmp/layout.md"

bb=$tmp/run.dbbx
check "dentibot sim records a black box" 0 "black box $bb: 500 ticks recorded, 0 lost" \
  "$dentibot" sim --procedure --canal A1 --file S1 --depth -1 --kf 0 --duration 5 --blackbox "$bb"
check "an existing black box is never overwritten" 2 "--blackbox: $bb exists already" \
  "$dentibot" sim --duration 1 --blackbox "$bb"
check "dentibot replay reproduces it" 0 "replay: all 500 ticks reproduced bit for bit" "$dentibot" replay "$bb"
check "replay: an absent file" 2 "cannot open $tmp/absent.dbbx: No such file" "$dentibot" replay "$tmp/absent.dbbx"
printf 'not a black box at all, just text\n%.0s' {1..10} > "$tmp/text.dbbx"
check "replay: not a black box" 2 "not a black box" "$dentibot" replay "$tmp/text.dbbx"

check "info: the header and the run" 0 "recorded by +dentibot sim --procedure.*" "$bin" "$bb" info
check "info: the ticks" 0 "ticks +0\.\.499: 500 records over 4\.99 s" "$bin" "$bb" info
check "info: the configuration" 0 "supervisor\.apical_force_limit = 3\.(9|899999)" "$bin" "$bb" info --config

check "csv: chosen fields" 0 "^tick,out\.verdict,out\.state$" "$bin" "$bb" csv --fields tick,out.verdict,out.state --every 100
check "csv: a row every 100 ticks" 0 "^6$" bash -c '"$1" "$2" csv --fields tick --every 100 | wc -l' _ "$bin" "$bb"
check "csv: a group" 0 "^tick,arm\.q_rad_0,arm\.q_rad_1,arm\.q_rad_2,arm\.q_rad_3,arm\.q_rad_4,arm\.q_rad_5$" \
  bash -c '"$1" "$2" csv --fields tick,arm.q_rad --every 1000 | head -1' _ "$bin" "$bb"
check "csv: an unknown field is named" 2 "no field or group \"arm.qq\"" "$bin" "$bb" csv --fields arm.qq
check "csv: to a file" 0 "^$" "$bin" "$bb" csv --fields tick,out.depth_m --out "$tmp/depth.csv"
check "csv: the file holds a header and 500 rows" 0 "^501 " wc -l "$tmp/depth.csv"
check "csv: an existing file is kept" 3 "never overwritten" "$bin" "$bb" csv --out "$tmp/depth.csv"
check "plot: CSV, script and PNGs" 0 "wrote $tmp/plot/blackbox.csv, blackbox.gp, force_torque.png, depth.png, states.png" \
  "$bin" "$bb" plot --out "$tmp/plot"
for png in force_torque depth states; do
  # The PNG signature (coreutils' od: no package beyond the essential ones).
  check "plot: $png.png is a PNG" 0 "^ *89 50 4e 47 0d 0a 1a 0a$" od -An -tx1 -N8 "$tmp/plot/$png.png"
done

# A file cut by a power loss: read and replayed to its last whole record.
size=$(stat -c %s "$bb")
head -c $((size - 1000)) "$bb" > "$tmp/cut.dbbx"
check "info: a cut record is reported" 1 "bytes of a cut record at the end" "$bin" "$tmp/cut.dbbx" info
check "replay: a cut file to its last whole record" 0 "replay: all 498 ticks reproduced bit for bit" "$dentibot" replay "$tmp/cut.dbbx"
# One byte changed in the middle of the records: the CRC catches it, the
# replay stops before it.
cp "$bb" "$tmp/bad.dbbx"
printf '\x55' | dd of="$tmp/bad.dbbx" bs=1 seek=$((size - 200 * 599 + 17)) conv=notrunc status=none
check "info: a corrupt record is counted" 1 "1 CRC failures, 1 gaps \(1 ticks missing\)" "$bin" "$tmp/bad.dbbx" info
check "replay: stops at the corrupt record" 3 "ticks 0\.\.299 reproduced bit for bit; the record is not continuous after tick 299" \
  "$dentibot" replay "$tmp/bad.dbbx"
report
