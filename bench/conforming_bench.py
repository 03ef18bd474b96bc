#!/usr/bin/env python3
"""Cost of --conforming: the conversion's time and memory against the meshing time.

For each case, runs `hulk-robust mesh ... -o out.vtu --report` alternately without and with
--conforming (R times each) and prints a Markdown table: cells, elements by type, added nodes,
median cycle time, median conversion time (the report's `conforming.seconds`), their ratio
(target < 20%), median write time both ways and peak RSS both ways (max RSS of the child).

  bench/conforming_bench.py --build build [--cases faulted-bundled,faulted-1.5M] [--repeat 3]

`faulted-bundled` is data/faulted (32,200 triangles) at 4 cycles; the other names are the
generated cases of mesh_bench.py (faulted-1.5M has the largest cell count of that set,
585k cells, like faulted-6M and -12M, whose extra triangles only lengthen the BSP build).
"""
import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mesh_bench import CASES, ensure_model, run_child  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--cases", default="faulted-bundled,faulted-1.5M")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--keep", help="directory to keep generated models in (default: temporary)")
    a = ap.parse_args()
    cli = os.path.join(a.build, "hulk-robust")
    gen = os.path.join(a.build, "hulk-gen")
    work = a.keep or tempfile.mkdtemp(prefix="hulk-conf-bench-")
    rows = []
    for name in a.cases.split(","):
        if name == "faulted-bundled":
            manifest, extra = os.path.join(a.source, "data", "faulted", "model.json"), []
        else:
            assert name in CASES, name
            model_dir, extra = ensure_model(gen, name, work)
            manifest = os.path.join(model_dir, "model.json")
        runs = {False: [], True: []}
        for _ in range(a.repeat):
            for conforming in (False, True):
                rep = os.path.join(work, name + ".json")
                out = os.path.join(work, name + ".vtu")
                cmd = [cli, "mesh", manifest, "-o", out, "--report", rep, "--cycles", "4", "-q"] + extra
                if conforming:
                    cmd.append("--conforming")
                if a.threads:
                    cmd += ["--threads", str(a.threads)]
                wall, rss = run_child(cmd)
                with open(rep) as f:
                    j = json.load(f)
                runs[conforming].append(dict(wall=wall, rss=rss, j=j))
                os.remove(out)
        med = lambda xs: statistics.median(xs)  # noqa: E731
        plain, conf = runs[False], runs[True]
        c = conf[0]["j"]["conforming"]
        mesh_s = med([r["j"]["timing"]["mesh"] for r in plain + conf])
        conv_s = med([r["j"]["conforming"]["seconds"] for r in conf])
        rows.append(dict(name=name, cells=conf[0]["j"]["cycles"][-1]["cells"], e=c["elements"],
                         added=c["added_nodes"], split=c["transition_cells"], mesh=mesh_s, conv=conv_s,
                         write_plain=med([r["j"]["timing"]["write"] for r in plain]),
                         write_conf=med([r["j"]["timing"]["write"] for r in conf]),
                         rss_plain=med([r["rss"] for r in plain]), rss_conf=med([r["rss"] for r in conf]),
                         threads=conf[0]["j"]["threads"]))
    print("| case | cells | split cells | HEX8 | PYRAMID5 | TET4 | added nodes | cycles s | conversion s | conversion / cycles | write s plain / conforming | peak MiB plain / conforming | threads |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        e = r["e"]
        print(f"| {r['name']} | {r['cells']:,} | {r['split']:,} | {e['HEX8']:,} | {e['PYRAMID5']:,} | {e['TET4']:,} | "
              f"{r['added']:,} | {r['mesh']:.2f} | {r['conv']:.2f} | {100 * r['conv'] / r['mesh']:.1f}% | "
              f"{r['write_plain']:.2f} / {r['write_conf']:.2f} | {r['rss_plain']:.0f} / {r['rss_conf']:.0f} | {r['threads']} |")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
