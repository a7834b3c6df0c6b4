#!/usr/bin/env bash
# Downloads the arm64 builds of the project's libraries from Debian's
# archive with a private apt state (the host's dpkg is not touched) and
# unpacks them into a target root for toolchain/aarch64-linux-gnu.cmake.
#   toolchain/fetch-target-root.sh [TARGET_ROOT]   (default build/target-root-arm64)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=${1:-$here/../build/target-root-arm64}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/lists/partial" "$work/cache/archives/partial" "$work/debs" "$root"
: > "$work/status"
X=(-o APT::Architecture=arm64 -o APT::Architectures::=arm64
   -o Dir::State::Lists="$work/lists" -o Dir::Cache="$work/cache" -o Dir::State::status="$work/status")
apt-get "${X[@]}" update -qq
(cd "$work/debs" && apt-get "${X[@]}" download -qq \
   libccd-dev libccd2 libgtest-dev libgmock-dev libeigen3-dev libcli11-dev libtomlplusplus-dev)
for d in "$work"/debs/*.deb; do dpkg-deb -x "$d" "$root"; done
echo "target root ready: $root"
