#!/usr/bin/env bash
# tests/package/run.sh BUILD_DIR: installs BUILD_DIR (both components) into a temporary prefix,
# configures and builds the consumer project of this folder against that prefix alone, and runs
# it (a PD+ step through robosync::control and robosync::plants). ctest runs it (label package).
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/robosync-package.XXXXXX)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
echo "installed: $(find "$work/prefix" -type f | wc -l) files under $work/prefix"
# Only the prefix: the consumer must not find the source tree or the build tree.
cmake -S "$here" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
grep -q "robosync_DIR:PATH=$work/prefix/" "$work/build/CMakeCache.txt" || { echo "robosync was not found in the prefix"; exit 1; }
cmake --build "$work/build" >"$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/pd_step"
