#!/usr/bin/env python3
"""Accuracy against cells: `paper` at 2-5 cycles against `adaptive` at its defaults and aimed at
half paper-4's mean misassigned share (per formation, --misassigned; and the mean, --misassigned-mean).

For each model: cells, seconds (meshing cycles from --report, wall; and CPU seconds of the whole run), worst and mean |volume
deviation| per formation, worst and mean misassigned volume per formation (the 4^3 estimate),
and the misassigned share of the box; then whether adaptive meets the issue's targets against
paper at 4 cycles (every formation within 1%, mean misassigned at most half, at most 2x the cells
and 2x the time). One run per configuration (the figures other than seconds are deterministic).

  bench/accuracy_bench.py --build build [--models faulted,ring_A1,...] [--threads 2] [--json out.json]

Models: the bundled faulted basin, ../shared/realdata ring_A1/A2/A4 (skipped when absent), and
any other name as a hulk-gen model kind (thin, pinchout, wedge; generated into a temporary
directory). The load average is printed before and after (the machine is shared).
"""
import argparse
import glob
import json
import os
import resource
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
REALDATA = os.path.join(os.path.dirname(SOURCE), "shared", "realdata")


def model_args(name, gen, work):
    if name == "faulted":
        return [os.path.join(SOURCE, "data", "faulted", "model.json")]
    if name.startswith("ring_"):
        files = sorted(glob.glob(os.path.join(REALDATA, name, "region_*.stl")))
        if not files:
            return None
        args = []
        for f in files:
            args += ["--solid", os.path.splitext(os.path.basename(f))[0] + "=" + f]
        return args
    out = os.path.join(work, name)  # a hulk-gen model kind
    if not os.path.exists(os.path.join(out, "model.json")):
        subprocess.run([gen, name, "-o", out], check=True, stdout=subprocess.DEVNULL)
    return [os.path.join(out, "model.json")]


def run(cli, margs, extra, work, threads):
    rep = os.path.join(work, "report.json")
    cmd = [cli, "mesh", *margs, "-o", os.path.join(work, "out.vtu"), "--report", rep, "-q",
           "--threads", str(threads), *extra]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    with open(rep) as f:
        r = json.load(f)
    last = r["cycles"][-1]
    mats = [m for m in last["materials"] if m["exact_volume"]]
    dev = [abs(m["deviation_percent"]) for m in mats]
    mis = [m["misassigned_percent"] for m in mats]
    return {
        "cells": last["cells"], "seconds": r["timing"]["mesh"], "cpu": cpu, "stop": r["stop_reason"],
        "cycles": len(r["cycles"]) - 1,
        "worst_dev": max(dev), "mean_dev": sum(dev) / len(dev),
        "worst_mis": max(mis), "mean_mis": sum(mis) / len(mis),
        "box_mis": last["misassigned_box_percent"], "warnings": len(r["warnings"]),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--models", default="thin,pinchout,wedge,faulted,ring_A1,ring_A2,ring_A4")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json")
    a = ap.parse_args()
    cli = os.path.join(a.build, "hulk-robust")
    gen = os.path.join(a.build, "hulk-gen")
    results = {}
    print(f"load average before: {os.getloadavg()}", file=sys.stderr, flush=True)
    with tempfile.TemporaryDirectory() as work:
        for name in a.models.split(","):
            margs = model_args(name, gen, work)
            if margs is None:
                print(f"{name}: not found, skipped", file=sys.stderr)
                continue
            rows = {}
            results[name] = rows
            for c in (2, 3, 4, 5):
                rows[f"paper {c}"] = run(cli, margs, ["--strategy", "paper", "--cycles", str(c)], work, a.threads)
                print(name, f"paper {c}", rows[f"paper {c}"], file=sys.stderr, flush=True)
            rows["adaptive"] = run(cli, margs, [], work, a.threads)
            print(name, "adaptive", rows["adaptive"], file=sys.stderr, flush=True)
            # The issue's comparison (mean misassigned at most half paper-4's), aimed at two ways:
            # every formation within it (stronger than needed), and the mean target alone (the
            # per-formation target relaxed to 100%).
            half = 0.5 * rows["paper 4"]["mean_mis"]
            for label, extra in ((f"--misassigned {half:.2f}", ["--misassigned", f"{half:.4f}"]),
                                 (f"--misassigned-mean {half:.2f} --misassigned 100",
                                  ["--misassigned-mean", f"{half:.4f}", "--misassigned", "100"])):
                rows["adaptive " + label] = run(cli, margs, extra, work, a.threads)
                print(name, list(rows)[-1], rows[list(rows)[-1]], file=sys.stderr, flush=True)
    print(f"load average after: {os.getloadavg()}", file=sys.stderr, flush=True)
    print("| model | run | cycles | cells | wall s | CPU s | worst dev % | mean dev % | worst mis % | mean mis % | box mis % | stop |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, rows in results.items():
        for run_name, r in rows.items():
            print(f"| {name} | {run_name} | {r['cycles']} | {r['cells']:,} | {r['seconds']:.1f} | {r['cpu']:.1f} | {r['worst_dev']:.3f} | "
                  f"{r['mean_dev']:.3f} | {r['worst_mis']:.2f} | {r['mean_mis']:.2f} | {r['box_mis']:.3f} | {r['stop']} |")
    print()
    print("Adaptive runs aimed at half paper-4's mean misassigned share, against paper at 4 cycles:")
    print()
    print("| model | run | every formation within 1% | mean mis <= half paper-4 | cells / paper-4 | CPU time / paper-4 | all four |")
    print("|---|---|---|---|---|---|---|")
    for name, rows in results.items():
        p4 = rows["paper 4"]
        for run_name, ad in rows.items():
            if "--misassigned" not in run_name:
                continue
            ok = [ad["worst_dev"] <= 1, ad["mean_mis"] <= 0.5 * p4["mean_mis"], ad["cells"] <= 2 * p4["cells"],
                  ad["cpu"] <= 2 * p4["cpu"]]
            print(f"| {name} | {run_name} | {'yes' if ok[0] else 'NO'} ({ad['worst_dev']:.3f}%) | "
                  f"{'yes' if ok[1] else 'NO'} ({ad['mean_mis']:.2f} vs {p4['mean_mis']:.2f}) | "
                  f"{ad['cells'] / p4['cells']:.2f} | {ad['cpu'] / p4['cpu']:.2f} | {'**met**' if all(ok) else 'missed'} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
