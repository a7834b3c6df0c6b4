#!/usr/bin/env bash
# Downloads the target builds of the project's libraries from Debian's
# archive with a private apt state (the host's dpkg is not touched) and
# unpacks them into a target root for the toolchain files.
#   toolchain/fetch-target-root.sh [arm64|armhf] [TARGET_ROOT]
#   (default arm64 into build/target-root-arm64; armhf into build/target-root-armhf)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
arch=${1:-arm64}
case "$arch" in
  arm64|armhf) ;;
  *) echo "fetch-target-root: the architecture is arm64 or armhf, not $arch" >&2; exit 2 ;;
esac
root=${2:-$here/../build/target-root-$arch}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/lists/partial" "$work/cache/archives/partial" "$work/debs" "$root"
: > "$work/status"
X=(-o APT::Architecture="$arch" -o APT::Architectures::="$arch"
   -o Dir::State::Lists="$work/lists" -o Dir::Cache="$work/cache" -o Dir::State::status="$work/status")
apt-get "${X[@]}" update -qq
(cd "$work/debs" && apt-get "${X[@]}" download -qq \
   libccd-dev libccd2 libgtest-dev libgmock-dev libeigen3-dev libcli11-dev libtomlplusplus-dev \
   zlib1g zlib1g-dev libpng16-16 libpng-dev)
for d in "$work"/debs/*.deb; do dpkg-deb -x "$d" "$root"; done
# Development links that point at an absolute path (zlib1g-dev's libz.so ->
# /lib/...) would name the host's library: point them into the root.
find "$root" -type l -lname '/*' | while read -r link; do
  ln -sfn "$root$(readlink "$link")" "$link"
done
echo "target root ready ($arch): $root"
