#!/usr/bin/env bash
# dentibot-telemetry watching a running dentibot sim over loopback UDP: the
# records arrive, in sequence, into the CSV; the decimated stream; the exit
# statuses and messages that name what is wrong.
#   dentibot_telemetry_program_test.sh TELEMETRY SOURCE_DIR DENTIBOT_SIM
set -uo pipefail
. "$(dirname "$0")/check.sh"
sim=$3

for opt in --listen --csv --duration --count --quiet --refresh-ms "Exit status"; do
  check "help: $opt" 0 "$opt" "$bin" --help
done
check "listen address not numeric" 2 "numeric IPv4" "$bin" --listen robot.local:7600
check "listen port out of range" 2 "port must be 1-65535" "$bin" --listen 127.0.0.1:70000
check "nothing received" 1 "no record received" "$bin" --listen 127.0.0.1:7693 --duration 0.3 -q
touch "$tmp/exists.csv"
check "an existing CSV is kept" 2 "never overwritten" "$bin" --listen 127.0.0.1:7693 --csv "$tmp/exists.csv" --duration 0.1
check "the sim names a bad destination" 2 "--telemetry: \"127.0.0.1\": expected HOST:PORT" "$sim" --duration 1 --telemetry 127.0.0.1

# A two-second procedure run paced to the wall clock, watched at every tick
# and at every 10th (a second receiver).
port=$((20000 + RANDOM % 20000))
# Each receiver stops at its last record (--count), or after 60 s at the
# latest (a slow build: sanitizers, an emulated target).
"$bin" --listen 127.0.0.1:$port --csv "$tmp/full.csv" --count 200 --duration 60 -q > "$tmp/full.out" 2>&1 &
full=$!
"$bin" --listen 127.0.0.1:$((port + 1)) --csv "$tmp/dec.csv" --count 20 --duration 60 -q > "$tmp/dec.out" 2>&1 &
dec=$!
sleep 0.5
check "the sim sends every record" 0 "telemetry to 127.0.0.1:$port: 200 sent, 0 dropped, 0 failed" \
  "$sim" --procedure --canal A1 --file S1 --depth -1 --kf 0 --duration 2 --real-time \
  --telemetry 127.0.0.1:$port
"$sim" --procedure --canal A1 --file S1 --depth -1 --kf 0 --duration 2 --real-time --telemetry 127.0.0.1:$((port + 1)) \
  --telemetry-every 10 > /dev/null 2>&1
wait $full; wait $dec
check "every record received" 0 "stream 1/1: 200 received, 0 lost, 0 reordered, 0 duplicated" cat "$tmp/full.out"
check "decimated stream" 0 "stream 1/10: 20 received, 0 lost" cat "$tmp/dec.out"
check "CSV: a header and 200 rows" 0 "^201 " wc -l "$tmp/full.csv"
# Ticks 0..199 in order; the dentist starts the procedure at 0.5 s.
check "CSV ticks in order" 0 "^ok$" awk -F, 'NR > 1 && $3 != NR - 2 { bad = 1 } END { print bad ? "bad" : "ok" }' "$tmp/full.csv"
check "CSV shows the insertion" 0 "insertion" cut -d, -f5 "$tmp/full.csv"
check "CSV carries the canal length" 0 "^10.7600$" awk -F, 'NR == 2 { print $10 }' "$tmp/full.csv"
report
