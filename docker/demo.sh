#!/usr/bin/env bash
# The demo swarm in containers, one command from a clean checkout (docs/docker.md):
#   docker/demo.sh [OUT]        # default OUT: results/docker-demo
# Installs what is missing (scripts/setup.sh), builds robosync when it is not built, builds the
# base and robosync images when they are missing or stale, then runs config/docker-three-arms.yaml
# as a coordinator and three agent containers on their own bridge network, and prints the summary.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/docker-demo}

bash scripts/setup.sh
build=build/ci
if [[ ! -x $build/bin/robosync-agent ]]; then
  build=build/default
  if [[ ! -x $build/bin/robosync-agent ]]; then
    cmake --preset default
    cmake --build --preset default -j "$(nproc)" --target robosync robosync-agent robosync-coordinator
  fi
fi
docker/build-images.sh --build-dir "$build"
"$build/bin/robosync" compose config/docker-three-arms.yaml --out "$out" --run
echo
echo "summary ($out/summary.json):"
python3 - "$out/summary.json" <<'PY' 2>/dev/null || cat "$out/summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
print(f"  swarm {s['swarm']}: {s['mode']}, {len(s['robots'])} agents, max final sync error {s['max_final_sync_error']:.2e} {s['units']}, "
      f"max final tracking error {s['max_final_tracking_error']:.2e} {s['units']}")
for rid, r in s["robots"].items():
    print(f"  {rid:6} {r['container']:28} {r['address']:15} final sync {r['final_sync_error']:.2e}  "
          f"peer age p50 {r['peer_age_us']['p50']:.0f} us  p99 {r['peer_age_us']['p99']:.0f} us  overruns {r['overruns']}")
PY
