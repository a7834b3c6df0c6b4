# Sourced by the program tests, with the program and the source tree as
# their $1 and $2: sets bin, src and here (this folder), changes to the
# source tree and makes $tmp (removed at exit, read-only folders inside it
# included). check NAME STATUS REGEX COMMAND... runs the
# command, and counts it passed when it exits with STATUS and its output
# (stdout and stderr) matches REGEX; report prints the closing line and
# returns non-zero when anything failed.
bin=$1
src=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$src" || exit 1
tmp=$(mktemp -d)
trap 'chmod -R u+w "$tmp"; rm -rf "$tmp"' EXIT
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
