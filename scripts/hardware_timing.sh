#!/usr/bin/env bash
# What driving an arm through ros2_control's topics costs (docs/hardware.md, "Measured"):
# config/external-hardware.yaml (arm1 simulated by its agent, arm2 and arm3 behind robosync-robot
# processes) launched at 1 kHz and at 250 Hz, each beside the same swarm with every arm simulated,
# REPEATS times, alternated; prints per rate the medians of the measurement age and the loop's
# round trip (p50 / p99 / max over the two external arms), the swarm's final and RMS sync error
# beside the all-simulated one's, and the CPU of a robot process. Then `robosync sim` of the same
# file with the modeled measurement delay swept: what the delay alone costs the control.
# Reported, not asserted: the machine is shared.
#   scripts/hardware_timing.sh [--bin build/ci/bin] [--repeats 3] [--duration 5] [--out DIR] [--domain 218]
set -euo pipefail
bin=build/ci/bin
repeats=3
duration=5
out=$(mktemp -d)
domain=218
while (($#)); do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    *) echo "hardware_timing.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
for ((i = 1; i <= repeats; i++)); do
  for period in 0.001 0.004; do
    for mode in external simulated; do
      tag=$mode-$period-$i
      file=$out/$tag.yaml
      # At 250 Hz the sampling alone takes the loop past K_d = 10's delay margin: K_d = 5 there
      # (docs/hardware.md, "What the delay costs"), for both variants.
      kd=10
      if [[ $period == 0.004 ]]; then kd=5; fi
      sed -e "s/name: external-hardware/name: hw-timing-$mode-${period#0.}-$i-$$/" -e "s/duration: 10.0/duration: $duration/" \
        -e "s/control_period: 0.001 /control_period: $period /" -e "s/kd: \[10, 10\]/kd: [$kd, $kd]/" config/external-hardware.yaml >"$file"
      if [[ $mode == simulated ]]; then
        # Every arm simulated: hardware sim, without the ros2_control sections and robot_process.
        python3 - "$file" <<'PY'
import sys
lines, keep, skipping = open(sys.argv[1]).read().split("\n"), [], False
for line in lines:
    indent = len(line) - len(line.lstrip())
    if skipping and line.strip() and indent <= 6:
        skipping = False
    if line.strip() == "ros2_control:":
        skipping = True
    if skipping or line.strip() == "robot_process: true":
        continue
    keep.append(line.replace("hardware: ros2_control", "hardware: sim"))
open(sys.argv[1], "w").write("\n".join(keep))
PY
      fi
      echo "hardware_timing: run $i of $repeats, period $period s, $mode"
      rm -rf "$out/run-$tag"
      "$bin/robosync" launch "$file" --out "$out/run-$tag" --domain "$domain" --no-plots >"$out/launch-$tag.log" 2>&1 ||
        { echo "hardware_timing: the launch failed: $out/launch-$tag.log" >&2; exit 1; }
    done
  done
done
python3 - "$out" <<'PY'
import csv, glob, json, statistics as st, sys
out = sys.argv[1]
med = st.median
for period in ("0.001", "0.004"):
    ext = [json.load(open(f"{r}/summary.json")) for r in sorted(glob.glob(f"{out}/run-external-{period}-*"))]
    sim = [json.load(open(f"{r}/summary.json")) for r in sorted(glob.glob(f"{out}/run-simulated-{period}-*"))]
    hw = [json.load(open(f))["hardware"] for r in glob.glob(f"{out}/run-external-{period}-*") for f in (f"{r}/arm2.json", f"{r}/arm3.json")]
    rp = [s["robots"][a]["robot_process"] for s in ext for a in ("arm2", "arm3")]
    rate = round(1 / float(period))
    print(f"{rate} Hz, {len(ext)} runs:")
    for k in ("p50", "p99", "max"):
        print(f"  measurement age {k}: {med(h['measurement_age_us'][k] for h in hw):8.0f} us   "
              f"round trip {k}: {med(h['round_trip_us'][k] for h in hw):8.0f} us")
    print(f"  steps: fresh {med(h['fresh_steps'] for h in hw):.0f}, held {med(h['held_steps'] for h in hw):.0f}, "
          f"stale {max(h['stale_steps'] for h in hw)} (max); JointStates superseded {med(h['superseded'] for h in hw):.0f}")
    def settled(mode):
        # RMS of the agents' own sync_error column once the swarm has pulled together (t >= 2 s),
        # over the three arms: the steady lag a delayed measurement leaves.
        out_rms = []
        for r in sorted(glob.glob(f"{out}/run-{mode}-{period}-*")):
            vals = []
            for a in ("arm1", "arm2", "arm3"):
                rows = list(csv.DictReader(open(f"{r}/{a}.csv")))
                vals += [float(x["sync_error"]) ** 2 for x in rows if float(x["t"]) >= 2.0]
            out_rms.append((sum(vals) / len(vals)) ** 0.5)
        return med(out_rms)
    for name, mode, runs in (("external", "external", ext), ("all simulated", "simulated", sim)):
        print(f"  {name:13}: final sync {med(s['max_final_sync_error'] for s in runs):.3g} rad, "
              f"settled RMS sync (t >= 2 s) {settled(mode):.3g} rad, "
              f"RMS tracking (arm2) {med(s['robots']['arm2']['rms_tracking_error'] for s in runs):.3g} rad")
    print(f"  robot process CPU: {100 * med(p['cpu_per_wall'] for p in rp):.1f} % of a core (median), "
          f"overruns {med(p['overruns'] for p in rp):.0f}")
PY
echo "hardware_timing: robosync sim with the modeled measurement delay swept (arm2 and arm3; 10 s, 1 kHz), K_d 20 and 10:"
for kd in 20 10; do
for delay in 0 0.001 0.0012 0.0015 0.002 0.003 0.005 0.010; do
  file=$out/sim-$kd-$delay.yaml
  sed -e "s/measurement_timeout: 0.01 /measurement_timeout: 0.05 /" -e "s/kd: \[10, 10\]/kd: [$kd, $kd]/" config/external-hardware.yaml >"$file"
  # Both external arms get the delay (arm3's section has no measurement_delay key: add it to both).
  sed -i -e "s|^      ros2_control:|      ros2_control:\n        measurement_delay: $delay|" "$file"
  "$bin/robosync" sim -q --no-plots "$file" --out "$out/sim-$kd-$delay" >/dev/null 2>&1 || true  # a diverged run exits 1
  python3 - "$out/sim-$kd-$delay/summary.json" "$delay" "$kd" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); r = s["robots"]
g = lambda v: "diverged" if v is None else f"{v:.3g}"
print(f"  K_d {sys.argv[3]}, delay {1e3 * float(sys.argv[2]):4.1f} ms: RMS tracking arm1 {g(r['arm1']['rms_tracking_error'])}, "
      f"arm2 {g(r['arm2']['rms_tracking_error'])}, arm3 {g(r['arm3']['rms_tracking_error'])} rad; "
      f"RMS sync arm2 {g(r['arm2']['rms_sync_error'])} rad; final sync {g(s['max_final_sync_error'])} rad")
PY
done
done
echo "hardware_timing: runs in $out"
