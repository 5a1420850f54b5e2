#!/usr/bin/env bash
# Builds the base image `debian:bookworm-slim` from Debian's packages when the Docker Engine does
# not have it, so docker/Dockerfile (FROM debian:bookworm-slim) builds unchanged here, where no
# image registry is reachable, and on a machine that pulls the same tag from a registry.
#
# A minimal bookworm root file system (mmdebstrap, variant minbase: what `debian:bookworm-slim`
# is made of, without documentation, man pages and locales) from the same Debian mirrors the
# host's apt uses, then `docker import`. Idempotent: an existing image is left alone (about 2 s).
#
#   docker/build-base-image.sh           # build when missing
#   docker/build-base-image.sh --force   # build again (replaces the tag)
set -euo pipefail

TAG=${ROBOSYNC_BASE_IMAGE:-debian:bookworm-slim}
SUITE=bookworm
force=0
[[ ${1:-} == --force ]] && force=1

command -v docker >/dev/null || { echo "build-base-image: docker is not installed" >&2; exit 1; }
docker info >/dev/null 2>&1 || { echo "build-base-image: no Docker Engine answers (is dockerd running? are you in group docker?)" >&2; exit 1; }

if ((force == 0)) && docker image inspect "$TAG" >/dev/null 2>&1; then
  echo "build-base-image: $TAG present ($(docker image inspect -f '{{.Id}}' "$TAG" | cut -c8-19)): nothing to do"
  exit 0
fi

if ! command -v mmdebstrap >/dev/null; then
  echo "build-base-image: mmdebstrap is missing (scripts/setup.sh installs it: apt-get install mmdebstrap)" >&2
  exit 1
fi

# The host's own Debian mirrors for this suite (main, -updates, -security), read from apt: the
# image gets exactly the archive the host builds against.
mapfile -t mirrors < <(apt-get indextargets --format '$(TARGET_OF) $(REPO_URI) $(RELEASE) $(COMPONENT)' \
  | awk -v s="$SUITE" '$1 == "deb" && $4 == "main" && ($3 == s || $3 == s "-updates" || $3 == s "-security") {print "deb " $2 " " $3 " main"}' \
  | sort -u)
if ((${#mirrors[@]} == 0)); then
  echo "build-base-image: apt knows no Debian $SUITE mirror (run apt-get update; is this a $SUITE host?)" >&2
  exit 1
fi
echo "build-base-image: building $TAG from ${#mirrors[@]} apt source(s): ${mirrors[*]}"

started=$(date +%s)
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO=sudo   # mmdebstrap's root mode; unshare mode needs user namespaces
args=(--variant=minbase --mode=root --format=tar
  --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-include=/usr/share/doc/*/copyright'
  --dpkgopt='path-exclude=/usr/share/man/*' --dpkgopt='path-exclude=/usr/share/info/*'
  --dpkgopt='path-exclude=/usr/share/locale/*' --dpkgopt='path-include=/usr/share/locale/locale.alias'
  --aptopt='APT::Install-Recommends "false"'
  --customize-hook='rm -rf "$1"/var/lib/apt/lists/* "$1"/var/cache/apt/*.bin "$1"/var/log/*.log')
# The mirrors as one sources.list on standard input ("-").
printf '%s\n' "${mirrors[@]}" | $SUDO mmdebstrap "${args[@]}" "$SUITE" - - \
  | docker import --change 'CMD ["bash"]' \
      --message "robosync docker/build-base-image.sh: mmdebstrap $SUITE minbase" - "$TAG" >/dev/null
echo "build-base-image: $TAG built in $(( $(date +%s) - started )) s, $(docker image inspect -f '{{.Size}}' "$TAG" | awk '{printf "%.0f MB", $1/1e6}')"
