#!/usr/bin/env python3
"""The two halves of scripts/soak.sh that are easier in Python than in bash.

  soak_figures.py schedule --seed N --soak-us US [--no-partitions]  the churn plan, one event a line
  soak_figures.py figures DIR                                       DIR/soak.json and the figures table

The plan is drawn up front from the seed, with Python's own generator (stable across versions,
unlike bash's $RANDOM), so a seed names the same churn on any machine. `figures` reads what
soak.sh recorded in DIR (params.json, processes.tsv, samples.tsv, events.tsv) and what the
processes wrote (CSV, JSON, logs); its exit status is soak.sh's: 1 when a row was lost, a process
crashed or a resource grew beyond its bound.
"""

import argparse
import json
import random
import re
import sys
from pathlib import Path

# Churn: kinds and weights, and their ranges [s]. The gap is the quiet time after an event ended.
GAP = (5.0, 25.0)
KINDS = {
    # SIGKILL, down for `hold`, restarted into a fresh folder, joining the run under way. arm1 is
    # never killed: one agent lives the whole soak, so its figures span the hour.
    "kill": (0.45, ["arm2", "arm3"], (0.3, 1.5)),
    # The host's link cut for `hold` (longer than the 1 s participant lease: both sides unmatch).
    "partition": (0.40, ["arm1", "arm2", "arm3", "coordinator"], (1.0, 8.0)),
    # SIGKILL, down for `hold`, then `robosync-coordinator --resume`, which takes the run over.
    "coordinator": (0.15, ["coordinator"], (0.5, 5.0)),
}
# No event may still be under way this close to the end of the soak: a restarted agent must join
# and log before the run ends.
QUIET_END_S = 15.0

# Bounds, per process incarnation, over its samples after the warm-up.
FD_BAND = 2       # max - min file descriptors
THREAD_BAND = 2   # max - min threads
RSS_EXCESS = 0.10  # fitted RSS growth beyond the designed growth, as a fraction of the first sample
MIN_WINDOW_S = 60.0  # shorter windows are reported, not judged (a slope over seconds is noise)
# What an agent keeps by design for every control step, for its JSON's percentiles
# (processes/agent_main.cpp): its wake-up lateness and, per peer in the coupling, the sample's age,
# each a double in a vector reserved for the whole run and touched as the run goes.
AGENT_BYTES_PER_STEP_PER_SERIES = 8
# A control loop that did not run for this long is a stall (reported, not judged: on a loaded
# machine the scheduler alone makes some).
STALL_S = 0.5


def schedule(a):
    rng = random.Random(a.seed)
    kinds = {k: v for k, v in KINDS.items() if not (a.no_partitions and k == "partition")}
    names, weights = list(kinds), [v[0] for v in kinds.values()]
    t = 20.0 + rng.uniform(*GAP)  # the swarm settles first
    while True:
        kind = rng.choices(names, weights)[0]
        _, victims, hold_range = kinds[kind]
        victim = rng.choice(victims)
        hold = rng.uniform(*hold_range)
        if t + hold > a.soak_us / 1e6 - QUIET_END_S:
            break
        print(f"{round(t * 1e6)} {kind} {victim} {round(hold * 1e6)}")  # us: bash has integers only
        t += hold + rng.uniform(*GAP)


def read_tsv(path):
    rows = []
    with open(path) as f:
        header = f.readline().split()
        for line in f:
            cells = line.split("\t") if "\t" in line else line.split()
            rows.append(dict(zip(header, [c.strip() for c in cells])))
    return rows


def fit_per_hour(ts, ys):
    """Least-squares slope of ys over ts [s], per hour; 0 with fewer than two instants."""
    n = len(ts)
    if n < 2:
        return 0.0
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    if sxx == 0:
        return 0.0
    return sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / sxx * 3600.0


def seq_check(csv, killed, log_every, first_step, last_step, period):
    """Rows, rows lost, what is wrong with the CSV's seq column, and the loop's stalls (rows further
    apart in t than their steps are: the loop did not run). A killed writer's last line may be cut
    (its writer thread was in the middle of a chunk): it is left out, as in soak_test.cpp."""
    r = {"rows": 0, "lost": 0, "problems": [], "first_seq": None, "last_seq": None, "stalls": []}
    if not csv.exists():
        if not killed:
            r["problems"].append(f"{csv}: missing")
        return r
    with open(csv) as f:
        header = f.readline().rstrip("\n")
        lines = f.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if killed and lines:
        lines.pop()
    if not header.endswith(",seq"):
        r["problems"].append(f"{csv}: no seq column")
        return r
    cols = header.count(",") + 1
    seq, ts = [], []
    for i, line in enumerate(lines):
        if line.count(",") + 1 != cols:
            r["problems"].append(f"{csv}:{i + 2}: {line.count(',') + 1} cells, not {cols}")
            continue
        seq.append(int(line.rsplit(",", 1)[1]))
        ts.append(float(line.split(",", 1)[0]))
    lost = 0
    for i in range(1, len(seq)):
        d = seq[i] - seq[i - 1]
        stall = ts[i] - ts[i - 1] - d * period
        if stall >= STALL_S:
            r["stalls"].append((ts[i - 1], ts[i], stall))
        # Rows every log_every steps from the first, and always the last step's row.
        final = not killed and i == len(seq) - 1 and seq[i] == last_step
        if d == log_every or (final and 0 < d <= log_every):
            continue
        if d > log_every:
            lost += d // log_every - 1 if d % log_every == 0 else d // log_every
        r["problems"].append(f"{csv}: seq {seq[i - 1]} -> {seq[i]}")
    if not killed and seq:
        if first_step is not None and seq[0] != first_step:
            r["problems"].append(f"{csv}: first row seq {seq[0]}, first_step {first_step}")
            lost += max(0, (seq[0] - first_step) // log_every)
        if seq[-1] != last_step:
            r["problems"].append(f"{csv}: last row seq {seq[-1]}, the run's last step {last_step}")
            lost += max(0, (last_step - seq[-1] + log_every - 1) // log_every)
    r.update(rows=len(seq), lost=lost, first_seq=seq[0] if seq else None, last_seq=seq[-1] if seq else None)
    return r


# What a process's log says when it gives up, for the failure's kind.
EXIT_REASONS = {
    "no run in progress": "--resume found no agent reporting a run in progress",
    "no start command from the coordinator": "no start command within its --wait-timeout",
    "agents not ready after": "the agents were not ready in time",
}
SAFE_STOP_LINE = re.compile(r"safe stop at t = ([-0-9.]+) s: (\w+)")


def figures(a):
    out = Path(a.dir)
    p = json.loads((out / "params.json").read_text())
    period, log_every = p["control_period"], p["log_every"]
    last_step = round(p["duration"] / period)
    warmup = p["warmup_s"]
    procs = read_tsv(out / "processes.tsv")
    samples = read_tsv(out / "samples.tsv")
    events = read_tsv(out / "events.tsv") if (out / "events.tsv").exists() else []
    failures = []  # (kind, what)

    def fail(kind, what):
        failures.append((kind, what))

    by_proc = {}
    for s in samples:
        by_proc.setdefault((s["role"], int(s["inc"])), []).append(s)

    incarnations = []
    for pr in procs:
        role, inc = pr["role"], int(pr["inc"])
        start, end = float(pr["start_s"]), float(pr["end_s"])
        status, how = int(pr["status"]), pr["how"]
        entry = {"role": role, "incarnation": inc, "pid": int(pr["pid"]), "dir": pr["dir"], "start_s": start,
                 "end_s": end, "exit": how if how != "exited" else status}
        log = Path(pr["dir"]) / ("coordinator.log" if role == "coordinator" else f"{role}.log")
        log_text = log.read_text(errors="replace") if log.exists() else ""
        if how == "exited" and status != 0:
            why = next((m for m in EXIT_REASONS if m in log_text), None)
            fail(f"{'coordinator' if role == 'coordinator' else 'agent'} exited with status {status}"
                 + (f" (signal {status - 128})" if status > 128 else "") + (f": {EXIT_REASONS[why]}" if why else ""),
                 f"{role} #{inc} (pid {pr['pid']}, {pr['dir']})")
        elif how == "killed" and status != 137:
            fail("SIGKILLed by the soak but ended otherwise", f"{role} #{inc} (pid {pr['pid']}): status {status}")
        elif how not in ("exited", "killed"):
            fail(f"{how} (still running 90 s after the run's end)", f"{role} #{inc} (pid {pr['pid']})")
        # Resources after the warm-up.
        # A process caught exiting (no RSS or no threads left) is not a sample of it running.
        ss = [x for x in by_proc.get((role, inc), [])
              if float(x["t"]) >= start + warmup and int(x["rss_kib"]) > 0 and int(x["threads"]) > 0]
        res = None
        if ss:
            ts = [float(x["t"]) for x in ss]
            res = {"window_s": ts[-1] - ts[0], "samples": len(ss)}
            for key in ("rss_kib", "fds", "threads"):
                ys = [int(x[key]) for x in ss]
                res[key] = {"start": ys[0], "end": ys[-1], "min": min(ys), "max": max(ys),
                            "slope_per_h": fit_per_hour(ts, ys)}
            designed = 0.0
            if role != "coordinator":
                series = 1 + p["peers_per_robot"]
                designed = AGENT_BYTES_PER_STEP_PER_SERIES * series / period * 3600.0 / 1024.0
            res["rss_kib"]["designed_slope_per_h"] = designed
            judged = res["window_s"] >= MIN_WINDOW_S
            res["judged"] = judged
            excess = (res["rss_kib"]["slope_per_h"] - designed) * res["window_s"] / 3600.0
            res["rss_kib"]["excess_kib"] = excess
            if judged:
                who = f"{role} #{inc}"
                if excess > RSS_EXCESS * res["rss_kib"]["start"]:
                    fail("RSS beyond its bound", f"{who}: RSS grew {excess:.0f} KiB beyond its designed growth in "
                         f"{res['window_s']:.0f} s (bound {RSS_EXCESS:.0%} of {res['rss_kib']['start']} KiB)")
                if res["fds"]["max"] - res["fds"]["min"] > FD_BAND:
                    fail("file descriptors beyond their band", f"{who}: {res['fds']['min']}..{res['fds']['max']} (band {FD_BAND})")
                if res["threads"]["max"] - res["threads"]["min"] > THREAD_BAND:
                    fail("threads beyond their band", f"{who}: {res['threads']['min']}..{res['threads']['max']} (band {THREAD_BAND})")
        entry["resources"] = res

        if role != "coordinator":
            d = Path(pr["dir"])
            j = None
            jf = d / f"{role}.json"
            if jf.exists():
                try:
                    j = json.loads(jf.read_text())
                except json.JSONDecodeError:
                    fail("a JSON that is not JSON", str(jf))
            killed = how == "killed"
            started_run = "joining run" in log_text or d.joinpath(f"{role}.csv").exists()
            if not killed and j is None:
                fail("an agent that ended without its JSON", f"{role} #{inc}: no {jf}")
            first_step = j["first_step"] if j else None
            c = seq_check(d / f"{role}.csv", killed, log_every, first_step, last_step, period)
            for m in c["problems"]:
                fail("rows lost or a CSV unreadable" if started_run else "an agent that never started its run", m)
            if killed and c["rows"] == 0 and end - start > 10.0:
                fail("SIGKILLed with no row on disk" + ("" if started_run else ": it had no start command yet"),
                     f"{role} #{inc}, after {end - start:.0f} s")
            entry["rows"] = {k: c[k] for k in ("rows", "lost", "first_seq", "last_seq")}
            # Event instants are the soak's, from the coordinator's "starts in" (the run's t = 0 is
            # start_delay later): 1 s of slack either side.
            entry["stalls"] = [{"t": t, "until": u, "s": st, "own_partition": any(
                ev["kind"] == "partition" and ev["victim"] == role and
                float(ev["t"]) - 1.0 <= t <= float(ev["t"]) + float(ev["hold_s"]) + 1.0 for ev in events)}
                for t, u, st in c["stalls"]]
            if j:
                entry["first_step"] = j["first_step"]
                entry["completed"] = j["completed"]
                if not j["completed"]:
                    fail("an agent that did not complete its run", f"{role} #{inc}")
                log_lost = j.get("log", {}).get("rows_lost", 0)
                entry["rows"]["writer_rows_lost"] = log_lost
                if log_lost:
                    fail("rows lost by the log writer", f"{role} #{inc}: {log_lost} rows ({j['log'].get('error')})")
                entry["safe_stop"] = j["safe_stop"]
                for key in ("peers_restarted", "coordinator_lost", "overruns", "late_wakeups", "desired_fallbacks"):
                    if key in j:
                        entry[key] = j[key]
                entry["wakeup_lateness_us"] = j.get("wakeup_lateness_us")
                entry["dropped"] = j.get("dropped")
            else:
                # A killed agent wrote no JSON: its safe stop, if any, is in its log.
                m = SAFE_STOP_LINE.search(log_text)
                entry["safe_stop"] = ({"tripped": True, "t": float(m.group(1)), "reason": m.group(2), "from": "log"}
                                      if m else {"tripped": False})
        incarnations.append(entry)

    # Per role: the longest-lived incarnation's figures, and the worst band over all judged ones.
    roles = {}
    for e in incarnations:
        r = roles.setdefault(e["role"], {"incarnations": 0, "longest": None})
        r["incarnations"] += 1
        if e["resources"] and (r["longest"] is None or e["resources"]["window_s"] > r["longest"]["resources"]["window_s"]):
            r["longest"] = e
    table = []
    for role in sorted(roles, key=lambda x: (x == "coordinator", x)):
        r = roles[role]
        judged = [e["resources"] for e in incarnations if e["role"] == role and e["resources"] and e["resources"]["judged"]]
        row = {"role": role, "incarnations": r["incarnations"]}
        if r["longest"]:
            res = r["longest"]["resources"]
            row["longest"] = {"incarnation": r["longest"]["incarnation"], "window_s": res["window_s"],
                              **{k: res[k] for k in ("rss_kib", "fds", "threads")}}
        row["judged_incarnations"] = len(judged)
        if judged:
            row["worst"] = {"fds_band": max(x["fds"]["max"] - x["fds"]["min"] for x in judged),
                            "threads_band": max(x["threads"]["max"] - x["threads"]["min"] for x in judged),
                            "rss_excess_kib": max(x["rss_kib"]["excess_kib"] for x in judged)}
        table.append(row)

    stops = []
    for e in incarnations:
        st = e.get("safe_stop", {})
        if not st.get("tripped"):
            continue
        # The stall the stop came right after, if any (the loop resumed at most 1 s before it).
        before = [x for x in e.get("stalls", []) if x["until"] - 0.05 <= st["t"] <= x["until"] + 1.0]
        stops.append({"robot": e["role"], "incarnation": e["incarnation"], **st,
                      "after_stall_s": max((x["s"] for x in before), default=None),
                      "after_own_partition": any(x["own_partition"] for x in before)})
    causes = {}
    for s in stops:
        causes[s["reason"]] = causes.get(s["reason"], 0) + 1
    counts = {}
    for ev in events:
        key = ev["kind"] + (f" {ev['victim']}" if ev["kind"] != "coordinator" else "")
        counts[key] = counts.get(key, 0) + 1
    kinds = {}
    for ev in events:
        kinds[ev["kind"]] = kinds.get(ev["kind"], 0) + 1
    stalls = [dict(robot=e["role"], incarnation=e["incarnation"], **x) for e in incarnations for x in e.get("stalls", [])]
    own = [x for x in stalls if x["own_partition"]]
    stall_summary = {"threshold_s": STALL_S, "count": len(stalls), "longest_s": max((x["s"] for x in stalls), default=0.0),
                     "in_own_partition": len(own), "longest_in_own_partition_s": max((x["s"] for x in own), default=0.0),
                     "longest_elsewhere_s": max((x["s"] for x in stalls if not x["own_partition"]), default=0.0),
                     "partitions": sum(1 for ev in events if ev["kind"] == "partition"),
                     "partitions_with_a_stall": sum(1 for ev in events if ev["kind"] == "partition" and any(
                         x["own_partition"] and x["robot"] == ev["victim"] and
                         float(ev["t"]) - 1.0 <= x["t"] <= float(ev["t"]) + float(ev["hold_s"]) + 1.0 for x in own)),
                     "agent_partitions": sum(1 for ev in events if ev["kind"] == "partition" and ev["victim"] != "coordinator")}
    rows_total = sum(e["rows"]["rows"] for e in incarnations if "rows" in e)
    rows_lost = sum(e["rows"]["lost"] + e["rows"].get("writer_rows_lost", 0) for e in incarnations if "rows" in e)
    arm1 = next((e for e in incarnations if e["role"] == "arm1" and e["incarnation"] == 0), {})
    by_kind = {}
    for kind, what in failures:
        by_kind.setdefault(kind, []).append(what)
    result = {"params": p, "ok": not failures, "failures": {k: v for k, v in sorted(by_kind.items())}, "rows": {"total": rows_total, "lost": rows_lost},
              "events": kinds, "events_by_victim": counts, "safe_stops": stops, "safe_stop_causes": causes, "stalls": stall_summary,
              "roles": table, "incarnations": incarnations,
              "arm1": {k: arm1.get(k) for k in ("peers_restarted", "coordinator_lost", "overruns", "late_wakeups",
                                                 "wakeup_lateness_us", "dropped")},
              "bounds": {"fd_band": FD_BAND, "thread_band": THREAD_BAND, "rss_excess_fraction": RSS_EXCESS,
                         "min_window_s": MIN_WINDOW_S,
                         "agent_designed_bytes_per_step": AGENT_BYTES_PER_STEP_PER_SERIES * (1 + p["peers_per_robot"])}}
    (out / "soak.json").write_text(json.dumps(result, indent=2) + "\n")

    print(f"soak: seed {p['seed']}, {p['hours']} h, {p['control_period'] and round(1 / p['control_period'])} Hz, "
          f"log_every {log_every}, domain {p['domain']}, partitions {'on' if p['partitions'] else 'off'}")
    print("soak: events: " + (", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "none"))
    print(f"soak: rows {rows_total}, rows lost {rows_lost} (seq gaps in {sum(1 for e in incarnations if 'rows' in e)} CSVs)")
    print(f"soak: safe stops {len(stops)}" + (": " + ", ".join(f"{k} {v}" for k, v in sorted(causes.items())) if stops else ""))
    for s in stops:
        after = (f", right after a {s['after_stall_s']:.2f} s stall" + (" (its host cut off)" if s["after_own_partition"] else "")
                 if s["after_stall_s"] else "")
        print(f"soak:   {s['robot']} #{s['incarnation']} at t = {s['t']:.3f} s: {s['reason']}{after}")
    ss_ = stall_summary
    print(f"soak: control-loop stalls >= {STALL_S} s: {ss_['count']} (longest {ss_['longest_s']:.2f} s); "
          f"{ss_['in_own_partition']} while the agent's own host was cut off (longest {ss_['longest_in_own_partition_s']:.2f} s, "
          f"in {ss_['partitions_with_a_stall']} of {ss_['agent_partitions']} agent partitions), longest elsewhere "
          f"{ss_['longest_elsewhere_s']:.2f} s")
    dup = sum((e.get("dropped") or {}).get("duplicate_id", 0) for e in incarnations)
    a1 = result["arm1"]
    if a1.get("peers_restarted") is not None:
        lat = a1.get("wakeup_lateness_us") or {}
        print(f"soak: arm1 saw {a1['peers_restarted']} peer restarts ({kinds.get('kill', 0)} kills), lost the coordinator "
              f"{a1['coordinator_lost']} times, {a1['overruns']} overruns, wake-up lateness p99 {lat.get('p99', 0):.0f} us, "
              f"max {lat.get('max', 0) / 1e6:.2f} s; duplicate_id drops (every agent that finished) {dup}")
    print("soak: resources after a %.0f s warm-up (the longest-lived process of each role; slope: least squares, per hour)"
          % warmup)
    print(f"  {'role':<12}{'procs':>6}  {'window':>8}  {'RSS KiB start -> end':>22} {'slope/h':>9}  "
          f"{'fds':>9} {'slope/h':>8}  {'threads':>9} {'slope/h':>8}")
    for row in table:
        lg = row.get("longest")
        if not lg:
            print(f"  {row['role']:<12}{row['incarnations']:>6}  (no samples after the warm-up)")
            continue
        r, f, t = lg["rss_kib"], lg["fds"], lg["threads"]
        print(f"  {row['role']:<12}{row['incarnations']:>6}  {lg['window_s']:>7.0f}s  {r['start']:>10} -> {r['end']:<9} "
              f"{r['slope_per_h']:>+9.0f}  {f['start']:>3} -> {f['end']:<3} {f['slope_per_h']:>+8.2f}  "
              f"{t['start']:>3} -> {t['end']:<3} {t['slope_per_h']:>+8.2f}")
    print(f"  bounds per process (windows >= {MIN_WINDOW_S:.0f} s): fds and threads within a band of {FD_BAND}; RSS "
          f"growth beyond the designed {AGENT_BYTES_PER_STEP_PER_SERIES * (1 + p['peers_per_robot'])} B per step of "
          f"an agent (0 for the coordinator) at most {RSS_EXCESS:.0%} of its first sample")
    for row in table:
        if "worst" in row:
            w = row["worst"]
            print(f"  {row['role']:<12} worst of {row['judged_incarnations']} judged: fds band {w['fds_band']}, threads band "
                  f"{w['threads_band']}, RSS beyond design {w['rss_excess_kib']:+.0f} KiB")
    if failures:
        print(f"soak: FAILED ({len(failures)}; every one in soak.json):")
        for kind, whats in sorted(by_kind.items(), key=lambda kv: -len(kv[1])):
            print(f"  {len(whats):>4} x {kind}: " + "; ".join(whats[:3]) + ("; ..." if len(whats) > 3 else ""))
        return 1
    print("soak: passed: no row lost, no crash, resources within their bounds")
    return 0


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("schedule")
    s.add_argument("--seed", type=int, required=True)
    s.add_argument("--soak-us", type=int, required=True)
    s.add_argument("--no-partitions", action="store_true")
    f = sub.add_parser("figures")
    f.add_argument("dir")
    a = ap.parse_args()
    if a.cmd == "schedule":
        schedule(a)
        return 0
    return figures(a)


if __name__ == "__main__":
    sys.exit(main())
