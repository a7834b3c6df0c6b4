#!/usr/bin/env bash
# Builds the libFuzzer targets (the fuzz preset: clang-14, address and
# undefined-behaviour sanitizers) and runs each for SECONDS (default 20) on
# a copy of its seed corpus (tests/fuzz/corpus/<target>/), as many at a time
# as there are cores. Any crash, leak,
# sanitizer report or timeout fails the run; the input that caused it is
# left in build/fuzz/findings/<target>/. docs/fuzzing.md: how to run them
# for hours.
#   scripts/run-fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
scripts/install-deps.sh --without-ct
for p in clang-14 libfuzzer-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="${missing:-} $p"
done
if [ -n "${missing:-}" ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
targets=(fuzz_meca500_codec fuzz_meca500_driver fuzz_can_drivers fuzz_canal_model fuzz_robot_config
         fuzz_candump_log fuzz_tcp_framing fuzz_telemetry_record fuzz_blackbox_file)
cmake --preset fuzz >/dev/null
# The targets and what they link, not the programs.
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]}"
failed=0
# One target: its report in build/fuzz/$t.report, its status the run's.
fuzz_one() {
  local t=$1 work=build/fuzz/corpus-run/$1 findings=build/fuzz/findings/$1
  mkdir -p "$work" "$findings"
  {
    echo "=== $t: ${seconds} s"
    # The configuration's canal file path is relative to the source tree.
    if ! build/fuzz/tests/fuzz/$t -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
         -artifact_prefix="$findings/" -print_final_stats=1 "$work" "tests/fuzz/corpus/$t" \
         > "build/fuzz/$t.log" 2>&1; then
      echo "FAILED: $t (build/fuzz/$t.log, input in $findings/)"
      tail -30 "build/fuzz/$t.log"
      return 1
    fi
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "build/fuzz/$t.log" | tail -2
  } > "build/fuzz/$t.report" 2>&1
}
# The targets one per core at a time (each fuzzes on one), reported in order.
parallel=$(nproc)
pids=() names=()
collect() {
  if ! wait "${pids[0]}"; then failed=$((failed + 1)); fi
  cat "build/fuzz/${names[0]}.report"
  pids=("${pids[@]:1}") names=("${names[@]:1}")
}
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  pids+=($!) names+=("$t")
  if [ "${#pids[@]}" -ge "$parallel" ]; then collect; fi
done
while [ "${#pids[@]}" -gt 0 ]; do collect; done
echo "fuzz: $(( ${#targets[@]} - failed )) passed, $failed failed"
[ "$failed" -eq 0 ]
