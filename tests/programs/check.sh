# Sourced by the program tests: check NAME STATUS REGEX COMMAND... runs the
# command, and counts it passed when it exits with STATUS and its output
# (stdout and stderr) matches REGEX; report prints the closing line and
# returns non-zero when anything failed.
failures=0
passes=0
check() {
  local name=$1 want=$2 regex=$3
  shift 3
  local out status
  out=$("$@" 2>&1)
  status=$?
  if [ "$status" -ne "$want" ]; then
    echo "FAIL $name: exit $status, expected $want"; echo "$out" | tail -8 | sed 's/^/    /'; failures=$((failures + 1)); return
  fi
  if ! grep -Eq -- "$regex" <<<"$out"; then
    echo "FAIL $name: output does not match /$regex/"; echo "$out" | tail -8 | sed 's/^/    /'; failures=$((failures + 1)); return
  fi
  echo "ok   $name"
  passes=$((passes + 1))
}
report() {
  echo "$passes passed, $failures failed"
  [ "$failures" -eq 0 ]
}
