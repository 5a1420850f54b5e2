#!/usr/bin/env bash
# Builds the Debian packages of robosync (docs/install.md) with CPack from a build tree:
#   robosync_<version>_amd64.deb      the executables and the example swarm files (runtime)
#   robosync-dev_<version>_amd64.deb  the static libraries, headers and CMake package (dev)
# The runtime package's Depends come from dpkg-shlibdeps (the Debian packages of the libraries the
# executables link), so it installs on bookworm with `apt-get install ./robosync_*.deb`.
#
#   scripts/package.sh                       # from build/ci (built first if needed), into build/ci/packages
#   scripts/package.sh --build-dir build/x   # another build tree
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/ci
while (($#)); do
  case $1 in
    --build-dir) build=$2; shift 2 ;;
    *) echo "package: unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
  esac
done
[[ -f $build/CPackConfig.cmake ]] || { echo "package: $build is not a configured build tree (cmake --preset ci)" >&2; exit 1; }
command -v dpkg-shlibdeps >/dev/null || { echo "package: dpkg-shlibdeps is missing (apt-get install dpkg-dev)" >&2; exit 1; }
cmake --build "$build" --target robosync robosync-agent robosync-coordinator robosync_plants robosync_control \
  robosync_transport robosync_agent
out=$build/packages
rm -rf "$out"
mkdir -p "$out"
(cd "$out" && cpack --config "$(cd ../ && pwd)/CPackConfig.cmake" -G DEB >cpack.log) || { cat "$out/cpack.log"; exit 1; }
for deb in "$out"/*.deb; do
  echo "package: $deb ($(du -h "$deb" | cut -f1))"
  dpkg-deb -f "$deb" Package Version Architecture Depends | sed 's/^/  /'
done
