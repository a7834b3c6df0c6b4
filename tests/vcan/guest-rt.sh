#!/bin/bash
# Inside the qemu guest with Debian's PREEMPT_RT kernel: `dentibot run`'s
# real-time set-up as on the robot, and `dentibot latency` beside cyclictest.
# Emulated time: the latencies printed here say nothing about the target.
#   guest-rt.sh ROBOT_RUN_TESTS DENTIBOT SOURCE_DIR
set -uo pipefail
robot_run_tests=$1 dentibot=$2 src=$3
. "$src/tests/programs/check.sh" "$dentibot" "$src"
cd /tmp
check "PREEMPT_RT kernel" 0 '^1$' cat /sys/kernel/realtime
out=$("$robot_run_tests" --gtest_filter='RobotRunOnPreemptRt.*' 2>&1); status=$?
if [ $status -eq 0 ] && ! grep -q '\[  SKIPPED \]' <<<"$out" && grep -q '\[  PASSED  \]' <<<"$out"; then
  echo "ok   dentibot run: the RT set-up succeeds with on_failure = refuse"; passes=$((passes + 1))
else
  echo "FAIL dentibot run: the RT set-up"; echo "$out" | tail -30 | sed 's/^/    /'; failures=$((failures + 1))
fi
cyclictest -m -q -t1 -p 90 -i 1000 -l 3000 > /tmp/cyclictest.txt 2>&1 & c=$!
check "dentibot latency beside cyclictest" 0 'wake-up latency' "$dentibot" latency --seconds 3 --hz 1000 --priority 80
wait $c
check "cyclictest ran" 0 'Max: *[0-9]+' cat /tmp/cyclictest.txt
report
