#!/usr/bin/env bash
# Sets up what is missing, builds robosync, and runs the demo swarm (three synchronized arms).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset default
cmake --build --preset default -j "$(nproc)" --target robosync robosync-agent robosync-coordinator
bin=./build/default/bin
# 1. The whole swarm in one process, in virtual time.
"$bin/robosync" sim config/three-arms-pdplus.yaml --out results/demo-sim
# 2. The same swarm as a coordinator and three agent processes on Fast DDS, in real time (10 s).
"$bin/robosync" launch config/three-arms-pdplus.yaml --out results/demo-launch
echo "demo: results in $(pwd)/results/demo-sim and $(pwd)/results/demo-launch"
echo "      (summary.json, errors.png, one <robot id>.csv per robot; launch adds <id>.json and <id>.log)"
