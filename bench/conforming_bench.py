#!/usr/bin/env python3
"""Cost of --conforming: the conversion's time and memory against the meshing time.

For each case, runs `hulk-robust mesh ... -o out.vtu --report` alternately without and with --conforming (R times each) and prints a Markdown table: cells,
elements by type, added nodes; median cycle time (wall and CPU), median conversion time (the
report's `conforming.seconds` and `cpu_seconds`) and their ratios (target < 20%); median time of
the write phase without the conversion (the report's `write` covers the hex mesh, the
conversion and the writer); peak RSS both ways (max RSS of the child).

  bench/conforming_bench.py --build build [--cases faulted-bundled,faulted-bundled-4x,thin-2M] [--repeat 3]

`faulted-bundled` is data/faulted (32,200 triangles) with `--strategy paper --cycles 4` and the
default 32,768 background cells (586 k cells); `faulted-bundled-4x` the same with 4x the
background cells (--cells 131072, 812 k cells); `thin-2M` the `hulk-gen thin` model (UTM,
formations 40-500 m thick) with the default options (adaptive strategy, flat cells, stopped by
the 2 M cell budget). Other names are the generated cases of mesh_bench.py, run with
`--strategy paper --cycles 4` (faulted-1.5M etc. have about as many cells as faulted-bundled:
their extra triangles only lengthen the BSP build).

CPU seconds are the process's (all threads, std::clock) over the phase: more stable than wall
seconds on a shared machine, and their ratio is the work ratio whatever the thread count.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mesh_bench import CASES, ensure_model, run_child  # noqa: E402

PAPER4 = ["--strategy", "paper", "--cycles", "4"]
BUNDLED = {"faulted-bundled": PAPER4, "faulted-bundled-4x": PAPER4 + ["--cells", "131072"]}
GENERATED = {"thin-2M": ("thin", [])}  # hulk-gen kind, mesh options


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--cases", default="faulted-bundled,faulted-bundled-4x,thin-2M")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--keep", help="directory to keep generated models in (default: temporary)")
    a = ap.parse_args()
    cli = os.path.join(a.build, "hulk-robust")
    gen = os.path.join(a.build, "hulk-gen")
    work = a.keep or tempfile.mkdtemp(prefix="hulk-conf-bench-")
    os.makedirs(work, exist_ok=True)
    rows = []
    for name in a.cases.split(","):
        if name in BUNDLED:
            manifest, extra = os.path.join(a.source, "data", "faulted", "model.json"), BUNDLED[name]
        elif name in GENERATED:
            kind, extra = GENERATED[name]
            model_dir = os.path.join(work, name)
            if not os.path.exists(os.path.join(model_dir, "model.json")):
                subprocess.run([gen, kind, "-o", model_dir], check=True, stdout=subprocess.DEVNULL)
            manifest = os.path.join(model_dir, "model.json")
        else:
            assert name in CASES, name
            model_dir, extra = ensure_model(gen, name, work)
            extra = PAPER4 + extra
            manifest = os.path.join(model_dir, "model.json")
        runs = {False: [], True: []}
        for _ in range(a.repeat):
            for conforming in (False, True):
                rep = os.path.join(work, name + ".json")
                out = os.path.join(work, name + ".vtu")
                cmd = [cli, "mesh", manifest, "-o", out, "--report", rep, "-q"] + extra
                if conforming:
                    cmd.append("--conforming")
                if a.threads:
                    cmd += ["--threads", str(a.threads)]
                wall, rss = run_child(cmd)
                with open(rep) as f:
                    j = json.load(f)
                runs[conforming].append(dict(wall=wall, rss=rss, j=j))
                os.remove(out)
        med = statistics.median
        plain, conf = runs[False], runs[True]
        c = conf[0]["j"]["conforming"]
        t = lambda r, k: r["j"]["timing"][k]  # noqa: E731
        rows.append(dict(
            name=name, cells=conf[0]["j"]["cycles"][-1]["cells"], e=c["elements"], added=c["added_nodes"],
            split=c["transition_cells"],
            mesh=med([t(r, "mesh") for r in plain + conf]), mesh_cpu=med([t(r, "mesh_cpu") for r in plain + conf]),
            conv=med([r["j"]["conforming"]["seconds"] for r in conf]),
            conv_cpu=med([r["j"]["conforming"]["cpu_seconds"] for r in conf]),
            # Per run: its ratio, then the median (the machine's load changes between runs).
            ratio=med([r["j"]["conforming"]["seconds"] / t(r, "mesh") for r in conf]),
            ratio_cpu=med([r["j"]["conforming"]["cpu_seconds"] / t(r, "mesh_cpu") for r in conf]),
            write_plain=med([t(r, "write") for r in plain]),
            write_conf=med([t(r, "write") - r["j"]["conforming"]["seconds"] for r in conf]),
            rss_plain=med([r["rss"] for r in plain]), rss_conf=med([r["rss"] for r in conf]),
            threads=conf[0]["j"]["threads"]))
    print("| case | cells | split cells | HEX8 | PYRAMID5 | TET4 | added nodes | cycles s (CPU s) | "
          "conversion s (CPU s) | conversion / cycles, wall (CPU) | write s without conversion, plain / conforming | "
          "peak MiB plain / conforming | threads |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        e = r["e"]
        print(f"| {r['name']} | {r['cells']:,} | {r['split']:,} | {e['HEX8']:,} | {e['PYRAMID5']:,} | {e['TET4']:,} | "
              f"{r['added']:,} | {r['mesh']:.2f} ({r['mesh_cpu']:.2f}) | {r['conv']:.2f} ({r['conv_cpu']:.2f}) | "
              f"{100 * r['ratio']:.1f}% ({100 * r['ratio_cpu']:.1f}%) | "
              f"{r['write_plain']:.2f} / {r['write_conf']:.2f} | {r['rss_plain']:.0f} / {r['rss_conf']:.0f} | {r['threads']} |")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
