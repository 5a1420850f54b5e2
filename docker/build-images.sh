#!/usr/bin/env bash
# Builds the robosync image (docker/Dockerfile) from this checkout's build: robosync,
# robosync-agent and robosync-coordinator (debug info stripped) with the Debian runtime packages
# their shared libraries come from. Makes the base image first when the engine lacks it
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
bins=(robosync robosync-agent robosync-coordinator)
for b in "${bins[@]}"; do
  [[ -x $build_dir/bin/$b ]] || { echo "build-images: $build_dir/bin/$b is missing (build it first)" >&2; exit 1; }
done

started=$(date +%s)
"$here/build-base-image.sh"

ctx=$(mktemp -d /tmp/robosync-image.XXXXXX)
trap 'rm -rf "$ctx"' EXIT
mkdir -p "$ctx/bin" "$ctx/debs"
for b in "${bins[@]}"; do
  # Debug info is most of a -g build's size; symbols stay for readable backtraces.
  objcopy --strip-debug "$build_dir/bin/$b" "$ctx/bin/$b"
done
cp "$here/Dockerfile" "$here/robosync-health" "$ctx/"

# The Debian packages that own the binaries' shared libraries.
mapfile -t libs < <(for b in "${bins[@]}"; do ldd "$ctx/bin/$b"; done | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u)
missing=$(for b in "${bins[@]}"; do ldd "$ctx/bin/$b"; done | awk '/not found/ {print $1}' | sort -u)
[[ -z $missing ]] || { echo "build-images: libraries not found on this host: $missing" >&2; exit 1; }
for l in "${libs[@]}"; do
  dpkg -S "$(readlink -f "$l")" 2>/dev/null || dpkg -S "$l"
done | cut -d: -f1 | sort -u > "$ctx/runtime-packages.txt"
echo "build-images: runtime packages: $(tr '\n' ' ' < "$ctx/runtime-packages.txt")"

# Kept when the binaries, packages and Dockerfile are those of the existing image.
digest=$(cd "$ctx" && cat bin/* runtime-packages.txt Dockerfile robosync-health | sha256sum | cut -c1-16)
if [[ $(docker image inspect -f '{{index .Config.Labels "robosync.context"}}' "$tag" 2>/dev/null || true) == "$digest" ]]; then
  echo "build-images: $tag is up to date (context $digest)"
  exit 0
fi

# Containers on the default bridge may or may not reach the Debian mirrors the host uses. When
# they do not, the packages and their dependencies are downloaded here by apt and installed from
# the build context (the Dockerfile takes either path unchanged).
if ! docker run --rm debian:bookworm-slim apt-get update -q >"$ctx/probe.log" 2>&1 || grep -q '^Err:\|^W: Failed' "$ctx/probe.log"; then
  echo "build-images: containers cannot reach the Debian mirror: installing from .deb files fetched on the host"
  "$here/fetch-runtime-debs.sh" "$ctx/runtime-packages.txt" "$ctx/debs"
fi

echo "build-images: building $tag from $build_dir"
DOCKER_BUILDKIT=0 docker build --label "robosync.context=$digest" --label "robosync.source=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  -t "$tag" "$ctx"
echo "build-images: $tag built in $(( $(date +%s) - started )) s (base image included), $(docker image inspect -f '{{.Size}}' "$tag" | awk '{printf "%.0f MB", $1/1e6}')"
