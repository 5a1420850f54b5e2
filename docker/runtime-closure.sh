#!/usr/bin/env bash
# runtime-closure.sh DEB: the packages apt must install with DEB (robosync's runtime package) on
# the base image: the closure of DEB's Depends (no recommends; a virtual package by what provides
# it), minus what the base image has. One per line, sorted. Used by fetch-runtime-debs.sh and
# tests/package/deb_test.sh.
set -euo pipefail
deb=$1
base=${ROBOSYNC_BASE_IMAGE:-debian:bookworm-slim}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Depends without versions (the first of alternatives).
dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/ //g' | grep -v '^$' | sort -u > "$tmp/depends"
docker run --rm "$base" dpkg-query -W -f '${Package}\n' | sort -u > "$tmp/base"
# apt-cache prints a real package at the start of a line and a virtual one as <name> (without
# its providers): a virtual one is replaced by its first provider (Reverse Provides of apt-cache
# showpkg, what apt would pick) and the closure taken again, until nothing new turns up.
cp "$tmp/depends" "$tmp/want"
while :; do
  apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces --no-enhances \
      $(cat "$tmp/want") > "$tmp/tree"
  awk '/^[a-z0-9]/ {print $1}' "$tmp/tree" | sed 's/:any$//' | sort -u > "$tmp/closure"
  for v in $(sed -n 's/^<\(.*\)>$/\1/p' "$tmp/tree" | sed 's/:any$//' | sort -u); do
    apt-cache showpkg "$v" | awk '/^Reverse Provides:/ {on = 1; next} on && NF {print $1}' | sort -u > "$tmp/by"
    # Provided by the base image already: apt installs nothing for it.
    [[ -n $(comm -12 "$tmp/by" "$tmp/base") ]] || head -n 1 "$tmp/by"
  done | sort -u > "$tmp/providers"
  new=$(comm -23 "$tmp/providers" "$tmp/closure")
  [[ -z $new ]] && break
  printf '%s\n' $new >> "$tmp/want"
  sort -u -o "$tmp/want" "$tmp/want"
done
comm -23 "$tmp/closure" "$tmp/base"
