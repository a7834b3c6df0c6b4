#!/usr/bin/env bash
# dentibot-canmon as the bench engineer calls it, on captures that candump -L
# made in the qemu guest (tests/data/canmon: the ATI driver and the board
# emulator across vcan0; the robot program's bring-up across vcan0):
# decoding, the calibration off the bus or from a file, -w logs identical to
# candump's, exit statuses and messages that name what is wrong.
#   dentibot_canmon_program_test.sh CANMON SOURCE_DIR
set -uo pipefail
. "$(dirname "$0")/check.sh"
ati=tests/data/canmon/ati-session-vcan.log
bringup=tests/data/canmon/robot-bring-up-vcan.log
cal=tests/data/canmon/ati-calibration.toml

# --help documents every option.
for opt in INTERFACE --read --write --lines --quiet --config --bitrate --ati-base --node --rpdo1-cob-id \
           --tpdo1-cob-id --calibration --sample-period-ms --reply-timeout-ms --sdo-timeout-ms --duration --count \
           --refresh-ms "Exit status"; do
  check "help: $opt" 0 "$opt" "$bin" --help
done

# Where the frames come from.
check "no source" 2 "give an INTERFACE or -r FILE" "$bin"
check "interface and log" 2 "not both" "$bin" can0 -r "$ati"
check "absent log" 2 "cannot read $tmp/nope.log: No such file" "$bin" -r "$tmp/nope.log"
check "absent interface named" 3 "dbnocan0" "$bin" dbnocan0 --duration 1

# Options parsed completely and range-checked.
check "base id out of range" 2 "--ati-base: 0x80 is out of range \[0, 0x7F\]" "$bin" -r "$ati" --ati-base 0x80
check "node not a number" 2 "--node: \"x1\" is not a number" "$bin" -r "$ati" --node x1
check "bit rate not an integer" 2 "--bitrate" "$bin" -r "$ati" --bitrate 1.5e6
check "negative count" 2 "--count" "$bin" -r "$ati" --count -1
check "unknown option named" 2 "--bogus" "$bin" -r "$ati" --bogus
check "NaN period" 2 "--sample-period-ms" "$bin" -r "$ati" --sample-period-ms nan

# A bad log line: file, line and column, exit 2.
{ head -n 3 "$ati"; echo "(1797455261.0) vcan0 123##00"; tail -n 2 "$ati"; } > "$tmp/bad.log"
check "bad line located" 2 "bad.log:4:26: a CAN FD frame" "$bin" -r "$tmp/bad.log"

# Decoding: the calibration read off the bus, then each sample in N and N*m.
check "calibration off the bus" 0 "ATI calibration row 5 SG4 3.6  SG5 27.3" "$bin" -r "$ati" --lines
check "samples in N and N*m" 0 \
  "201#FFC200BBFCC3  ATI sample: status ok  sg \[253 -62 1006 187 -164 -829\]  F \[\+0\.500 -0\.249 \+1\.499\] N  T \[\+0\.00999 -0\.00001 -0\.02001\] N\*m" \
  "$bin" -r "$ati" --lines
check "summary" 0 "ATI base 0x20: 122 requests, 122 samples, 0 missing replies, 0 late replies, 0 late samples" "$bin" -r "$ati"
# Without the bring-up the calibration comes from a file, with the same result.
grep -v -E ' 20[2-8]#' "$ati" > "$tmp/samples-only.log"
check "no calibration on the bus" 0 "sg \[253 -62 1006 187 -164 -829\]  \(no calibration yet\)" "$bin" -r "$tmp/samples-only.log" --lines
check "calibration from a file" 0 "sg \[253 -62 1006 187 -164 -829\]  F \[\+0\.500 -0\.249 \+1\.499\] N" \
  "$bin" -r "$tmp/samples-only.log" --lines --calibration "$cal"
sed 's/^force_unit = 2/force_unit = 9/' "$cal" > "$tmp/bad-cal.toml"
check "calibration file: bad value named" 2 "force_unit = 9 is out of range \[1, 6\]" "$bin" -r "$ati" --calibration "$tmp/bad-cal.toml"
sed 's/^counts_per_torque/counts_per_torqe/' "$cal" > "$tmp/bad-cal.toml"
check "calibration file: unknown key named" 2 "unknown key counts_per_torqe" "$bin" -r "$ati" --calibration "$tmp/bad-cal.toml"

# The robot's bring-up with the bench configuration (RPDO1 at 0x230).
check "bench config: RPDO1 decoded" 0 "230#0600000000000  RPDO1 controlword 0x0006 \(shutdown\)|230#.*RPDO1 controlword" \
  "$bin" -r "$bringup" --lines --config config/bench.toml
check "bench config: SDO configuration" 0 "SDO write 0x6060:0 modes of operation = 3 \(1 bytes\)" \
  "$bin" -r "$bringup" --lines --config config/bench.toml
check "bench config: NMT start" 0 "NMT start, node 1" "$bin" -r "$bringup" --lines --config config/bench.toml

# -w: a log identical to candump's; never over an existing file; failures reported.
check "write a log" 0 "frames 396" "$bin" -r "$ati" -q -w "$tmp/copy.log"
check "the log is candump's, byte for byte" 0 "^$" cmp "$ati" "$tmp/copy.log"
check "an existing log is not overwritten" 2 "never overwritten" "$bin" -r "$ati" -w "$tmp/copy.log"
mkdir "$tmp/ro" && chmod a-w "$tmp/ro"
if [ "$(id -u)" -ne 0 ]; then
  check "unwritable folder" 3 "cannot write $tmp/ro/x.log: Permission denied" "$bin" -r "$ati" -w "$tmp/ro/x.log"
fi
check "full disk" 3 "writing /dev/full failed: No space left on device" "$bin" -r "$ati" -q -w /dev/full
check "-w into a folder that is absent" 3 "No such file or directory" "$bin" -r "$ati" -w "$tmp/none/x.log"
report
