#!/usr/bin/env bash
# Builds the robosync image (docker/Dockerfile) from this checkout's build: its runtime Debian
# package (scripts/package.sh: robosync, robosync-agent, robosync-coordinator, stripped) installed
# with apt, which brings the Debian runtime packages their shared libraries come from. Makes the base image first when the engine lacks it
# (docker/build-base-image.sh). Idempotent: an image built from the same binaries is kept.
#
#   docker/build-images.sh                      # binaries from build/ci, else build/default
#   docker/build-images.sh --build-dir build/x  # from that build
#   docker/build-images.sh --tag robosync:dev   # another tag (default robosync:latest)
#   docker/build-images.sh --skip-if-no-docker  # exit 77 (ctest: skipped) without a Docker Engine
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build_dir=""
tag=robosync:latest
no_docker_status=1
while (($#)); do
  case $1 in
    --build-dir) build_dir=$2; shift 2 ;;
    --tag) tag=$2; shift 2 ;;
    --skip-if-no-docker) no_docker_status=77; shift ;;
    *) echo "build-images: unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
  esac
done

if ! command -v docker >/dev/null || ! docker info >/dev/null 2>&1; then
  echo "build-images: no Docker Engine answers here (docker missing, dockerd not running, or no permission): no image built" >&2
  exit "$no_docker_status"
fi

if [[ -z $build_dir ]]; then
  for d in "$root/build/ci" "$root/build/default"; do
    [[ -x $d/bin/robosync-agent ]] && { build_dir=$d; break; }
  done
  [[ -n $build_dir ]] || { echo "build-images: no build found in build/ci or build/default (cmake --preset ci && cmake --build --preset ci)" >&2; exit 1; }
fi
started=$(date +%s)
# The image installs robosync's runtime package, as a robot host would (docs/install.md).
"$root/scripts/package.sh" --build-dir "$build_dir"
deb=$(ls "$build_dir"/packages/robosync_*_amd64.deb)
"$here/build-base-image.sh"

ctx=$(mktemp -d /tmp/robosync-image.XXXXXX)
trap 'rm -rf "$ctx"' EXIT
mkdir -p "$ctx/debs"
cp "$here/Dockerfile" "$here/robosync-health" "$ctx/"

# Kept when the package's files and the Dockerfile are those of the existing image (the files'
# contents only: a new package of the same build has new time stamps, not a new image).
digest=$( (dpkg-deb --fsys-tarfile "$deb" | tar -xO; dpkg-deb -f "$deb" Depends; cat "$ctx/Dockerfile" "$ctx/robosync-health") | sha256sum | cut -c1-16)
if [[ $(docker image inspect -f '{{index .Config.Labels "robosync.context"}}' "$tag" 2>/dev/null || true) == "$digest" ]]; then
  echo "build-images: $tag is up to date (context $digest)"
  exit 0
fi

# Containers on the default bridge may or may not reach the Debian mirrors the host uses. When
# they do not, the package's dependencies are downloaded here by apt into a local repository in
# the build context (the Dockerfile takes either path unchanged).
cp "$deb" "$ctx/debs/"
if ! docker run --rm debian:bookworm-slim apt-get update -q >"$ctx/probe.log" 2>&1 || grep -q '^Err:\|^W: Failed' "$ctx/probe.log"; then
  echo "build-images: containers cannot reach the Debian mirror: installing from a local repository made on the host"
  "$here/fetch-runtime-debs.sh" "$deb" "$ctx/debs"
fi
rm -f "$ctx/probe.log"

echo "build-images: building $tag from $deb"
DOCKER_BUILDKIT=0 docker build --label "robosync.context=$digest" --label "robosync.source=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  -t "$tag" "$ctx"
echo "build-images: $tag built in $(( $(date +%s) - started )) s (base image included), $(docker image inspect -f '{{.Size}}' "$tag" | awk '{printf "%.0f MB", $1/1e6}')"
