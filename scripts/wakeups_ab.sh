#!/usr/bin/env bash
# Wake-ups per control step of two builds, paired (docs/scale.md, "Wake-ups"): the same generated
# swarm (N two-link PD+ arms at 1 kHz, `robosync scale`'s) launched by each build in turn,
# REPEATS times, A then B; per run the medians over the agents of the agent JSON's
# context_switches (every thread's wake-ups per step, the control thread's switches, the first
# thread the process made after the main one: on Fast DDS its timed-event thread), CPU and
# overruns. Reported, not asserted: the machine is shared.
#   scripts/wakeups_ab.sh --a OLD_BIN_DIR --b NEW_BIN_DIR [--n 4] [--topology all-to-all]
#       [--middleware fastdds] [--repeats 3] [--duration 6] [--out DIR] [--domain 140]
set -euo pipefail
a=""
b=build/ci/bin
n=4
topology=all-to-all
middleware=fastdds
repeats=3
duration=6
out=$(mktemp -d)
domain=140
while (($#)); do
  case $1 in
    --a) a=$2; shift 2 ;;
    --b) b=$2; shift 2 ;;
    --n) n=$2; shift 2 ;;
    --topology) topology=$2; shift 2 ;;
    --middleware) middleware=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    *) echo "wakeups_ab.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
[[ -n $a ]] || { echo "wakeups_ab.sh: --a OLD_BIN_DIR is required" >&2; exit 2; }
mkdir -p "$out"
swarm() {  # the swarm file of one run
  python3 - "$1" "$n" "$duration" "$topology" "$middleware" "$domain" "$2" <<'PY'
import sys
f, n, dur, topo, mw, domain, name = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7]
y = f"""name: {name}
control_period: 0.001
duration: {dur}
integration_substeps: 1
log_every: 10
defaults:
  plant: {{type: planar, plane: vertical, links: [{{length: 0.5, mass: 2.0}}, {{length: 0.4, mass: 1.5}}]}}
  controller: {{type: pdplus, kp: 100, kd: 20}}
robots:
"""
for i in range(n):
    y += f"  - {{id: a{i:02d}, initial: {{q: [{0.4 - 0.8 * i / max(1, n - 1):.3f}, {-0.3 + 0.6 * i / max(1, n - 1):.3f}]}}}}\n"
y += f"""coupling: {{topology: {topo}, gain: 1.0}}
trajectory: {{type: sinusoid, amplitude: [0.5, 0.3], frequency: 0.25}}
dds: {{domain: {domain}, middleware: {mw}, transports: udp}}
runtime: {{ready_timeout: 90}}
"""
open(f, "w").write(y)
PY
}
for ((r = 1; r <= repeats; r++)); do
  for side in a b; do
    bin=$a; [[ $side == b ]] && bin=$b
    d="$out/$side-r$r"
    rm -rf "$d" && mkdir -p "$d"
    swarm "$d/swarm.yaml" "wakeups-$$-$side-$r"
    "$bin/robosync" launch "$d/swarm.yaml" --out "$d" --no-plots >"$d/launch.log" 2>&1 || echo "$side r$r: launch failed (see $d/launch.log)"
    python3 - "$d" "$side" "$r" <<'PY'
import glob, json, statistics, sys
d, side, r = sys.argv[1:4]
first, every, control, cpu, overruns = [], [], [], [], []
for f in sorted(glob.glob(d + "/a*.json")):
    j = json.load(open(f))
    cs = j.get("context_switches")
    if cs is None:
        sys.exit(f"{f}: no context_switches (a build before issue 19?)")
    threads = sorted(cs["threads"], key=lambda t: t["tid"])
    first.append(threads[1]["wakeups_per_step"] if len(threads) > 1 else 0.0)
    every.append(cs["per_step"]["wakeups"])
    control.append(cs["control_per_step"]["total"])
    cpu.append(100 * j["cpu_run_s"] / j["run_wall_s"])
    overruns.append(100 * j["overruns"] / max(1, j["steps"]))
m = statistics.median
print(f"{side} r{r}: wake-ups/step all threads {m(every):.2f}, first thread after main {m(first):.2f}, "
      f"control switches/step {m(control):.2f}, CPU/agent {m(cpu):.1f} %, overruns {m(overruns):.2f} %")
PY
  done
done
echo "runs in $out"
