"""End to end: `hulk-robust mesh` on the bundled and generated models, read back with meshio.

Checks the cell count, total and per-material volume of the VTU/VTK files against what --report
said and against the exact solid volumes; byte-identical output for 1 and 2 threads; no partial
output file after a failed run.
"""
import json
import os
import time

from hulk_e2e import check, finish, run, setup
import meshio
import numpy as np

args = setup()
CLI = args.cli
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")


def hex_volumes(mesh):
    cells = mesh.cells_dict["hexahedron"]
    pts = mesh.points
    # Axis-aligned boxes: volume from the min/max corner of each hex.
    c = pts[cells]
    ext = c.max(axis=1) - c.min(axis=1)
    return ext[:, 0] * ext[:, 1] * ext[:, 2]


def read_back(path, report, manifest_volumes, label):
    mesh = meshio.read(path)
    check(list(mesh.cells_dict.keys()) == ["hexahedron"], f"{label}: only hexahedra")
    last = report["cycles"][-1]
    n = len(mesh.cells_dict["hexahedron"])
    check(n == last["cells"], f"{label}: {n} cells == report {last['cells']}")
    mat = np.asarray(mesh.cell_data_dict["MaterialIDs"]["hexahedron"]).ravel()
    lev = np.asarray(mesh.cell_data_dict["level"]["hexahedron"]).ravel()
    check(len(mat) == n and len(lev) == n, f"{label}: MaterialIDs and level per cell")
    vol = hex_volumes(mesh)
    box = report_box(mesh)
    check(abs(vol.sum() - box) <= 1e-9 * box, f"{label}: cells tile the box ({vol.sum():.6g} vs {box:.6g})")
    for m in last["materials"]:
        got = vol[mat == m["material"]].sum()
        check(abs(got - m["volume"]) <= 1e-9 * max(1.0, abs(m["volume"])),
              f"{label}: material {m['material']} volume {got:.9g} == report {m['volume']:.9g}")
        if m["material"] in manifest_volumes:
            exact = manifest_volumes[m["material"]]
            check(abs(m["exact_volume"] - exact) <= 1e-9 * exact, f"{label}: exact volume of {m['name']} from the manifest")
            dev = 100 * (got - exact) / exact
            check(abs(dev - m["deviation_percent"]) < 1e-6, f"{label}: deviation {dev:.4f}% recomputed")
    # Hex corner order (VTK): corner 6 is opposite corner 0, positive extent on every axis.
    cells = mesh.cells_dict["hexahedron"]
    d = mesh.points[cells[:, 6]] - mesh.points[cells[:, 0]]
    check(bool((d > 0).all()), f"{label}: VTK hex corner order (0 and 6 opposite)")
    return mesh


def report_box(mesh):
    lo, hi = mesh.points.min(axis=0), mesh.points.max(axis=0)
    return float(np.prod(hi - lo))


def manifest_volumes(path):
    with open(path) as f:
        j = json.load(f)
    vols = {}
    for i, s in enumerate(j["solids"]):
        m = s.get("material", i + 1)
        vols[m] = vols.get(m, 0.0) + s["volume"]
    return vols


# 1. The bundled example models.
for name in ["dike", "basin", "faulted"]:
    manifest = os.path.join(args.source, "data", name, "model.json")
    out = os.path.join(args.work, f"{name}.vtu")
    rep = os.path.join(args.work, f"{name}.json")
    run([CLI, "mesh", manifest, "-o", out, "-o", out[:-4] + ".vtk", "--report", rep, "--cycles", "3", "-q"])
    with open(rep) as f:
        report = json.load(f)
    vols = manifest_volumes(manifest)
    read_back(out, report, vols, f"{name}.vtu")
    read_back(out[:-4] + ".vtk", report, vols, f"{name}.vtk")

# 2. Generated models through hulk-gen, meshed from --solid options with 2 threads.
gen_dir = os.path.join(args.work, "gen_basin")
run([GEN, "basin", "--layers", "4", "--resolution", "24", "-o", gen_dir])
with open(os.path.join(gen_dir, "model.json")) as f:
    gen = json.load(f)
solid_args = []
for s in gen["solids"]:
    solid_args += ["--solid", s["name"] + "=" + ",".join(os.path.join(gen_dir, p) for p in s["files"])]
out1 = os.path.join(args.work, "gen_t1.vtu")
out2 = os.path.join(args.work, "gen_t2.vtu")
rep1 = os.path.join(args.work, "gen_t1.json")
run([CLI, "mesh", *solid_args, "-o", out1, "--report", rep1, "--threads", "1", "--cells", "4096", "-q"])
run([CLI, "mesh", *solid_args, "-o", out2, "--threads", "2", "--cells", "4096", "-q"])
with open(out1, "rb") as a, open(out2, "rb") as b:
    check(a.read() == b.read(), "byte-identical VTU for --threads 1 and 2")
with open(rep1) as f:
    read_back(out1, json.load(f), manifest_volumes(os.path.join(gen_dir, "model.json")), "generated basin")

# 2b. `mesh --digest` equals `digest` of the written file, and `compare` finds them identical.
dig1 = os.path.join(args.work, "gen_t1.digest.json")
run([CLI, "mesh", *solid_args, "-o", out1, "--digest", dig1, "--threads", "1", "--cells", "4096", "-q"])
p = run([CLI, "digest", out1])
with open(dig1) as f:
    d_mesh = json.load(f)
d_file = json.loads(p.stdout)
check(d_mesh.get("hash") == d_file.get("hash") and d_mesh.get("cells") == d_file.get("cells"),
      "mesh --digest == digest of the written VTU")
run([CLI, "compare", out1, out2])
run([CLI, "compare", dig1, out2])

# 2c. --drop-background keeps only the solids' cells; --max-cells stops before the budget.
dike = os.path.join(args.source, "data", "dike", "model.json")
full_rep = os.path.join(args.work, "dike_full.json")
drop_vtu = os.path.join(args.work, "dike_drop.vtu")
t0 = time.perf_counter()
run([CLI, "mesh", dike, "--strategy", "paper", "--cycles", "2", "--report", full_rep, "-o", os.path.join(args.work, "dike_full.vtu"), "-q"])
wall = time.perf_counter() - t0
run([CLI, "mesh", dike, "--strategy", "paper", "--cycles", "2", "--drop-background", "-o", drop_vtu, "-q"])
with open(full_rep) as f:
    full = json.load(f)
# Every phase of the run is timed, the overlap check between solids included, and together they
# fit in the command's wall time.
timing = full["timing"]
phases = ["load_repair_build", "overlap_check", "mesh", "write"]
check(all(k in timing and timing[k] >= 0 for k in phases), f"report timing has {phases}: {timing}")
check(sum(timing[k] for k in phases if k in timing) <= wall, f"the timed phases fit in the {wall:.2f} s run")
# glibc's malloc on huge pages: the CLI re-executes itself with glibc.malloc.hugetlb=1 when the
# kernel grants huge pages on request only (not under a sanitizer's allocator); HULK_HUGE_PAGES=0
# and a user's own setting of the tunable are kept; the mesh is the same either way.
try:
    with open("/sys/kernel/mm/transparent_hugepage/enabled") as f:
        thp = f.read()
except OSError:
    thp = ""
with open(CLI, "rb") as f:
    image = f.read()
# gcc links the sanitizer runtime dynamically: its entry symbols are what the binary holds.
sanitized = any(s in image for s in (b"__asan_init", b"__tsan_init", b"__msan_init"))
state = full.get("malloc_huge_pages", "")
if "[madvise]" in thp and not sanitized:
    check(state == "on", f"malloc huge pages on under THP madvise: {state}")
elif sanitized:
    check(state == "unavailable", f"no huge-page tunable under a sanitizer: {state}")
else:
    check(state in ("not needed (kernel mode is not madvise)", "unavailable"), f"huge pages: {state}")
off_vtu = os.path.join(args.work, "dike_off.vtu")
for var, val in [("HULK_HUGE_PAGES", "0"), ("GLIBC_TUNABLES", "glibc.malloc.hugetlb=0")]:
    off_rep = os.path.join(args.work, "dike_off.json")
    run([CLI, "mesh", dike, "--strategy", "paper", "--cycles", "2", "--report", off_rep, "-o", off_vtu, "-q"],
        env=dict(os.environ, **{var: val}))
    with open(off_rep) as f:
        off_state = json.load(f).get("malloc_huge_pages", "")
    want_off = not (sanitized and var == "GLIBC_TUNABLES")  # a sanitizer build ignores glibc's tunables
    check(off_state.startswith("off") if want_off else off_state == "unavailable", f"{var}={val}: huge pages {off_state}")
    with open(off_vtu, "rb") as a, open(os.path.join(args.work, "dike_full.vtu"), "rb") as b:
        check(a.read() == b.read(), f"{var}={val}: the same VTU as with huge pages")
dike_cells = [m for m in full["cycles"][-1]["materials"] if m["material"] == 1][0]["cells"]
dm = meshio.read(drop_vtu)
dmat = np.asarray(dm.cell_data_dict["MaterialIDs"]["hexahedron"]).ravel()
check(len(dmat) == dike_cells and bool((dmat == 1).all()), f"--drop-background: {dike_cells} dike cells only")
# The start grid itself must fit (a start grid above --max-cells is refused before work).
budget = max(full["cycles"][0]["cells"], full["cycles"][1]["cells"]) + 1
check(full["cycles"][2]["cells"] > budget, "the paper's cycle 2 would exceed the budget")
cap_rep = os.path.join(args.work, "dike_cap.json")
run([CLI, "mesh", dike, "--strategy", "paper", "--cycles", "4", "--max-cells", str(budget), "--report", cap_rep,
     "-o", os.path.join(args.work, "dike_cap.vtu"), "-q"])
with open(cap_rep) as f:
    cap = json.load(f)
check(cap["stop_reason"] == "max-cells" and cap["written_cells"] <= budget, "--max-cells stops within the budget")
# adaptive spends the budget (largest errors first) instead of stopping before it, never above it
run([CLI, "mesh", dike, "--cycles", "4", "--max-cells", str(budget), "--report", cap_rep,
     "-o", os.path.join(args.work, "dike_cap.vtu"), "-q"])
with open(cap_rep) as f:
    cap = json.load(f)
check(cap["written_cells"] <= budget, f"adaptive stays within --max-cells ({cap['written_cells']} <= {budget})")

# 3. Every simulator format from one run (the cycles run once), read back independently.
multi = os.path.join(args.work, "multi")
os.makedirs(multi)
outs = {ext: os.path.join(multi, "dike" + ext) for ext in [".vtu", ".exo", ".uge", ".msh", ".mesh"]}
outs["tough"] = os.path.join(multi, "MESH")
rep = os.path.join(multi, "report.json")
cmd = [CLI, "mesh", os.path.join(args.source, "data", "dike", "model.json"), "--cycles", "2", "--report", rep, "-q"]
for o in outs.values():
    cmd += ["-o", o]
run(cmd)
with open(rep) as f:
    cells = json.load(f)["cycles"][-1]["cells"]
exo = meshio.read(outs[".exo"])
check(sum(len(c.data) for c in exo.cells) == cells, f"Exodus via meshio: {cells} hexes")
msh = meshio.read(outs[".msh"])
check(len(msh.cells_dict["hexahedron"]) == cells, "Gmsh 4.1 via meshio: all hexes")
with open(outs[".uge"]) as f:
    head = f.readline().split()
check(head[0] == "CELLS" and int(head[1]) == cells, "PFLOTRAN .uge CELLS count")
with open(outs["tough"]) as f:
    eleme = [l for l in f.read().split("CONNE")[0].splitlines()[1:] if l.strip()]
check(len(eleme) == cells, "TOUGH MESH: one ELEME record per cell")
with open(outs[".mesh"]) as f:
    text = f.read()
check(text.startswith("MFEM mesh v1.1") and "vertex_parents" in text, "MFEM v1.1 with vertex_parents")
# GRDECL needs a plain structured grid: uniform strategy with zero cycles.
grd = os.path.join(multi, "basin.grdecl")
run([CLI, "mesh", os.path.join(args.source, "data", "basin", "model.json"), "--strategy", "uniform",
     "--cycles", "0", "--grid", "16x12x8", "--initial-refinement", "0", "-o", grd, "-q"])
with open(grd) as f:
    g = f.read()
check("SPECGRID" in g and "16 12 8" in g and "SATNUM" in g, "GRDECL with SPECGRID 16 12 8 and SATNUM")
# An adaptive mesh cannot be GRDECL: clear refusal, exit 1, nothing written.
bad_grd = os.path.join(multi, "adaptive.grdecl")
p = run([CLI, "mesh", os.path.join(args.source, "data", "basin", "model.json"), "--strategy", "paper", "--cycles", "1", "-o", bad_grd, "-q"], expect=1)
check(not os.path.exists(bad_grd), "no GRDECL file for an adaptive mesh")

# 3b. The repair pre-pass: an inverted dike with a small hole is repaired (one summary line)
# and meshes exactly like the clean one; a large hole is refused with exit 1 and no output.
import struct
with open(os.path.join(args.source, "data", "dike", "dike.stl"), "rb") as f:
    raw = f.read()
n = struct.unpack("<I", raw[80:84])[0]
recs = [raw[84 + 50 * i: 134 + 50 * i] for i in range(n)]

def write_variant(path, drop, invert):
    out = []
    for i, r in enumerate(recs):
        if i in drop:
            continue
        v = struct.unpack("<12f", r[:48])
        if invert:
            v = v[:6] + v[9:12] + v[6:9]
        out.append(struct.pack("<12f", *v) + b"\0\0")
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(out)) + b"".join(out))

inverted = os.path.join(args.work, "dike_inverted.stl")
write_variant(inverted, {100}, True)
clean_vtu = os.path.join(args.work, "dike_clean.vtu")
fixed_vtu = os.path.join(args.work, "dike_fixed.vtu")
run([CLI, "mesh", "--solid", "dike=" + os.path.join(args.source, "data", "dike", "dike.stl"),
     "--box", "0,0,-4000,4000,4000,0", "--cycles", "2", "-o", clean_vtu, "-q"])
p = run([CLI, "mesh", "--solid", "dike=" + inverted, "--box", "0,0,-4000,4000,4000,0", "--cycles", "2",
         "-o", fixed_vtu])
check("repaired solid 'dike'" in p.stderr and "inverted 1 shell" in p.stderr and "closed 1 hole" in p.stderr,
      "mesh prints the repair summary line")
run([CLI, "compare", clean_vtu, fixed_vtu])  # exit 0: identical meshes
holed = os.path.join(args.work, "dike_holed.stl")
write_variant(holed, set(range(0, 400)), False)
never = os.path.join(args.work, "never_holed.vtu")
p = run([CLI, "mesh", "--solid", "dike=" + holed, "-o", never, "-q"], expect=1)
check("dike" in p.stderr and "hole" in p.stderr and not os.path.exists(never),
      "a solid that cannot be closed is refused, named, and nothing is written")
p = run([CLI, "mesh", "--solid", "dike=" + inverted, "--no-repair", "-o", never, "-q"], expect=1)
check("boundary edges" in p.stderr and not os.path.exists(never), "--no-repair refuses an open solid")

# 4. A failed run leaves no output file (and no temporary file).
bad = os.path.join(args.work, "broken.stl")
with open(bad, "wb") as f:
    f.write(b"\0" * 80 + (10).to_bytes(4, "little") + b"\0" * 30)
out_bad = os.path.join(args.work, "never.vtu")
run([CLI, "mesh", "--solid", bad, "-o", out_bad, "-q"], expect=2)
leftovers = [p for p in os.listdir(args.work) if p.startswith("never")]
check(leftovers == [], f"no partial output after a failed run ({leftovers})")

finish()
