#!/usr/bin/env bash
# Sets up what is missing, builds robosync, and runs the demo swarm (three synchronized arms).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset default
cmake --build --preset default -j "$(nproc)" --target robosync
out=results/three-arms-pdplus
./build/default/bin/robosync sim config/three-arms-pdplus.yaml --out "$out"
echo "demo: summary in $(pwd)/$out/summary.json, time series in $(pwd)/$out/<robot id>.csv"
