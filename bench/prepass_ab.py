#!/usr/bin/env python3
"""Pre-pass and overlap check of two hulk-robust binaries on the same models, runs alternating
(A, B, A, B, ...) so that the machine's load drifts over both alike.

  bench/prepass_ab.py --base OLD/hulk-robust --new build/hulk-robust --models DIR1,DIR2 \\
      [--repeat 3] [--threads 1,2] [--cycles 0] [--mesh-args "--strategy paper"]

Each model is a hulk-gen folder with model.json. Prints, per model and thread count, the
median of each pre-pass step (summed over solids, from --report's `prepass`), the overlap check,
read+repair+build wall time, the whole run's wall time and peak RSS, for both binaries and
their ratio new/base."""
import argparse
import json
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_child import run_child  # noqa: E402

STEPS = ["read", "repair", "check", "bsp_build", "aabb_build"]


def one_run(binary, model, threads, cycles, work, extra):
    rep = os.path.join(work, "r.json")
    out = os.path.join(work, "m.vtu")
    cmd = [binary, "mesh", os.path.join(model, "model.json"), "-o", out, "--report", rep, "--cycles", str(cycles),
           "-q", "--threads", str(threads)] + extra
    wall, rss = run_child(cmd)
    with open(rep) as f:
        j = json.load(f)
    os.remove(out)
    row = {k: j["prepass"]["sum"].get(k, 0.0) for k in STEPS}
    row["overlap"] = j["timing"].get("overlap_check", 0.0)
    row["load_wall"] = j["timing"]["load_repair_build"]
    row["wall"] = wall
    row["rss"] = rss
    row["triangles"] = j["input_triangles"]
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True)
    ap.add_argument("--new", required=True)
    ap.add_argument("--models", required=True, help="comma-separated model folders")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--cycles", type=int, default=0)
    ap.add_argument("--mesh-args", default="", help="extra mesh arguments, space-separated (e.g. --strategy paper)")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="hulk-ab-")
    cols = STEPS + ["overlap", "load_wall", "wall", "rss"]
    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    print("| model | threads | binary | " + " | ".join(cols) + " |")
    print("|---|---|---|" + "---|" * len(cols))
    for model in a.models.split(","):
        for threads in [int(t) for t in a.threads.split(",")]:
            runs = {"base": [], "new": []}
            for _ in range(a.repeat):
                for name, binary in (("base", a.base), ("new", a.new)):
                    runs[name].append(one_run(binary, model, threads, a.cycles, work, a.mesh_args.split()))
            med = {n: {c: statistics.median(r[c] for r in rs) for c in cols} for n, rs in runs.items()}
            label = f"{os.path.basename(model.rstrip('/'))} ({runs['new'][0]['triangles'] / 1e6:.2f}M)"
            for n in ("base", "new"):
                cells = [f"{med[n][c]:.0f}" if c == "rss" else f"{med[n][c]:.2f}" for c in cols]
                print(f"| {label} | {threads} | {n} | " + " | ".join(cells) + " |")
            ratio = [f"{med['new'][c] / med['base'][c]:.2f}" if med["base"][c] > 0 else "-" for c in cols]
            print(f"| {label} | {threads} | new/base | " + " | ".join(ratio) + " |", flush=True)
    print(f"load average at end: {os.getloadavg()[0]:.2f}; medians of {a.repeat} runs; times in s, rss in MiB")


if __name__ == "__main__":
    main()
