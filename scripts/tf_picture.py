#!/usr/bin/env python3
"""Draws a swarm's arms from the transforms its agents published on /tf and /tf_static.

What RViz's TF display would show, without RViz: the frames are composed from the received
messages alone (parent -> child transforms, quaternions), nothing of robosync's model is used.
Input: the CSV files `Ros2Mirror.APlainCycloneReaderSeesEachArmsUrdf...` writes into its output
directory (tf.csv, tf_static.csv: stamp_ns,parent,child,x,y,z,qx,qy,qz,qw), as a plain Cyclone
DDS reader received them. Output: a PNG (gnuplot) with each arm at a few instants of the run and
its tool's path.

  scripts/tf_picture.py DIR OUT.png [--instants 4] [--last SECONDS]
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def rotate(q, v):
    x, y, z, w = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def read(path):
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            yield (int(row["stamp_ns"]), row["parent"], row["child"],
                   tuple(float(row[k]) for k in ("x", "y", "z")),
                   tuple(float(row[k]) for k in ("qx", "qy", "qz", "qw")))


def world_position(frame, parent_of):
    """frame's origin in 'world', composing parent -> child transforms from the root down."""
    chain = [frame]
    while chain[-1] in parent_of:
        chain.append(parent_of[chain[-1]][0])
    if chain[-1] != "world":
        raise SystemExit(f"{frame}: its chain ends at {chain[-1]}, not world")
    p, q = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
    for child in reversed(chain[:-1]):
        _, t, r = parent_of[child]
        o = rotate(q, t)
        p = (p[0] + o[0], p[1] + o[1], p[2] + o[2])
        q = quat_mul(q, r)
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("out", type=pathlib.Path)
    ap.add_argument("--instants", type=int, default=4)
    ap.add_argument("--last", type=float, default=0.0,
                    help="draw the last SECONDS only (the run, without the arms at rest before it); 0: all")
    a = ap.parse_args()
    fixed = {child: (parent, t, r) for _, parent, child, t, r in read(a.dir / "tf_static.csv")}
    by_stamp = {}  # stamp -> {child: (parent, t, r)} for each robot's /tf message
    for stamp, parent, child, t, r in read(a.dir / "tf.csv"):
        by_stamp.setdefault(stamp, {})[child] = (parent, t, r)
    robots = sorted({c.split("/")[0] for c in fixed if c.endswith("/tool")})
    stamps = {r: sorted(s for s, m in by_stamp.items() if any(c.startswith(r + "/") for c in m)) for r in robots}
    if not robots or not all(stamps.values()):
        raise SystemExit("no /tf of some robot in " + str(a.dir / "tf.csv"))
    t1 = max(v[-1] for v in stamps.values())
    t0 = min(v[0] for v in stamps.values())
    if a.last > 0:
        t0 = max(t0, t1 - int(a.last * 1e9))
        stamps = {r: [x for x in v if x >= t0] or v[-1:] for r, v in stamps.items()}
    with tempfile.TemporaryDirectory() as tmp:
        arms, paths = pathlib.Path(tmp) / "arms.dat", pathlib.Path(tmp) / "paths.dat"
        with open(arms, "w") as fa, open(paths, "w") as fp:
            for k in range(a.instants):
                when = t0 + (t1 - t0) * k / max(1, a.instants - 1)
                for r in robots:
                    # The robot's latest /tf message at or before `when`.
                    s = max((x for x in stamps[r] if x <= when), default=stamps[r][0])
                    tree = dict(fixed, **by_stamp[s])
                    links = sorted((c for c in tree if c.startswith(r + "/link")), key=lambda c: int(c[len(r) + 5:]))
                    for frame in [r + "/base_link"] + links + [r + "/tool"]:
                        fa.write("%.6f %.6f %.6f\n" % world_position(frame, tree))
                    fa.write("\n\n")
            for r in robots:
                for s in stamps[r]:
                    fp.write("%.6f %.6f %.6f\n" % world_position(r + "/tool", dict(fixed, **by_stamp[s])))
                fp.write("\n\n")
        n = len(robots) * a.instants
        gp = f"""set terminal pngcairo size 1000,700 noenhanced font 'DejaVu Sans,11'
set output '{a.out}'
set title "{', '.join(robots)} as a plain DDS reader of /tf and /tf_static received them:\\n{a.instants} instants of {(t1 - t0) * 1e-9:.1f} s (base_link, joints, tool) and each tool's path"
set xlabel 'world x [m]'; set ylabel 'world y [m]'; set zlabel 'world z [m]' rotate parallel
set view 68, 24, 1.5
set view equal xyz
set xyplane 0
set ztics 0.25
set grid
set key at screen 0.9, 0.85
splot for [i=0:{n - 1}] '{arms}' index i with linespoints lw 3 pt 7 ps 0.8 lc (i % {len(robots)} + 1) notitle, \\
      for [r=0:{len(robots) - 1}] '{paths}' index r with lines lw 1 lc (r + 1) title word("{' '.join(robots)}", r + 1)
"""
        subprocess.run(["gnuplot"], input=gp, text=True, check=True)
    print(f"{a.out}: {len(robots)} arms, {sum(len(v) for v in stamps.values())} /tf messages", file=sys.stderr)


if __name__ == "__main__":
    main()
