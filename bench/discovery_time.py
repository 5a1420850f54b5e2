#!/usr/bin/env python3
"""Discovery time of real swarms: launch to every agent hearing all its peers.

For each swarm size N and discovery mode it writes a swarm file (N two-link arms, all-to-all
coupling), runs `robosync launch` on it and reads `summary.json` -> `discovery`: when the
coordinator saw each agent up and ready, timed from launch's start (one steady clock for all
processes on the host). The agents report readiness every 20 ms and the coordinator polls every
20 ms, so figures resolve to about 40 ms.

Modes: multicast (Fast DDS's SPDP), server (a Fast DDS Discovery Server started by launch),
peers (unicast peer list, Fast DDS), cyclone (Cyclone DDS, unicast on loopback), cyclone-peers.

  bench/discovery_time.py --robosync build/default/bin/robosync --out results/discovery
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

MODES = {
    "multicast": ("fastdds", None),
    "server": ("fastdds", "{mode: server, servers: [{port: %(port)d}]}"),
    "peers": ("fastdds", "{mode: peers, peers: [127.0.0.1]}"),
    "cyclone": ("cyclonedds", None),
    "cyclone-peers": ("cyclonedds", "{mode: peers, peers: [127.0.0.1]}"),
}


def swarm_yaml(name, n, domain, middleware, discovery, period):
    robots = "\n".join("  - {id: arm%d, initial: {q: [%.3f, %.3f]}}" % (i + 1, 0.1 * i, -0.05 * i) for i in range(n))
    dds = "{domain: %d, lease: 0.5, middleware: %s%s}" % (
        domain, middleware, "" if discovery is None else ", discovery: " + discovery)
    return f"""name: {name}
control_period: {period}
duration: 1.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {{length: 0.5, mass: 2.0, friction: 0.1}}
      - {{length: 0.4, mass: 1.5, friction: 0.05}}
  controller: {{type: pdplus, kp: 25, kd: 5}}   # stable at the 100 Hz default period
robots:
{robots}
coupling: {{topology: all-to-all, gain: 1.0}}
trajectory: {{type: sinusoid, amplitude: [0.3, 0.2], frequency: 0.25}}
dds: {dds}
runtime: {{ready_timeout: 60, start_delay: 0.3}}
"""


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robosync", default="build/default/bin/robosync", help="the robosync executable")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--n", default="2,4,8,16", help="swarm sizes, comma separated")
    p.add_argument("--modes", default=",".join(MODES), help="modes, comma separated: " + ", ".join(MODES))
    p.add_argument("--repeat", type=int, default=3, help="runs per point")
    p.add_argument("--period", type=float, default=0.01, help="control period of the runs [s] (discovery, not load)")
    p.add_argument("--domain", type=int, default=150 + os.getpid() % 40, help="DDS domain of the runs")
    a = p.parse_args()
    sizes = [int(x) for x in a.n.split(",")]
    modes = a.modes.split(",")
    for m in modes:
        if m not in MODES:
            p.error(f"unknown mode {m!r} (one of {', '.join(MODES)})")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    total = len(sizes) * len(modes) * a.repeat
    done = 0
    for n in sizes:
        for mode in modes:
            for r in range(a.repeat):
                done += 1
                middleware, discovery = MODES[mode]
                if discovery is not None:
                    discovery = discovery % {"port": 7000 + os.getpid() % 400}
                name = f"disc-{os.getpid()}-{n}-{mode}-{r}"
                run_dir = os.path.join(a.out, f"n{n}-{mode}-{r}")
                os.makedirs(run_dir, exist_ok=True)
                swarm = os.path.join(run_dir, "swarm.yaml")
                with open(swarm, "w") as f:
                    f.write(swarm_yaml(name, n, a.domain, middleware, discovery, a.period))
                t0 = time.monotonic()
                proc = subprocess.run([a.robosync, "launch", swarm, "--out", run_dir, "--no-plots"],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                wall = time.monotonic() - t0
                row = {"n": n, "mode": mode, "run": r, "ok": proc.returncode == 0, "wall_s": round(wall, 3),
                       "load1": round(os.getloadavg()[0], 2)}
                if proc.returncode == 0:
                    with open(os.path.join(run_dir, "summary.json")) as f:
                        d = json.load(f)["discovery"]
                    ready = [v["ready_s"] for v in d["agents"].values()]
                    seen = [v["first_seen_s"] for v in d["agents"].values()]
                    row.update(all_ready_s=d["all_ready_s"], coordinator_up_s=d["coordinator_up_s"],
                               first_agent_seen_s=min(seen), last_agent_seen_s=max(seen),
                               first_agent_ready_s=min(ready))
                else:
                    with open(os.path.join(run_dir, "launch.log"), "w") as f:
                        f.write(proc.stdout)
                rows.append(row)
                print(f"[{done}/{total}] N={n:2d} {mode:13s} run {r}: "
                      + (f"all ready {row['all_ready_s']:.3f} s" if row["ok"] else "FAILED (see launch.log)")
                      + f" (load average {row['load1']})",
                      file=sys.stderr, flush=True)
    keys = ["n", "mode", "run", "ok", "wall_s", "load1", "all_ready_s", "coordinator_up_s", "first_agent_seen_s",
            "last_agent_seen_s", "first_agent_ready_s"]
    with open(os.path.join(a.out, "discovery.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    summary = {}
    print(f"{'N':>3} {'mode':13s} {'runs ok':>7} {'all ready median [s]':>21} {'min':>7} {'max':>7}")
    for n in sizes:
        for mode in modes:
            vals = [x["all_ready_s"] for x in rows if x["n"] == n and x["mode"] == mode and x["ok"]]
            runs = [x for x in rows if x["n"] == n and x["mode"] == mode]
            entry = {"runs": len(runs), "ok": len(vals)}
            if vals:
                entry.update(median_s=statistics.median(vals), min_s=min(vals), max_s=max(vals))
                print(f"{n:3d} {mode:13s} {len(vals):3d}/{len(runs):<3d} {entry['median_s']:21.3f} "
                      f"{entry['min_s']:7.3f} {entry['max_s']:7.3f}")
            else:
                print(f"{n:3d} {mode:13s} {0:3d}/{len(runs):<3d} {'-':>21}")
            summary.setdefault(str(n), {})[mode] = entry
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump({"what": "launch to all agents ready (s)", "period_s": a.period, "by_n": summary}, f, indent=2)
    return 0 if all(x["ok"] for x in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
