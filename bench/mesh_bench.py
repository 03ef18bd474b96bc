#!/usr/bin/env python3
"""Benchmark of `hulk-robust mesh` on generated stand-ins for the paper's cases.

Generates each model with hulk-gen (binary STL), runs the CLI with --report, and prints a
Markdown table: triangles, final cells, total wall time, time per phase (read+repair+build,
classify, flag, balance, refine, report, write), peak memory (max RSS of the child process).

  bench/mesh_bench.py --build build [--cases small|paper|all] [--threads N] [--repeat R]
"""
import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

from bench_child import run_child

CASES = {
    # name: (kind, layers, target triangles, extra mesh args)
    "dike-0.2M": ("dike", 1, 200_000, []),
    "basin5-1M": ("basin", 5, 1_000_000, []),
    "faulted-1.5M": ("faulted", 5, 1_500_000, []),
    "faulted-3M": ("faulted", 5, 3_000_000, []),
    "faulted-6M": ("faulted", 5, 6_000_000, []),
    "faulted-12M": ("faulted", 5, 12_000_000, []),
    # hulk-gen's real-geometry stand-in: UTM offsets, float32 vertices, 20 formations, slivers.
    "utm-0.1M": ("utm", 20, 100_000, []),
    "utm-1M": ("utm", 20, 1_000_000, []),
    "utm-12M": ("utm", 20, 12_000_000, []),
}
SETS = {
    "small": ["dike-0.2M", "basin5-1M", "faulted-1.5M"],
    "paper": ["dike-0.2M", "basin5-1M", "faulted-1.5M", "faulted-3M", "faulted-6M", "faulted-12M"],
    # issue 14's whole-run targets
    "targets": ["dike-0.2M", "utm-1M", "faulted-12M"],
}


def hold(pattern):
    """Stops the background jobs matching pattern (SIGSTOP); returns their pids."""
    if not pattern:
        return []
    found = subprocess.run(["pgrep", "-f", pattern], capture_output=True, text=True).stdout.split()
    # Not this script nor the shells above it, whose command lines may hold the pattern too.
    mine, p = set(), os.getpid()
    while p > 1:
        mine.add(p)
        with open(f"/proc/{p}/stat") as f:
            p = int(f.read().rsplit(")", 1)[1].split()[1])
    pids = [int(p) for p in found if int(p) not in mine]
    for p in pids:
        os.kill(p, signal.SIGSTOP)
    time.sleep(0.5)  # let their in-flight work drain from the cores
    return pids


def release(pids, gap):
    for p in pids:
        try:
            os.kill(p, signal.SIGCONT)
        except ProcessLookupError:
            pass
    if pids:
        time.sleep(gap)


def ensure_model(gen, name, work):
    """Generates case `name` into work/name once; returns its directory and extra mesh args."""
    kind, layers, target, extra = CASES[name]
    model_dir = os.path.join(work, name)
    if not os.path.exists(os.path.join(model_dir, "model.json")):
        subprocess.run([gen, kind] + (["-l", str(layers)] if layers else []) + ["-t", str(target), "-o", model_dir],
                       check=True, stdout=subprocess.DEVNULL)
    return model_dir, extra


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--cases", default="small", help="small, paper, or comma-separated case names")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=1, help="runs per case; the median is reported")
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--strategy", default="", help="--strategy for mesh (default: the CLI's)")
    ap.add_argument("--mesh-args", default="", help="extra mesh arguments, space-separated (e.g. --exact-distances)")
    ap.add_argument("--binary", help="hulk-robust to run (default: BUILD/hulk-robust), e.g. a baseline build")
    ap.add_argument("--keep", help="directory to keep generated models in (default: temporary)")
    ap.add_argument("--hold", help="pgrep -f pattern of background jobs (a fuzz campaign) to stop with SIGSTOP during "
                    "each run and resume between runs; keep runs well under their timeouts (libFuzzer's is wall-clock)")
    ap.add_argument("--hold-gap", type=float, default=10, help="seconds the held jobs run between two runs")
    a = ap.parse_args()
    cli = a.binary or os.path.join(a.build, "hulk-robust")
    gen = os.path.join(a.build, "hulk-gen")
    names = SETS.get(a.cases, a.cases.split(","))
    work = a.keep or tempfile.mkdtemp(prefix="hulk-bench-")
    with open("/proc/loadavg") as f:
        load_at_start = f.read().split()[0]
    rows = []
    dists = []
    for name in names:
        model_dir, extra = ensure_model(gen, name, work)
        runs = []
        for _ in range(a.repeat):
            rep = os.path.join(work, name + ".json")
            out = os.path.join(work, name + ".vtu")
            cmd = [cli, "mesh", os.path.join(model_dir, "model.json"), "-o", out, "--report", rep,
                   "--cycles", str(a.cycles), "-q"] + extra + a.mesh_args.split() + (["--strategy", a.strategy] if a.strategy else [])
            if a.threads:
                cmd += ["--threads", str(a.threads)]
            held = hold(a.hold)
            try:
                wall, rss = run_child(cmd)
            finally:
                release(held, a.hold_gap)
            with open(rep) as f:
                j = json.load(f)
            phases = {k: sum(c["times"].get(k, 0.0) for c in j["cycles"]) for k in
                      ["classify", "flag", "balance", "refine", "report", "accuracy"]}
            phases["cycles"] = sum(c["seconds"] for c in j["cycles"])
            pre = j.get("prepass", {}).get("sum")  # per-step sums (newer builds)
            runs.append(dict(wall=wall, rss=rss, j=j, phases=phases, pre=pre))
            os.remove(out)
        med = sorted(runs, key=lambda r: r["wall"])[len(runs) // 2]
        j = med["j"]
        dists.append((name, j))
        rows.append((name, j["input_triangles"], j["cycles"][-1]["cells"], statistics.median(r["wall"] for r in runs),
                     j["timing"]["load_repair_build"], med["phases"], j["timing"]["write"], med["rss"], j["threads"],
                     med["pre"]))
    print(f"load average at the start: {load_at_start}; medians of {a.repeat} run(s)"
          + (f"; jobs matching '{a.hold}' stopped during each run" if a.hold else ""))
    print()
    print("| case | triangles | cells | wall s | read+repair+build | classify | flag | balance | refine | accuracy | report | "
          "report % of cycles | write | peak MiB | threads |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, tris, cells, wall, load, ph, write, rss, th, pre in rows:
        share = 100 * ph["report"] / ph["cycles"] if ph["cycles"] > 0 else 0
        print(f"| {name} | {tris:,} | {cells:,} | {wall:.2f} | {load:.2f} | {ph['classify']:.2f} | {ph['flag']:.2f} | "
              f"{ph['balance']:.2f} | {ph['refine']:.2f} | {ph['accuracy']:.2f} | {ph['report']:.2f} | {share:.1f} | "
              f"{write:.2f} | {rss:.0f} | {th} |")
    print()
    print("distance figures per cycle: exact, or searched cells ~ the mean's 95% half-width relative to it:")
    print()
    for name, j in dists:
        parts = []
        for c in j["cycles"]:
            if c.get("distance_exact", True):
                parts.append(f"{c['cycle']}: exact")
            else:
                rel = 100 * (c["distance_ci95"] or float("inf")) / max(c["mean_interface_distance"], 1e-300)
                parts.append(f"{c['cycle']}: {c['distance_sampled_cells']:,} ~ {rel:.2f}%")
        print(f"- {name}: " + "; ".join(parts))
    if any(r[-1] for r in rows):
        print()
        print("pre-pass, seconds summed over the solids (they run in parallel, so sums exceed the wall time):")
        print()
        print("| case | read | repair | check | BSP build | AABB build |")
        print("|---|---|---|---|---|---|")
        for r in rows:
            pre = r[-1]
            if pre:
                print(f"| {r[0]} | {pre['read']:.1f} | {pre['repair']:.1f} | {pre['check']:.1f} | {pre['bsp_build']:.1f} | "
                      f"{pre['aabb_build']:.1f} |")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
