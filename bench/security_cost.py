#!/usr/bin/env python3
"""What DDS Security costs: the same swarm launched unsecured and secured, alternately.

Writes a three-arm swarm (config/three-arms-pdplus.yaml at the given period and duration) in
three variants: unsecured, secured with `robosync security init --protection data` and with
`--protection all`, and runs `robosync launch` on each in turn, `--rounds` times (interleaved, so
a drift of the machine's load hits every variant alike). From every agent's JSON it takes
peer_age_us.p50 / p99 (age of the peer samples the controller used: transport latency plus up to
one period of sampling) and cpu_run_s (the agent's CPU time over the run), and prints, per
variant, the median over rounds of the mean over agents.

  bench/security_cost.py --robosync build/ci/bin/robosync --middleware fastdds --out results/security
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


def swarm(source, name, domain, period, duration, middleware, secured):
    text = open(source).read()
    text = text.replace("name: three-arms-pdplus", "name: " + name)
    text = text.replace("control_period: 0.001", "control_period: %g" % period)
    text = text.replace("duration: 10.0", "duration: %g" % duration)
    dds = "{domain: %d, middleware: %s%s}" % (domain, middleware, ", security: {dir: %s}" % secured if secured else "")
    return text + "\ndds: " + dds + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robosync", required=True)
    p.add_argument("--source", default=os.path.join(os.path.dirname(__file__), "..", "config", "three-arms-pdplus.yaml"))
    p.add_argument("--out", required=True)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--period", type=float, default=0.002)
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--domain", type=int, default=179)
    p.add_argument("--middleware", default="fastdds", choices=["fastdds", "cyclonedds"])
    a = p.parse_args()
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    variants = {"unsecured": None, "secured-data": "creds-data", "secured-all": "creds-all"}
    files = {}
    for v, creds in variants.items():
        f = os.path.join(out, v + ".yaml")
        with open(f, "w") as fh:
            fh.write(swarm(a.source, "seccost-%d" % os.getpid(), a.domain, a.period, a.duration, a.middleware, creds))
        files[v] = f
        if creds:
            protection = creds.split("-")[1]
            subprocess.run([a.robosync, "security", "init", f, "--out", os.path.join(out, creds), "--protection", protection],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rows = {v: [] for v in variants}
    for r in range(a.rounds):
        for v in variants:
            run = os.path.join(out, "%s-%d" % (v, r))
            os.makedirs(run, exist_ok=True)
            with open(os.path.join(run, "launch.log"), "w") as log:
                rc = subprocess.run([a.robosync, "launch", files[v], "--out", run, "--no-plots"], stdout=log,
                                    stderr=subprocess.STDOUT).returncode
            if rc != 0:
                print("%s round %d: launch failed (%d), see %s" % (v, r, rc, run), file=sys.stderr)
                continue
            agents = [json.load(open(os.path.join(run, f))) for f in sorted(os.listdir(run))
                      if f.startswith("arm") and f.endswith(".json")]
            rows[v].append({
                "p50": statistics.mean(j["peer_age_us"]["p50"] for j in agents),
                "p99": statistics.mean(j["peer_age_us"]["p99"] for j in agents),
                "cpu": statistics.mean(j["cpu_run_s"] for j in agents),
                "wall": statistics.mean(j["run_wall_s"] for j in agents),
            })
    print("%s, 3 agents at %g Hz for %g s, %d rounds (median over rounds of the mean over agents)" % (
        a.middleware, 1.0 / a.period, a.duration, a.rounds))
    print("| variant | peer age p50 [us] | peer age p99 [us] | agent CPU over the run [s] | CPU share of one core |")
    print("|---|---|---|---|---|")
    summary = {}
    for v, rs in rows.items():
        if not rs:
            print("| %s | failed | | | |" % v)
            continue
        m = {k: statistics.median(x[k] for x in rs) for k in rs[0]}
        summary[v] = m
        print("| %s | %.0f | %.0f | %.2f | %.1f %% |" % (v, m["p50"], m["p99"], m["cpu"], 100.0 * m["cpu"] / m["wall"]))
    with open(os.path.join(out, "security_cost.json"), "w") as fh:
        json.dump({"args": vars(a), "rounds": rows, "median": summary}, fh, indent=2)


if __name__ == "__main__":
    main()
