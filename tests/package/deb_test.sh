#!/usr/bin/env bash
# tests/package/deb_test.sh BUILD_DIR: the runtime package on a fresh Debian bookworm container.
# Builds the .debs (scripts/package.sh), then in a container of the bare base image runs
# `apt-get install ./robosync_<version>_amd64.deb` and the demo swarm (robosync launch of
# /usr/share/robosync/config/three-arms-pdplus.yaml, every process a DDS participant in the
# container). Checks that apt pulled in the package's dependency closure and nothing else (no
# -dev package, no compiler), that every executable finds its libraries, and that the swarm
# converged. Where containers cannot reach a Debian mirror, the closure is served to apt from a
# local repository made on the host (apt-get download + dpkg-scanpackages), so apt still does the
# resolving (then the check is that apt took the package's closure and nothing of the base image
# was missing). Exit 77 (ctest: skipped) without a Docker Engine.
set -euo pipefail
build=$(cd "$1" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
base=${ROBOSYNC_BASE_IMAGE:-debian:bookworm-slim}
if ! command -v docker >/dev/null || ! docker info >/dev/null 2>&1; then
  echo "deb_test: no Docker Engine answers here: skipped"
  exit 77
fi

"$root/scripts/package.sh" --build-dir "$build"
deb=$(ls "$build"/packages/robosync_*_amd64.deb)
"$root/docker/build-base-image.sh"

work=$(mktemp -d /tmp/robosync-deb-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/repo" "$work/out"
cp "$deb" "$work/repo/"

# What the package says it needs: its Depends, without versions (the first of alternatives).
dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/ //g' | grep -v '^$' | sort -u > "$work/depends.txt"
echo "deb_test: Depends: $(tr '\n' ' ' < "$work/depends.txt")"
for lib in libfastrtps libddsc libyaml-cpp libspdlog libssl; do
  grep -q "^$lib" "$work/depends.txt" || { echo "deb_test: Depends lacks $lib*: dpkg-shlibdeps did not run?"; exit 1; }
done
# Their closure, minus what the base image has: what apt must install besides robosync.
"$root/docker/runtime-closure.sh" "$deb" > "$work/expected.txt"
echo robosync >> "$work/expected.txt"
sort -u -o "$work/expected.txt" "$work/expected.txt"

# ROBOSYNC_DEB_SOURCES=local takes the local repository even where a mirror is reachable.
sources=mirror
if [[ ${ROBOSYNC_DEB_SOURCES:-} == local ]] || ! docker run --rm "$base" apt-get update -q >"$work/probe.log" 2>&1 ||
   grep -q '^Err:\|^W: Failed' "$work/probe.log"; then
  sources=local
  "$root/docker/fetch-runtime-debs.sh" "$deb" "$work/repo"
  echo "deb_test: containers reach no Debian mirror: apt installs from a local repository made on the host"
fi

docker run --rm -e SOURCES=$sources -v "$work/repo:/repo:ro" -v "$work/out:/out" "$base" bash -c '
  set -euo pipefail
  dpkg-query -W -f "\${Package}\n" | sort -u > /tmp/before
  if [[ $SOURCES == local ]]; then
    rm -f /etc/apt/sources.list /etc/apt/sources.list.d/*
    echo "deb [trusted=yes] file:/repo ./" > /etc/apt/sources.list
  fi
  apt-get update -q > /out/apt-update.log 2>&1
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends /repo/robosync_*_amd64.deb > /out/apt-install.log 2>&1
  dpkg-query -W -f "\${Package}\n" | sort -u > /tmp/after
  comm -13 /tmp/before /tmp/after > /out/installed.txt
  for exe in robosync robosync-agent robosync-coordinator robosync-robot; do
    ! ldd "/usr/bin/$exe" | grep "not found" || { echo "$exe: a library is missing"; exit 1; }
  done
  robosync launch /usr/share/robosync/config/three-arms-pdplus.yaml --out /tmp/run --no-plots > /out/launch.log 2>&1
  cp /tmp/run/summary.json /out/
' || { echo "deb_test: the container failed:"; tail -20 "$work"/out/*.log; exit 1; }

echo "deb_test: apt installed $(wc -l < "$work/out/installed.txt") packages"
if grep -- '-dev$' "$work/out/installed.txt"; then echo "deb_test: -dev packages installed with the runtime package"; exit 1; fi
extra=$(comm -13 "$work/expected.txt" "$work/out/installed.txt")
missing=$(comm -23 "$work/expected.txt" "$work/out/installed.txt")
[[ -z $extra ]] || { echo "deb_test: installed beyond the dependency closure: $extra"; exit 1; }
[[ -z $missing ]] || { echo "deb_test: in the closure but not installed: $missing"; exit 1; }
python3 - "$work/out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("deb_test: demo swarm in the container: converged %s, max final sync error %.3e %s" % (
    s["converged"], s["max_final_sync_error"], s["units"]))
sys.exit(0 if s["converged"] and s["max_final_sync_error"] < 1e-3 else 1)
PY
