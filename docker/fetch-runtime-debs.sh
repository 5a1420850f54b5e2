#!/usr/bin/env bash
# fetch-runtime-debs.sh PACKAGES.txt DIR: downloads (apt-get download, on the host) the listed
# packages and every dependency the base image lacks into DIR, for docker/Dockerfile's dpkg -i
# path where containers cannot reach a Debian mirror. Called by build-images.sh.
set -euo pipefail
list=$1
dir=$2
base=${ROBOSYNC_BASE_IMAGE:-debian:bookworm-slim}
mkdir -p "$dir"
# What the base image has already.
docker run --rm "$base" dpkg-query -W -f '${Package}\n' | sort -u > "$dir/.base"
# The dependency closure (no recommends), real packages only (virtual ones print as <name>).
mapfile -t want < "$list"
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces --no-enhances \
    "${want[@]}" | awk '/^[a-z0-9]/ {print $1}' | sed 's/:any$//' | sort -u > "$dir/.closure"
comm -23 "$dir/.closure" "$dir/.base" > "$dir/.fetch"
echo "fetch-runtime-debs: $(wc -l < "$dir/.fetch") packages to download"
(cd "$dir" && xargs -a .fetch apt-get download -q)
rm -f "$dir/.base" "$dir/.closure" "$dir/.fetch"
