#!/usr/bin/env bash
# fetch-runtime-debs.sh DEB DIR: a local apt repository in DIR for installing DEB (robosync's
# runtime package, scripts/package.sh) where containers cannot reach a Debian mirror: DEB, every
# package of its Depends closure that the base image lacks (apt-get download, on the host), and
# the Packages index (dpkg-scanpackages). apt in the container still resolves the dependencies
# itself (`deb [trusted=yes] file:DIR ./`). Called by build-images.sh and tests/package/deb_test.sh.
set -euo pipefail
deb=$1
dir=$2
mkdir -p "$dir"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$(dirname "$0")/runtime-closure.sh" "$deb" > "$tmp/fetch"
echo "fetch-runtime-debs: $(wc -l < "$tmp/fetch") packages to download"
(cd "$dir" && xargs -a "$tmp/fetch" apt-get download -q >/dev/null)
cp "$deb" "$dir/"
(cd "$dir" && dpkg-scanpackages --multiversion . /dev/null 2>/dev/null > Packages)
