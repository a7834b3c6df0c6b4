# Shared by scripts/procedure-seeds.sh and scripts/speed-check-seeds.sh
# (sourced, from the source tree's root): `dentibot sim` over several seeds.
#   sim_seeds_option SCRIPT OPTION VALUE
# takes one of the common options, --seeds, --duration or --bin, into
# $seeds, $duration or $bin (each then takes two arguments); any other
# option exits 2 naming SCRIPT.
#   sim_seeds_start SCRIPT BIN
# sets $dentibot (BIN's dentibot; exits 2 naming SCRIPT when it is not
# built) and $tmp, a temporary directory removed on exit.
#   sim_seeds_parallel JOBS FUNCTION
# runs FUNCTION (exported with export -f) once per line of standard input,
# the line's words its arguments, JOBS at a time; their standard output
# goes to its own.
sim_seeds_start() {
  local script=$1 bin=$2
  dentibot=$bin/firmware/robot_root/dentibot
  if [ ! -x "$dentibot" ]; then
    echo "$script: $dentibot not found: build it first (cmake --build --preset host-release --target dentibot)" >&2
    exit 2
  fi
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
}

sim_seeds_option() {
  case "$2" in
    --seeds) seeds=$3 ;;
    --duration) duration=$3 ;;
    --bin) bin=$3 ;;
    *) echo "$1: unknown option $2 (see the script's header)" >&2; exit 2 ;;
  esac
}

sim_seeds_parallel() {
  # shellcheck disable=SC2016 # the function's arguments, expanded by the child bash
  xargs -P "$1" -L 1 bash -c "$2"' "$@"' _
}
