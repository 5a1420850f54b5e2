#!/usr/bin/env bash
# The ROS 2 mirror's effect on the control loop, A/B in one go: the demo swarm (three arms,
# 1 kHz) run by `robosync launch` in turn without the mirror (base), with `ros2: {mirror: true}`
# (every control period, the worst case: mirror) and at 100 Hz (mirror100), each with /tf (the
# default) and without it (`ros2.tf: false`: JointState only, the -notf variants), ROUNDS times
# each, and per run the agents' wake-up lateness, overruns and the mirror's publish time (JointState
# and, with tf, /tf) from their JSON. Compare only runs of one invocation
# (the machine's load drifts). DDS domain 106.
#
#   bench/ros2_mirror_ab.sh [BUILD_DIR] [ROUNDS] [DURATION_S]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build/default}/bin
rounds=${2:-2}
duration=${3:-5.0}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

base=$work/base.yaml
sed -e "s/^name: three-arms-pdplus/name: ros2-ab-$$/" -e "s/^duration: 10.0/duration: $duration/" \
  "$here/config/three-arms-pdplus.yaml" > "$base"
{ cat "$base"; echo "ros2: {mirror: true}"; } > "$work/mirror.yaml"
{ cat "$base"; echo "ros2: {mirror: true, period: 0.01}"; } > "$work/mirror100.yaml"
{ cat "$base"; echo "ros2: {mirror: true, tf: false}"; } > "$work/mirror-notf.yaml"
{ cat "$base"; echo "ros2: {mirror: true, period: 0.01, tf: false}"; } > "$work/mirror100-notf.yaml"

summary() {  # DIR LABEL
  python3 - "$1" "$2" <<'EOF'
import json, sys, pathlib
d, label = pathlib.Path(sys.argv[1]), sys.argv[2]
late50, late99, over, pub50, pub99 = [], [], 0, [], []
for f in sorted(d.glob("arm*.json")):
    j = json.loads(f.read_text())
    late50.append(j["wakeup_lateness_us"]["p50"]); late99.append(j["wakeup_lateness_us"]["p99"])
    over += j["overruns"]
    if "ros2_mirror" in j:
        pub50.append(j["ros2_mirror"]["publish_us"]["p50"]); pub99.append(j["ros2_mirror"]["publish_us"]["p99"])
mean = lambda v: sum(v) / len(v) if v else float("nan")
print(f"{label:14s} wake-up lateness p50 {mean(late50):7.1f} us  p99 {mean(late99):7.1f} us  overruns {over:5d}"
      + (f"  mirror publish p50 {mean(pub50):5.1f} us  p99 {mean(pub99):6.1f} us" if pub50 else ""))
EOF
}

for ((r = 1; r <= rounds; ++r)); do
  for variant in base mirror mirror-notf mirror100 mirror100-notf; do
    out=$work/$variant-$r
    "$bin/robosync" launch "$work/$variant.yaml" --out "$out" --domain 106 --no-plots > "$out.log" 2>&1 ||
      { cat "$out.log"; exit 1; }
    summary "$out" "$variant"
  done
done
