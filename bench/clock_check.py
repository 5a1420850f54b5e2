#!/usr/bin/env python3
"""How well the coordinator's clock check measures the hosts' clocks (docs/hosts.md, "Clock check").

Runs the three-arm swarm (config/three-arms-pdplus.yaml at a 2 ms period) as separate processes on
this machine, each agent's swarm clock shifted by a known offset with the hidden test option
`--inject-clock-offset` (ROBOSYNC_TESTING=1): the truth the estimate is compared with. arm3 runs
on Cyclone DDS, the rest on Fast DDS, so both vendors answer probes. From coordinator.json (every
exchange: time, offset, round trip, the agent's answer time t3 - t2) it reports, over all rounds:

  - the error of single exchanges (offset - injected) and of the filtered estimate, p50 / p99
  - the round trip, p50 / p99
  - the time from an agent's first answer to a trusted estimate
  - the agent's hold time t3 - t2 (stamped in its listener: the exchange leaves it out anyway)
  - the clock check's cost in an agent: every round runs twice, with clock.probe_period 0.5 s (the
    default) and 0.005 s (100x the probes), interleaved; the agents' CPU time over the run
    (cpu_run_s in their JSON) differs by the cost of the extra probes

  bench/clock_check.py --bin build/ci/bin --rounds 3 --out results/clock-check
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


def pct(values, q):
    v = sorted(values)
    if not v:
        return float("nan")
    return v[min(len(v) - 1, int(round(q / 100.0 * (len(v) - 1))))]


def swarm_file(source, out_dir, name, domain, duration, probe_period):
    text = open(source).read()
    text = text.replace("control_period: 0.001", "control_period: 0.002")
    text = text.replace("name: three-arms-pdplus", "name: " + name)
    text = text.replace("duration: 10.0", "duration: %g" % duration)
    text = text.replace("  - id: arm3\n", "  - id: arm3\n    middleware: cyclonedds\n")
    text += "\ndds: {domain: %d, lease: 0.2}\nruntime: {ready_timeout: 30, start_delay: 0.3}\nclock: {tolerance: 0.1, probe_period: %g}\n" % (domain, probe_period)
    path = os.path.join(out_dir, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/ci/bin", help="folder of robosync-agent and robosync-coordinator")
    ap.add_argument("--source", default="config/three-arms-pdplus.yaml")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=10.0, help="run length [s]: probes at 2 Hz during it")
    ap.add_argument("--domain", type=int, default=151)
    ap.add_argument("--out", default="results/clock-check")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    injected = {"arm1": 0.0123, "arm2": -0.0047, "arm3": 0.0311}  # s, against the coordinator's clock
    env = dict(os.environ, ROBOSYNC_TESTING="1")
    raw_err, est_err, rtt, hold, trusted = [], [], [], [], []
    cpu = {0.5: [], 0.005: []}      # per agent and run: CPU s per run s
    probes = {0.5: [], 0.005: []}   # probes sent per run s
    for k in range(a.rounds):
      for period in (0.5, 0.005):
        run = os.path.join(a.out, "round%d-%g" % (k, period))
        os.makedirs(run, exist_ok=True)
        f = swarm_file(a.source, run, "clock-check-%d-%d" % (os.getpid(), k), a.domain, a.duration, period)
        procs = []
        for robot, off in injected.items():
            log = open(os.path.join(run, robot + ".log"), "w")
            procs.append(subprocess.Popen([os.path.join(a.bin, "robosync-agent"), "--swarm", f, "--robot", robot, "--out", run,
                                           "--inject-clock-offset", repr(off)], stdout=log, stderr=log, env=env))
        clog = open(os.path.join(run, "coordinator.log"), "w")
        coordinator = subprocess.Popen([os.path.join(a.bin, "robosync-coordinator"), "--swarm", f, "--out", run],
                                       stdout=clog, stderr=clog, env=env)
        codes = [p.wait(timeout=a.duration + 120) for p in procs] + [coordinator.wait(timeout=60)]
        if any(codes):
            sys.exit("round %d failed (exit codes %s): see %s" % (k, codes, run))
        c = json.load(open(os.path.join(run, "coordinator.json")))
        probes[period].append(c["clock"]["probes_sent"] / a.duration)
        for robot, off in injected.items():
            cpu[period].append(json.load(open(os.path.join(run, robot + ".json")))["cpu_run_s"] / a.duration)
            if period != 0.5:
                continue  # the accuracy figures at the default pace
            clock = c["agents"][robot]["clock"]
            est_err.append(clock["offset_us"] - off * 1e6)
            trusted.append(clock["time_to_trusted_s"])
            for _t, offset_us, rtt_us, hold_us in clock["exchanges"]:
                raw_err.append(offset_us - off * 1e6)
                rtt.append(rtt_us)
                hold.append(hold_us)
        if period == 0.5:
            print("round %d: %d exchanges; estimate errors %s us" % (
                k, sum(len(c["agents"][r]["clock"]["exchanges"]) for r in injected),
                ", ".join("%s %+.1f" % (r, c["agents"][r]["clock"]["offset_us"] - o * 1e6) for r, o in injected.items())),
                flush=True)
    extra_probes = statistics.median(probes[0.005]) - statistics.median(probes[0.5])
    extra_cpu = statistics.median(cpu[0.005]) - statistics.median(cpu[0.5])
    absraw = [abs(e) for e in raw_err]
    absest = [abs(e) for e in est_err]
    result = {
        "rounds": a.rounds, "exchanges": len(raw_err), "injected_s": injected,
        "exchange_error_us": {"p50": pct(absraw, 50), "p99": pct(absraw, 99), "max": max(absraw)},
        "estimate_error_us": {"p50": pct(absest, 50), "max": max(absest)},
        "rtt_us": {"p50": pct(rtt, 50), "p99": pct(rtt, 99)},
        "time_to_trusted_s": {"p50": statistics.median(trusted), "max": max(trusted)},
        "agent_hold_us": {"p50": pct(hold, 50), "p99": pct(hold, 99)},
        "agent_cpu_share": {"probe_period_0.5": statistics.median(cpu[0.5]), "probe_period_0.005": statistics.median(cpu[0.005])},
        "probes_per_s": {"probe_period_0.5": statistics.median(probes[0.5]), "probe_period_0.005": statistics.median(probes[0.005])},
        "agent_cpu_per_probe_us": extra_cpu / extra_probes * 1e6 if extra_probes > 0 else None,
    }
    json.dump(result, open(os.path.join(a.out, "clock_check.json"), "w"), indent=2)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
