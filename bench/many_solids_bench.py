#!/usr/bin/env python3
"""Many small solids against few large ones, the same triangle count (issue 14 item 6).

Writes models of N closed spheres (octahedra subdivided k times per edge and pushed onto the
sphere, 8 k^2 triangles each, float32 binary STL, one file per solid) on a cubic lattice of
spacing 1 (radius 0.4: the spheres do not touch), with k chosen so that every model has about
the same number of triangles; runs `hulk-robust mesh` on each with --report and prints a
Markdown table: solids, triangles, cells, wall time of the whole command (median of --repeat),
read+repair+build, classify (sum over cycles), report, and the ratio of the wall time to the
fewest-solids model's.

  bench/many_solids_bench.py --build build [--solids 10,100,1000,10000] [--triangles 1280000]
                             [--repeat 3] [--threads 2] [--cycles 4] [--strategy paper]
                             [--binary OTHER_BUILD/hulk-robust]
"""
import argparse
import json
import math
import os
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time

from bench_child import run_child as run

import numpy as np


def unit_sphere(k):
    """Vertices (unit vectors) and outward triangles of the octahedron subdivided k times."""
    index = {}
    verts = []
    tris = []

    def vid(a, b, c):
        key = (a, b, c)
        if key not in index:
            index[key] = len(verts)
            verts.append(key)
        return index[key]

    for sx in (1, -1):
        for sy in (1, -1):
            for sz in (1, -1):
                for i in range(k):
                    for j in range(k - i):
                        l = k - i - j
                        a = vid(sx * i, sy * j, sz * l)
                        b = vid(sx * (i + 1), sy * j, sz * (l - 1))
                        c = vid(sx * i, sy * (j + 1), sz * (l - 1))
                        tris.append((a, b, c))
                        if j + i + 1 < k:
                            d = vid(sx * (i + 1), sy * (j + 1), sz * (l - 2))
                            tris.append((b, d, c))
    v = np.array(verts, dtype=np.float64)
    v /= np.linalg.norm(v, axis=1)[:, None]
    t = np.array(tris, dtype=np.int64)
    # Outward: the normal points away from the centre (the sign parity of the face flips it).
    n = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    flip = np.einsum("ij,ij->i", n, v[t].sum(axis=1)) < 0
    t[flip] = t[flip][:, [0, 2, 1]]
    return v, t


def write_stl(path, pts, tris):
    corners = pts[tris].astype(np.float32)  # (n, 3, 3)
    rec = np.zeros(len(tris), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = corners
    with open(path, "wb") as f:
        f.write(b"many-solids bench".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        f.write(rec.tobytes())


def make_model(directory, solids, triangles):
    """Writes `solids` spheres and model.json into directory; returns the triangle count."""
    if os.path.exists(os.path.join(directory, "model.json")):
        with open(os.path.join(directory, "model.json")) as f:
            return json.load(f)["bench_triangles"]
    os.makedirs(directory, exist_ok=True)
    k = max(1, round(math.sqrt(triangles / (8 * solids))))
    v, t = unit_sphere(k)
    side = math.ceil(round(solids ** (1 / 3), 9))
    # Fewer solids are larger, so the models fill comparable boxes: spacing grows as side shrinks.
    spacing = 22.0 / side
    entries = []
    n = 0
    for x in range(side):
        for y in range(side):
            for z in range(side):
                if n == solids:
                    break
                centre = spacing * np.array([x + 0.5, y + 0.5, z + 0.5])
                name = f"s{n:05d}"
                write_stl(os.path.join(directory, name + ".stl"), centre + 0.4 * spacing * v, t)
                entries.append({"name": name, "files": [name + ".stl"]})
                n += 1
    with open(os.path.join(directory, "model.json"), "w") as f:
        json.dump({"solids": entries, "bench_triangles": solids * len(t), "bench_k": k}, f)
    return solids * len(t)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--binary", help="hulk-robust to run (default: BUILD/hulk-robust)")
    ap.add_argument("--solids", default="10,100,1000,10000")
    ap.add_argument("--triangles", type=int, default=1_280_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--strategy", default="", help="--strategy for mesh (default: the CLI's)")
    ap.add_argument("--keep", help="directory for the generated models (default: temporary)")
    a = ap.parse_args()
    cli = a.binary or os.path.join(a.build, "hulk-robust")
    work = a.keep or tempfile.mkdtemp(prefix="hulk-many-")
    rows = []
    for n in [int(s) for s in a.solids.split(",")]:
        d = os.path.join(work, f"spheres-{n}")
        tris = make_model(d, n, a.triangles)
        runs = []
        for _ in range(a.repeat):
            rep = os.path.join(work, f"spheres-{n}.json")
            out = os.path.join(work, f"spheres-{n}.vtu")
            wall, rss = run([cli, "mesh", os.path.join(d, "model.json"), "-o", out, "--report", rep,
                             "--cycles", str(a.cycles), "--threads", str(a.threads), "-q"] +
                            (["--strategy", a.strategy] if a.strategy else []))
            with open(rep) as f:
                j = json.load(f)
            ph = {k: sum(c["times"][k] for c in j["cycles"]) for k in ["classify", "flag", "report", "accuracy"]}
            runs.append(dict(wall=wall, rss=rss, j=j, ph=ph))
            os.remove(out)
        med = sorted(runs, key=lambda r: r["wall"])[len(runs) // 2]
        rows.append((n, tris, med["j"]["cycles"][-1]["cells"], statistics.median(r["wall"] for r in runs),
                     med["j"]["timing"]["load_repair_build"], med["ph"], med["rss"]))
    base = rows[0][3]
    print(f"| solids | triangles | cells | wall s | x {rows[0][0]} solids | read+repair+build | classify | flag | "
          f"report | accuracy | peak MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n, tris, cells, wall, load, ph, rss in rows:
        print(f"| {n:,} | {tris:,} | {cells:,} | {wall:.2f} | {wall / base:.2f} | {load:.2f} | {ph['classify']:.2f} | "
              f"{ph['flag']:.2f} | {ph['report']:.2f} | {ph['accuracy']:.2f} | {rss:.0f} |")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
