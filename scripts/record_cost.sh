#!/usr/bin/env bash
# What recording costs a real agent (docs/record.md, "Measured"): the demo swarm (three agents,
# 1 kHz) launched for 5 s with record: true and without, alternated, REPEATS pairs; prints the
# medians of overruns, wake-up lateness and CPU per agent, and checks that every record replays
# bit for bit (robosync replay --check). Reported, not asserted: the machine is shared.
#   scripts/record_cost.sh [--bin build/ci/bin] [--repeats 5] [--out DIR] [--domain 144]
set -euo pipefail
bin=build/ci/bin
repeats=5
out=$(mktemp -d)
domain=144
while (($#)); do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    *) echo "record_cost.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
for ((i = 1; i <= repeats; i++)); do
  for mode in off on; do
    file=$out/swarm-$mode.yaml
    sed -e "s/name: three-arms-pdplus/name: record-cost-$mode-$i-$$/" -e 's/duration: 10.0/duration: 5.0/' config/three-arms-pdplus.yaml >"$file"
    if [[ $mode == on ]]; then echo "record: true" >>"$file"; fi
    rm -rf "$out/run-$mode-$i"
    echo "record_cost: pair $i of $repeats, recording $mode"
    "$bin/robosync" launch "$file" --out "$out/run-$mode-$i" --domain "$domain" --no-plots >"$out/launch-$mode-$i.log" 2>&1
  done
done
for run in "$out"/run-on-*; do
  for rec in "$run"/*.rec; do
    id=$(basename "$rec" .rec)
    "$bin/robosync" replay -q --no-plots "$rec" --out "$out/replay/$(basename "$run")/$id" --check | grep -q "check: identical" ||
      { echo "record_cost: $rec does not replay bit for bit" >&2; exit 1; }
  done
done
python3 - "$out" <<'PY'
import glob, json, statistics as st, sys
out = sys.argv[1]
for mode in ("off", "on"):
    rows = [json.load(open(f)) for f in glob.glob(f"{out}/run-{mode}-*/arm*.json")]
    med = lambda key, sub=None: st.median(r[key][sub] if sub else r[key] for r in rows)
    print(f"record {mode:3}: {len(rows)} agent runs: overruns median {med('overruns')} (max {max(r['overruns'] for r in rows)}), "
          f"wake-up lateness p50 {med('wakeup_lateness_us', 'p50'):.1f} us, p99 {med('wakeup_lateness_us', 'p99'):.1f} us, "
          f"CPU {med('cpu_run_s'):.3f} s per agent")
PY
echo "record_cost: every record replayed bit for bit; runs in $out"
