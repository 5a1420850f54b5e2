#!/usr/bin/env bash
# Installs, from Debian's archive, whatever robosync's build and tests need and is missing.
# Idempotent: a machine that has everything is left alone (no apt-get at all).
set -euo pipefail

# clang-14 + libclang-rt-14-dev: libFuzzer (-fsanitize=fuzzer) for tests/fuzz/ (scripts/fuzz.sh).
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  gnuplot-nox
  libfastrtps-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  libssl-dev
  libfastcdr-dev zlib1g-dev  # record/: the agent record's frames (Fast CDR) and their CRC-32 (zlib)
  libtinyxml2-dev   # ros2/: the URDF made from a plant
  liburdfdom-dev liburdfdom-tools  # tests: the URDF read back by ROS's own parser and check_urdf (urdfdom: what robot_state_publisher uses)
  iproute2 nftables
  mmdebstrap   # docker/build-base-image.sh: the base image from Debian's packages (no registry needed)
  dpkg-dev     # scripts/package.sh: dpkg-shlibdeps (the .deb's Depends) and dpkg-scanpackages (tests/package)
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
