#!/usr/bin/env bash
# The dentibot program as its users call it: exit statuses, messages that
# name what is wrong, bounded failure with absent devices, the calibration.
#   dentibot_program_test.sh DENTIBOT SOURCE_DIR
set -uo pipefail
. "$(dirname "$0")/check.sh"

check "help" 0 "check-config" "$bin" --help
check "no subcommand" 2 "subcommand" "$bin"
check "unknown subcommand" 2 "bogus" "$bin" bogus
check "valid example" 0 "config/bench.toml: valid" "$bin" check-config config/bench.toml
sed -e 's/^interface = "can0"/interfce = "can0"/' -e 's/^priority = 80 /priority = 120 /' config/bench.toml > "$tmp/bad.toml"
check "misspelt key named" 2 "devices.can.interfce: unknown key \(did you mean interface\?\)" "$bin" check-config "$tmp/bad.toml"
check "value out of range named" 2 "rt.priority: 120 is out of range \[0, 98\]" "$bin" check-config "$tmp/bad.toml"
check "missing file" 2 "nope.toml: No such file" "$bin" check-config "$tmp/nope.toml"
check "not a regular file" 2 "not a regular file" "$bin" check-config /dev/zero

# Absent devices: non-zero within 5 s, naming the first one.
start=$(date +%s%N)
check "absent devices" 3 "bring-up failed: CAN bus \(force/torque sensor\): CAN interface dbnocan0" \
  timeout 10 "$bin" run --config config/absent.toml
elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
if [ "$elapsed_ms" -le 5000 ]; then echo "ok   absent devices within 5 s ($elapsed_ms ms)"; passes=$((passes + 1));
else echo "FAIL absent devices took $elapsed_ms ms"; failures=$((failures + 1)); fi
check "run without config" 2 "config" "$bin" run

check "latency rejects a bad rate" 2 "--hz" "$bin" latency --hz 500
check "latency rejects trailing junk" 2 "0.5abc" "$bin" latency --seconds 0.5abc
check "latency rejects nan" 2 "nan" "$bin" latency --seconds nan
check "latency rejects hex priority" 2 "0x10" "$bin" latency --priority 0x10
check "latency runs" 0 "p99" "$bin" latency --seconds 0.2 --priority 0

# The pot calibration: two lengths per string, a known line back.
{
  echo "string,volts,length_mm"
  for s in 1 2 3 4 5 6; do
    echo "$s,0.5,$(awk -v s=$s 'BEGIN{printf "%.4f", 40 + s + 11.5 * 0.5}')"
    echo "$s,2.5,$(awk -v s=$s 'BEGIN{printf "%.4f", 40 + s + 11.5 * 2.5}')"
    echo "$s,1.5,$(awk -v s=$s 'BEGIN{printf "%.4f", 40 + s + 11.5 * 1.5 + 0.01}')"
  done
} > "$tmp/points.csv"
check "pot calibration fit" 0 "\| 3 \| 3 \| 43\.0033 \| 11\.50000 \| 0\.0047 \| 0\.0067 \|" "$bin" calibrate pots --samples "$tmp/points.csv"
check "pot calibration TOML" 0 "mm_per_volt = \[11\.50000" "$bin" calibrate pots --samples "$tmp/points.csv"
echo "7,1.0,50" > "$tmp/bad.csv"
check "pot calibration names a bad line" 2 "bad.csv:1: expected" "$bin" calibrate pots --samples "$tmp/bad.csv"
check "pot calibration needs input" 2 "--samples FILE or --config" "$bin" calibrate pots

report
