"""End to end: `hulk-robust-mpi mesh` under mpirun (p4est forest) against the serial mesher.

For the bundled faulted model and a generated basin, both balance modes, the paper and the
adaptive strategy (the default of both binaries; its selection by need and its cell budget run on
the refine candidates gathered to every rank), 1-4 ranks: the digest of the gathered mesh equals
the serial mesher's, and so do the report's per-cycle figures (counts and misassigned-volume
percentages exactly, volumes to 1e-12, interface distances to 1e-9: their sum runs in another
order); the candidates gathered per cycle are the same records whatever the rank count. The .pvtu pieces read back with meshio add up to the
serial mesh cell by cell per material. A rank that gets bad input ends the whole run with its
error (MPMD launch: one rank reads a missing file), within a timeout instead of hanging. With 2
ranks, the options of `mesh` that shape the files (--conforming, --format, --zlib, the format
options, --render, --plot) give the serial command's files, and --strict and --max-memory its
exit codes.
Skips (77) when hulk-robust-mpi or mpirun is missing."""
import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor

from hulk_e2e import check, finish, run, setup

args = setup()
CLI = args.cli
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")
MPI_CLI = os.environ.get("HULK_MPI_CLI", "")
MPIEXEC = os.environ.get("HULK_MPIEXEC", "") or shutil.which("mpirun") or ""
if not MPI_CLI or not os.path.exists(MPI_CLI) or not MPIEXEC or not os.path.exists(MPIEXEC):
    print("skip: hulk-robust-mpi or mpirun not available")
    sys.exit(77)
# CI runs as root; 3-4 ranks on 2 cores need oversubscription.
os.environ.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1",
                  OMPI_MCA_mpi_yield_when_idle="1")  # idle ranks yield the core (oversubscribed)


def launch(n, cli_args, timeout=240):
    """Runs mpirun without checking anything (safe in a worker thread): (command, result or None)."""
    cmd = [MPIEXEC, "-n", str(n), "--oversubscribe", MPI_CLI, "mesh"] + cli_args
    try:
        return cmd, subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return cmd, None


def mpirun(n, cli_args, expect=0, timeout=240, launched=None):
    cmd, p = launched.result() if launched else launch(n, cli_args, timeout)
    if p is None:
        check(False, f"mpirun -n {n} finished within {timeout} s")
        return None
    if expect is None:
        return p
    if p.returncode != expect:
        print("command:", " ".join(cmd), "\nstdout:", p.stdout[-3000:], "\nstderr:", p.stderr[-3000:])
    check(p.returncode == expect, f"exit {expect}: mpirun -n {n} hulk-robust-mpi mesh {' '.join(cli_args[:1])}")
    return p


def load(path):
    with open(path) as f:
        return json.load(f)


INT_FIELDS = ["cycle", "cells", "cells_per_level", "interface_cells", "queries", "inherited",
              "flagged_refine", "flagged_coarsen", "eps_stopped", "at_max_level", "cut_cells",
              "distances_searched", "distances_kept", "distance_exact", "distance_sampled_cells",
              "misassigned_box_percent"]
MATERIAL_EXACT = ["cells", "misassigned_percent", "wrongly_in_percent", "wrongly_out_percent", "finest_cell"]


def compare_reports(serial, mpi, what):
    check(serial["stop_reason"] == mpi["stop_reason"] and serial["grid"] == mpi["grid"]
          and serial["roots"] == mpi["roots"] and serial["strategy"] == mpi["strategy"],
          f"{what}: same strategy, grid, roots and stop reason")
    check(len(serial["cycles"]) == len(mpi["cycles"]), f"{what}: same number of cycles")
    bad = []
    for cs, cm in zip(serial["cycles"], mpi["cycles"]):
        for k in INT_FIELDS:
            if cs[k] != cm[k]:
                bad.append(f"cycle {cs['cycle']} {k}: serial {cs[k]} mpi {cm[k]}")
        for k in ["mean_interface_distance", "max_interface_distance"]:
            if abs(cs[k] - cm[k]) > 1e-9 * max(1.0, abs(cs[k])):
                bad.append(f"cycle {cs['cycle']} {k}: serial {cs[k]} mpi {cm[k]}")
        # The half-width comes from a sum of squares less its mean's: more rounding than the mean.
        a, b = cs["distance_ci95"], cm["distance_ci95"]
        if (a is None) != (b is None) or (a is not None and abs(a - b) > 1e-6 * max(1.0, abs(a))):
            bad.append(f"cycle {cs['cycle']} distance_ci95: serial {a} mpi {b}")
        ms = {m["material"]: m for m in cs["materials"]}
        mm = {m["material"]: m for m in cm["materials"]}
        if ms.keys() != mm.keys():
            bad.append(f"cycle {cs['cycle']}: materials {sorted(ms)} vs {sorted(mm)}")
            continue
        for m in ms:
            for k in MATERIAL_EXACT:
                if ms[m][k] != mm[m][k]:
                    bad.append(f"cycle {cs['cycle']} material {m} {k} {ms[m][k]} vs {mm[m][k]}")
            if abs(ms[m]["volume"] - mm[m]["volume"]) > 1e-12 * max(1.0, abs(ms[m]["volume"])):
                bad.append(f"cycle {cs['cycle']} material {m} volume {ms[m]['volume']} vs {mm[m]['volume']}")
    for b in bad[:10]:
        print("   ", b)
    check(not bad, f"{what}: per-cycle report figures equal the serial ones")


# Models: the bundled faulted layers and a generated basin, small start grids to stay quick.
gen_dir = os.path.join(args.work, "basin")
run([GEN, "basin", "--layers", "4", "--resolution", "24", "-o", gen_dir])
faulted = os.path.join(args.source, "data", "faulted", "model.json")
basin = os.path.join(gen_dir, "model.json")
# (tag, model, options, rank counts). Adaptive: targets tighter than the default so that it
# refines for cycles, a budget that stops it (the distributed trim of refine flags), every
# adaptive option somewhere, and the serial default strategy (no --strategy: adaptive in both
# binaries). The last case reaches --max-level (the at-max-level figures and stop). Both
# strategies on both models run on 1-4 ranks, as the issue asks.
# Two cases search a small deterministic sample of the interface cells (--distance-sample):
# the same cells must be sampled and the same estimate stated on every rank count.
cases = [("faulted-paper", faulted, ["--strategy", "paper", "--cells", "2048", "--cycles", "2",
                                     "--distance-sample", "300"], [1, 2, 3, 4]),
         ("basin-paper", basin, ["--strategy", "paper", "--cells", "2048", "--cycles", "2"], [1, 2, 3, 4]),
         ("faulted-adaptive", faulted, ["--cells", "2048", "--misassigned", "8", "--tolerance", "0.2",
                                        "--max-cells", "12000"], [1, 2, 3, 4]),
         ("basin-adaptive", basin, ["--strategy", "adaptive", "--cells", "2048", "--misassigned-mean", "4",
                                    "--samples", "3", "--max-cells", "15000", "--distance-sample", "500"], [1, 2, 3, 4]),
         ("faulted-adaptive-maxlevel", faulted, ["--strategy", "adaptive", "--cells", "512", "--misassigned", "0.5",
                                                 "--max-level", "4", "--samples", "2"], [3]),
         ]

# The runs are mostly waiting (MPI start-up, ranks yielding the oversubscribed cores): two at a
# time in the background, all queued now, checked in order below.
pool = ThreadPoolExecutor(max_workers=2)
launched = {}
for name, manifest, options, ranks in cases:
    for balance in ["vertex", "face"]:
        tag = f"{name}-{balance}"
        for n in ranks:
            md, mr = os.path.join(args.work, f"{tag}-{n}.json"), os.path.join(args.work, f"{tag}-{n}-report.json")
            extra = ["--pvtu", os.path.join(args.work, f"{tag}-{n}.pvtu")] if n == 3 and "paper" in name else []
            launched[tag, n] = pool.submit(launch, n, [manifest, "--balance", balance] + options +
                                           ["-q", "--digest", md, "--report", mr] + extra)

serial_vtu = {}
for name, manifest, options, ranks in cases:
    for balance in ["vertex", "face"]:
        tag = f"{name}-{balance}"
        common = [manifest, "--balance", balance] + options
        sd, sr = os.path.join(args.work, tag + "-serial.json"), os.path.join(args.work, tag + "-serial-report.json")
        vtu = os.path.join(args.work, tag + "-serial.vtu")
        run([CLI, "mesh"] + common + ["--threads", "2", "-q", "-o", vtu, "--digest", sd, "--report", sr])
        if "paper" in name:
            serial_vtu[tag] = vtu
        serial = load(sd)
        sreport = load(sr)
        levels = [l for l, c in enumerate(sreport["cycles"][-1]["cells_per_level"]) if c]
        # The comparison means something only if the mesh is adaptive and cycles coarsened
        # (adaptive: refined over cycles, and the budget or the finest level stopped it).
        check(len(levels) >= 3 and any(c["flagged_coarsen"] for c in sreport["cycles"]),
              f"{tag}: serial mesh has {len(levels)} levels and coarsening flags")
        if "--distance-sample" in options:
            check(any(not c["distance_exact"] for c in sreport["cycles"]), f"{tag}: some cycle's distances sampled")
        adaptive = "adaptive" in name
        if adaptive:
            stop = "max-level" if "maxlevel" in name else "max-cells"
            refining = sum(c["flagged_refine"] > 0 for c in sreport["cycles"])
            check(sreport["strategy"] == "adaptive" and sreport["stop_reason"] == stop and refining >= 2,
                  f"{tag}: adaptive, refined in {refining} cycles, stopped by {sreport['stop_reason']} ({stop})")
            if stop == "max-level":
                check(sreport["cycles"][-1]["at_max_level"] > 0, f"{tag}: leaves held at the finest level")
        selection = None
        for n in ranks:
            md, mr = os.path.join(args.work, f"{tag}-{n}.json"), os.path.join(args.work, f"{tag}-{n}-report.json")
            p = mpirun(n, common, launched=launched[tag, n])
            if p is None or p.returncode != 0:
                continue
            mpi = load(md)
            check(mpi["hash"] == serial["hash"] and mpi["cells"] == serial["cells"],
                  f"{tag} on {n} rank(s): digest {mpi['hash']} equals serial {serial['hash']} ({serial['cells']} cells)")
            mreport = load(mr)
            compare_reports(sreport, mreport, f"{tag} on {n} rank(s)")
            if not adaptive:
                continue
            # The candidates gathered per cycle: the same records whatever the rank count; the
            # selection by need and the budget each dropped some (else they were not exercised).
            got = [(t["candidates"], t["selected"], t["candidate_bytes"]) for t in mreport["traffic"]]
            if selection is None:
                selection = got
                kept = [c["flagged_refine"] for c in mreport["cycles"]]
                by_need = any(sel < cand for cand, sel, _ in got)
                by_budget = any(k < sel for (_, sel, _), k in zip(got, kept))
                check(all(b > 0 for cand, _, b in got if cand) and (by_need or "maxlevel" in name)
                      and (by_budget or "maxlevel" in name),
                      f"{tag}: candidates gathered per cycle {got}: need dropped some {by_need}, budget {by_budget}")
            else:
                check(got == selection,
                      f"{tag} on {n} rank(s): the same candidates and bytes gathered as on {ranks[0]} rank(s)")

# The distributed output: pieces named by the index, read with meshio, add up to the serial mesh.
try:
    import meshio
    import numpy as np
except ImportError:
    meshio = None
if meshio is None:
    print("note: meshio missing, .pvtu pieces only parsed")
for tag, vtu in serial_vtu.items():
    pvtu = os.path.join(args.work, f"{tag}-3.pvtu")
    if not os.path.exists(pvtu):
        check(False, f"{tag}: {pvtu} written")
        continue
    root = ET.parse(pvtu).getroot()
    pieces = [p.get("Source") for p in root.iter("Piece")]
    check(root.get("type") == "PUnstructuredGrid" and len(pieces) == 3, f"{tag}: pvtu index names 3 pieces")
    if meshio is None:
        continue
    ref = meshio.read(vtu)
    ref_mat = np.concatenate([d for d in ref.cell_data["MaterialIDs"]])
    mats, ranks, volume = [], [], 0.0
    for src in pieces:
        m = meshio.read(os.path.join(os.path.dirname(pvtu), src))
        mats.append(np.concatenate(m.cell_data["MaterialIDs"]))
        ranks.append(np.unique(np.concatenate(m.cell_data["rank"])))
        hexes = m.cells_dict["hexahedron"]
        lo, hi = m.points[hexes[:, 0]], m.points[hexes[:, 6]]
        volume += float(np.prod(hi - lo, axis=1).sum())
    allm = np.concatenate(mats)
    check(len(allm) == len(ref_mat), f"{tag}: pieces hold {len(allm)} cells, serial {len(ref_mat)}")
    su, sc = np.unique(ref_mat, return_counts=True)
    mu, mc = np.unique(allm, return_counts=True)
    check(list(su) == list(mu) and list(sc) == list(mc), f"{tag}: cells per material in the pieces equal the serial mesh")
    check([list(r) for r in ranks] == [[0], [1], [2]], f"{tag}: piece i holds rank i's cells only")
    box = ref.points.max(axis=0) - ref.points.min(axis=0)
    check(abs(volume - float(np.prod(box))) <= 1e-9 * float(np.prod(box)), f"{tag}: pieces tile the box")

# Rank 0 runs the serial command's outputs on the gathered forest: the same options give the
# same files as `mesh` (run in twin directories: --render prints the first -o's name), and
# --strict the same exit code. Provenance differs on purpose: the `command:` line names
# hulk-robust-mpi and Exodus stamps the time, so those lines are left out of the comparison.
NCDUMP = shutil.which("ncdump")
PROVENANCE = re.compile(r'command: |^\s*"\d\d:\d\d:\d\d"|^\s*"\d{4}/\d\d/\d\d"')


def content(path):
    if path.endswith(".exo"):
        text = subprocess.run([NCDUMP, path], capture_output=True, text=True, check=True).stdout
        # The first line names the file. The info records hold the command line, wrapped to 80
        # characters: their count depends on its length, so they are left out whole.
        lines, in_info = [], False
        for l in text.splitlines()[1:]:
            if l.strip().startswith("num_info =") or l.strip().startswith("info_records ="):
                in_info = l.strip().startswith("info_records =") and not l.rstrip().endswith(";")
                continue
            if in_info:
                in_info = not l.rstrip().endswith(";")
                continue
            lines.append(l)
    else:
        with open(path, "rb") as f:
            data = f.read()
        if not path.endswith((".grdecl", ".mfem")):
            return data
        lines = data.decode().splitlines()
    return [l for l in lines if not PROVENANCE.search(l)]


def untimed(figures):
    return {k: v for k, v in figures.items() if "seconds" not in k}


def serial_and_mpi(tag, model, options, files, expect):
    dirs = [os.path.abspath(os.path.join(args.work, tag, side)) for side in ["serial", "mpi"]]
    model = os.path.abspath(model)  # the runs change directory
    for d in dirs:
        os.makedirs(d, exist_ok=True)
    p = subprocess.run([os.path.abspath(CLI), "mesh", model] + options, cwd=dirs[0], capture_output=True, text=True)
    check(p.returncode == expect, f"{tag}: serial exit {p.returncode}, expected {expect}")
    q = subprocess.run([MPIEXEC, "-n", "2", "--oversubscribe", os.path.abspath(MPI_CLI), "mesh", model] + options,
                       cwd=dirs[1], capture_output=True, text=True, timeout=240)
    if q.returncode != p.returncode:
        print("stderr:", q.stderr[-3000:])
    check(q.returncode == p.returncode, f"{tag}: mpirun -n 2 exit {q.returncode} equals the serial exit {p.returncode}")
    for f in files:
        if f.endswith(".exo") and not NCDUMP:
            print(f"note: ncdump missing, {f} not compared")
            continue
        a, b = (os.path.join(d, f) for d in dirs)
        same = os.path.exists(a) and os.path.exists(b) and content(a) == content(b)
        check(same, f"{tag}: {f} from 2 ranks equals the serial file")
    return p, q


paper1 = ["--strategy", "paper", "--cells", "2048", "--cycles", "1", "-q"]
p, q = serial_and_mpi("conforming", faulted,
                      paper1 + ["--conforming", "--zlib", "--strict", "-o", "x.vtu", "-o", "x.msh", "-o", "x.exo",
                                "--render", "x.png", "--plot", "p.png", "--report", "r.json"],
                      ["x.vtu", "x.msh", "x.exo", "x.png", "p.png"], expect=1)
strict = [l for l in p.stderr.splitlines() if l.startswith("--strict:")]
check(len(strict) == 1 and strict[0] in q.stderr.splitlines(), f"--strict under MPI says why it exits 1: {strict}")
sr, mr = (load(os.path.join(args.work, "conforming", d, "r.json")) for d in ["serial", "mpi"])
check(untimed(sr["conforming"]) == untimed(mr["conforming"]) and len(untimed(sr["conforming"])) > 3
      and sr["written_cells"] == mr["written_cells"] and mr["ranks"] == 2,
      f"--conforming: the report's conversion figures equal the serial ones ({sr['written_cells']} elements)")
serial_and_mpi("format", faulted, ["--strategy", "paper", "--cells", "2048", "--cycles", "0", "-q",
                                   "--no-material-sidesets", "--grdecl-keyword", "SATNUM", "--vtk-legacy", "3.0",
                                   "-o", "x.exo", "-o", "x.grdecl", "-o", "x.vtk", "-o", "x.mfem"],
               ["x.exo", "x.grdecl", "x.vtk", "x.mfem"], expect=0)
serial_and_mpi("format-strict", basin, ["--strategy", "paper", "--cells", "2048", "--cycles", "1", "--tolerance", "50",
               "--misassigned", "100", "--format", "gmsh-binary", "--strict", "-q", "-o", "x.bin"], ["x.bin"], expect=0)
# --max-memory: a limit per rank, here too small for the start grid on any rank.
p, q = serial_and_mpi("max-memory", faulted, paper1 + ["--max-memory", "1M", "-o", "x.vtu"], [], expect=2)
check("--max-memory" in q.stderr and not os.path.exists(os.path.join(args.work, "max-memory", "mpi", "x.vtu")),
      "--max-memory under MPI: refused with the option named, nothing written")

# Per cycle, each rank predicts its resident memory plus kBytesPerLeaf (256) per leaf it holds;
# rank 0, gathering, all leaves. A limit halfway between a rank's half and the whole mesh (above
# the peak resident memory of a run without it) stops the gathering run and lets --no-gather pass.
# Under the sanitizer build (CI's second stage) the resident memory grows with ASan's quarantine
# from cycle to cycle, so a limit calibrated on one run does not pin the cycle it stops at.
mm = [faulted, "--strategy", "paper", "--cells", "4096", "--cycles", "3", "-q"]
ref = os.path.join(args.work, "mm-ref.json")
sanitized = "libasan" in subprocess.run(["ldd", MPI_CLI], capture_output=True, text=True).stdout
if sanitized:
    print("note: sanitizer build, the calibrated per-rank --max-memory check is left to the normal build")
elif mpirun(2, mm + ["--no-gather", "--report", ref]) is not None and os.path.exists(ref):
    r = load(ref)
    limit = max(r["peak_rss_bytes_per_rank"]) + 256 * r["global_cells"] * 3 // 4
    p = mpirun(2, mm + ["--max-memory", str(limit), "--digest", os.path.join(args.work, "mm.json")], expect=None)
    check(p is not None and p.returncode == 2 and "cycle 3 on rank 0" in p.stderr and "--max-memory" in p.stderr,
          f"--max-memory {limit} ({r['global_cells']} cells): rank 0, gathering them all, refuses cycle 3")
    p = mpirun(2, mm + ["--max-memory", str(limit), "--no-gather", "--report", os.path.join(args.work, "mm-r.json")])
    check(p is not None and max(load(os.path.join(args.work, "mm-r.json"))["peak_cells_per_rank"]) < r["global_cells"],
          "--max-memory: the same limit holds each rank's share without the gather")

# One rank with bad input (a missing manifest) ends every rank with its error, no hang.
good = faulted
missing = os.path.join(args.work, "no-such-model.json")
cmd = [MPIEXEC, "-n", "1", MPI_CLI, "mesh", good, "--strategy", "paper", "--cells", "4096", "-q", "--digest",
       os.path.join(args.work, "mpmd-a.json"), ":", "-n", "1", MPI_CLI, "mesh", missing, "--strategy", "paper",
       "--cells", "4096", "-q", "--digest", os.path.join(args.work, "mpmd-b.json")]
try:
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    check(p.returncode != 0, f"one rank with a missing model: exit {p.returncode} (non-zero)")
    check("rank 1" in p.stderr and "no-such-model.json" in p.stderr, "the failing rank's error names the file")
    check(not os.path.exists(os.path.join(args.work, "mpmd-a.json")), "no digest from the healthy rank")
except subprocess.TimeoutExpired:
    check(False, "one rank with a missing model: the run ends instead of hanging")

# Bad options are refused on every rank with the message, before any meshing.
p = mpirun(2, [good, "--grid", "0x4x4", "--digest", os.path.join(args.work, "x.json")], expect=2)
if p is not None:
    check("--grid" in p.stderr and not os.path.exists(os.path.join(args.work, "x.json")), "a bad --grid is refused")

# A failure inside the collective part (every rank refuses a level p4est cannot hold) aborts the
# run with the message instead of leaving ranks waiting.
p = mpirun(2, [good, "--strategy", "paper", "--cells", "512", "--max-level", "19", "--digest",
               os.path.join(args.work, "y.json")], expect=None)
if p is not None:
    check(p.returncode != 0 and "p4est" in p.stderr, f"--max-level 19 under MPI: exit {p.returncode} with the reason")

finish()
