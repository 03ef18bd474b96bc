#!/usr/bin/env python3
"""BSP build on whole generated models, this build against a baseline build, 1 and 2 threads.

For every kind (dike, faulted, utm) and size (triangles; hulk-gen --target-triangles), writes
the model once with this build's hulk-gen, then runs bench_bsp_files of each build on all of
its part files (one tree per closed part, built one after another, each with --threads T) and
sums over the parts: build CPU seconds (threads 1: the builder's own thread), seconds per
million triangles, wall seconds with 1 and 2 threads, nodes, free splits, cuts, max depth and
the exact-fallback count and rate of each predicate. Medians of --repeats per part.

  /usr/bin/python3 bench/bsp_models.py --build build --baseline BASE/build \
      [--kinds dike faulted utm] [--sizes 1e5 1e6 1.2e7] [--repeats 3] [--big-repeats 1] \
      [--work /tmp/hulk-bsp-models]

The baseline is any build of bench_bsp_files (main's, for the issue-14 table). Prints Markdown.
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time

ap = argparse.ArgumentParser()
ap.add_argument("--build", default="build")
ap.add_argument("--baseline", help="build directory of the baseline's bench_bsp_files")
ap.add_argument("--kinds", nargs="+", default=["dike", "faulted", "utm"])
ap.add_argument("--sizes", nargs="+", type=float, default=[1e5, 1e6, 1.2e7])
ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
ap.add_argument("--repeats", type=int, default=3)
ap.add_argument("--big-repeats", type=int, default=1, help="repeats at 5M triangles and more")
ap.add_argument("--work", default="/tmp/hulk-bsp-models")
args = ap.parse_args()


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def model(kind, size):
    d = os.path.join(args.work, f"{kind}_{int(size)}")
    manifest = os.path.join(d, "model.json")
    if not os.path.exists(manifest):
        subprocess.run([os.path.join(args.build, "hulk-gen"), kind, "-t", str(int(size)), "-o", d],
                       check=True, stdout=subprocess.DEVNULL)
    with open(manifest) as f:
        m = json.load(f)
    return [os.path.join(d, x) for s in m["solids"] for x in s["files"]]


RATE = re.compile(r"(\d+) / (\d+)")


def run(build, files, threads, repeats):
    """Sums over the parts of one bench_bsp_files run."""
    out = subprocess.run([os.path.join(build, "bench_bsp_files"), *files, "--threads", str(threads),
                          "--repeats", str(repeats)], check=True, capture_output=True, text=True).stdout
    tot = dict(tris=0, wall=0.0, cpu=0.0, nodes=0, free=0, cuts=0, depth=0, fb=[[0, 0], [0, 0], [0, 0]])
    for line in out.splitlines():
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) < 15 or not c[1].isdigit():
            continue
        tot["tris"] += int(c[1])
        tot["wall"] += float(c[3])
        tot["cpu"] += float(c[4])
        tot["nodes"] += int(c[6])
        tot["free"] += int(c[7])
        tot["cuts"] += int(c[8])
        tot["depth"] = max(tot["depth"], int(c[11]))
        for k in range(3):
            fb, calls = map(int, RATE.search(c[12 + k]).groups())
            tot["fb"][k][0] += fb
            tot["fb"][k][1] += calls
    return tot


def rate(fc):
    return f"{100.0 * fc[0] / fc[1]:.3f}% ({fc[0]:,})" if fc[1] else "-"


builds = [("baseline", args.baseline)] if args.baseline else []
builds.append(("this", args.build))
print(f"Machine: {platform.node()}, {os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
      f"load average at start {loadavg()}\n")
print("| model | triangles | parts | code | build CPU s (1 thread) | s per 1M tri | wall 1 thread | wall 2 threads | "
      "speed-up 2/1 | max depth | nodes | free splits | cuts | orient3d fallbacks | edge-point fallbacks | "
      "three-plane fallbacks | load avg |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
sys.stdout.flush()
for size in args.sizes:
    for kind in args.kinds:
        files = model(kind, size)
        reps = args.big_repeats if size >= 5e6 else args.repeats
        for name, build in builds:
            r = {t: run(build, files, t, reps) for t in args.threads}
            one = r[min(args.threads)]
            two = r.get(2)
            tris = one["tris"]
            w2 = f"{two['wall']:.2f}" if two else "-"
            sp = f"{one['wall'] / two['wall']:.2f}x" if two and two["wall"] > 0 else "-"
            print(f"| {kind} | {tris:,} | {len(files)} | {name} | {one['cpu']:.2f} | {one['cpu'] / (tris / 1e6):.2f} | "
                  f"{one['wall']:.2f} | {w2} | {sp} | {one['depth']} | {one['nodes']:,} | {one['free']:,} | "
                  f"{one['cuts']:,} | {rate(one['fb'][0])} | {rate(one['fb'][1])} | {rate(one['fb'][2])} | {loadavg()} |")
            sys.stdout.flush()
print(f"\nload average at end {loadavg()}")
