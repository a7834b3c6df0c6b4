# Shared by scripts/preclinical-seeds.sh and scripts/fault-seeds.sh (sourced,
# from the source tree's root): one `dentibot-experiments` command over
# several seeds into a temporary directory.
#   experiment_seeds SCRIPT COMMAND [COMMAND OPTIONS ...] -- "$@"
# reads the caller's arguments ([--seeds "1 2 3 4 5"] [--bin DIR]
# [-- OPTIONS], OPTIONS passed on to every run), runs
#   dentibot-experiments COMMAND --seed S --out $tmp/S [COMMAND OPTIONS] [OPTIONS]
# for each seed, and leaves $seeds, $tmp (removed on exit), $experiments and
# $command_line (the command as run, with N for the seed) set.
experiment_seeds() {
  local script=$1 command=$2
  shift 2
  local fixed=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do fixed+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  seeds="1 2 3 4 5"
  local bin=build/host-release extra=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --seeds) seeds=$2; shift 2 ;;
      --bin) bin=$2; shift 2 ;;
      --) shift; extra=("$@"); break ;;
      *) echo "$script: unknown option $1 (see the script's header)" >&2; exit 2 ;;
    esac
  done
  experiments=$bin/tools/dentibot-experiments
  if [ ! -x "$experiments" ]; then
    echo "$script: $experiments not found: build it first (cmake --build --preset host-release --target dentibot-experiments)" >&2
    exit 2
  fi
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  local s
  for s in $seeds; do
    echo "seed $s ..." >&2
    if ! "$experiments" "$command" "${fixed[@]}" --seed "$s" --out "$tmp/$s" "${extra[@]}" > "$tmp/$s.log" 2>&1; then
      cat "$tmp/$s.log" >&2
      echo "$script: $command --seed $s failed" >&2
      exit 2
    fi
  done
  local all=("${fixed[@]}" "${extra[@]}")
  command_line="$experiments $command${all[*]:+ ${all[*]}} --seed N --out DIR"
}
