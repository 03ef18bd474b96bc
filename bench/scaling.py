"""Serial mesher vs hulk-robust-mpi on 1 and 2 ranks: time per phase, peak memory per rank,
bytes communicated per cycle. Prints Markdown tables (docs/SCALING.md quotes them).

  /usr/bin/python3 bench/scaling.py --build build [--model data/faulted/model.json]
      [--cells 32768 262144] [--ranks 1 2] [--per-cycle-cells 32768]

Memory: serial = /usr/bin/time's maximum resident set; MPI = each rank's getrusage peak (the
report's peak_rss_bytes_per_rank, --no-gather so rank 0 holds no gathered forest). The base
(model, BSP trees, surface index, MPI and p4est set-up) is the same run with --cycles 0 on a
tiny grid; memory per cell = (peak - base) / peak leaves held by that rank.
Communication: OpenMPI's pml/coll monitoring (bytes each rank sent, point-to-point = p4est's
ghost, balance and partition messages; collectives = the report's reductions), per cycle as the
difference between runs stopped after cycle k and k-1 (the runs are deterministic), next to the
backend's own count (ghost layers + partition, quadrants x bytes)."""
import argparse
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--build", default="build")
ap.add_argument("--model", default="data/faulted/model.json")
ap.add_argument("--cells", type=int, nargs="+", default=[32768, 262144])
ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
ap.add_argument("--per-cycle-cells", type=int, default=32768)
ap.add_argument("--strategy", default="paper")
args = ap.parse_args()
CLI = os.path.join(args.build, "hulk-robust")
MPI = os.path.join(args.build, "hulk-robust-mpi")
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1")
tmp = tempfile.mkdtemp(prefix="hulk-scaling-")
PHASES = ["classify", "flag", "balance", "refine", "report", "accuracy"]


def sh(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{p.stderr[-2000:]}")
    return p


def phases(report):
    t = {k: sum(c["times"][k] for c in report["cycles"]) for k in PHASES}
    t["mesh"] = report["timing"]["mesh"]
    return t


def serial(cells, threads):
    rep = os.path.join(tmp, "serial.json")
    p = sh(["/usr/bin/time", "-f", "maxrss_kb %M", CLI, "mesh", args.model, "--strategy", args.strategy, "--cells",
            str(cells), "--threads", str(threads), "-q", "-o", os.path.join(tmp, "s.vtu"), "--report", rep])
    rss = int(re.search(r"maxrss_kb (\d+)", p.stderr).group(1)) * 1024
    with open(rep) as f:
        r = json.load(f)
    return r, rss


def mpi(n, cells, cycles=None, monitor=False):
    rep = os.path.join(tmp, f"mpi{n}.json")
    cmd = ["mpirun", "-n", str(n), "--oversubscribe"]
    prof = os.path.join(tmp, "mon")
    for f in glob.glob(prof + "*"):
        os.remove(f)
    if monitor:
        cmd += ["--mca", "pml_monitoring_enable", "2", "--mca", "pml_monitoring_enable_output", "3",
                "--mca", "pml_monitoring_filename", prof]
    cmd += [MPI, "mesh", args.model, "--strategy", args.strategy, "--cells", str(cells), "-q", "--no-gather",
            "--report", rep]
    if cycles is not None:
        cmd += ["--cycles", str(cycles)]
    sh(cmd)
    with open(rep) as f:
        r = json.load(f)
    sent = None
    if monitor:
        sent = {"p2p": 0, "coll": 0}
        for fn in glob.glob(prof + "*.prof"):
            for line in open(fn):
                m = re.match(r"([EC])\s+\d+\s+\d+\s+(\d+) bytes", line)
                if m:
                    sent["p2p" if m.group(1) == "E" else "coll"] += int(m.group(2))
    return r, sent


def mib(b):
    return f"{b / 2**20:.1f}"


base_mpi = {n: max(mpi(n, 512, cycles=0)[0]["peak_rss_bytes_per_rank"]) for n in args.ranks}
print(f"base memory per rank (model + trees + MPI/p4est, --cells 512 --cycles 0): "
      + ", ".join(f"{n} rank(s) {mib(b)} MiB" for n, b in base_mpi.items()))
print()
print("| start cells | run | cells | mesh s | " + " | ".join(PHASES) + " | peak RSS MiB per rank | peak leaves per rank | bytes/leaf above base |")
print("|---|---|---|---|" + "---|" * len(PHASES) + "---|---|---|")
for cells in args.cells:
    for threads in [1, 2]:
        r, rss = serial(cells, threads)
        t = phases(r)
        peak = max(c["cells"] for c in r["cycles"])
        print(f"| {cells} | serial, {threads} thread(s) | {r['cycles'][-1]['cells']} | {t['mesh']:.2f} | "
              + " | ".join(f"{t[k]:.2f}" for k in PHASES) + f" | {mib(rss)} (whole run, with writing) | {peak} | "
              f"{(rss - base_mpi[args.ranks[0]]) / peak:.0f} (vs the 1-rank base) |")
    for n in args.ranks:
        r, sent = mpi(n, cells, monitor=True)
        t = phases(r)
        rs, pk = r["peak_rss_bytes_per_rank"], r["peak_cells_per_rank"]
        per_leaf = max((a - base_mpi[n]) / b for a, b in zip(rs, pk))
        print(f"| {cells} | mpi, {n} rank(s) | {r['global_cells']} | {t['mesh']:.2f} | "
              + " | ".join(f"{t[k]:.2f}" for k in PHASES) + f" | {', '.join(mib(x) for x in rs)} | "
              f"{', '.join(str(x) for x in pk)} | {per_leaf:.0f} |")
        if sent:
            print(f"|   | (monitoring, whole run: point-to-point {sent['p2p']} B, collectives {sent['coll']} B) |" + " |" * (len(PHASES) + 5))

# Communication per cycle on 2 ranks.
n = max(args.ranks)
if n > 1:
    print()
    print(f"communication per cycle, {n} ranks, --cells {args.per_cycle_cells} (bytes sent by all ranks)")
    print()
    print("Row k: what running cycle k costs over stopping after cycle k-1 (cycle k-1's adapt, merge test and")
    print("partition, cycle k's neighbour test and report). Backend count: cycle k-1's ghost layers + partition.")
    print()
    print("| cycle | leaves | ghost quadrants | partition shipped | backend count B | measured p2p B | measured collectives B |")
    print("|---|---|---|---|---|---|---|")
    full, _ = mpi(n, args.per_cycle_cells)
    prev = None
    for k in range(len(full["cycles"])):
        r, sent = mpi(n, args.per_cycle_cells, cycles=k, monitor=True)
        tr = full["traffic"][k - 1] if k else r["traffic"][-1]
        if prev is not None:
            d = {x: sent[x] - prev[x] for x in sent}
            own = full["traffic"][k - 1]["ghost_bytes"] + full["traffic"][k - 1]["shipped_bytes"]
            print(f"| {k} | {r['cycles'][-1]['cells']} | {tr['ghost_quadrants']} | {tr['shipped_quadrants']} "
                  f"| {own} | {d['p2p']} | {d['coll']} |")
        else:
            print(f"| {k} | {r['cycles'][-1]['cells']} | {tr['ghost_quadrants']} | - | {tr['ghost_bytes']} | "
                  f"{sent['p2p']} (set-up + cycle 0) | {sent['coll']} |")
        prev = sent
