"""End to end: accuracy targets, warnings and --strict on a model with a layer thinner than the
background cells, read back with meshio (volumes per material against the exact solids)."""
import json
import os

from hulk_e2e import check, finish, run, setup
import meshio
import numpy as np

args = setup()
CLI = args.cli


def write_hex_stl(path, name, lo, hi, z_bottom, z_top):
    """Closed hexahedron over [lo, hi] in x and y, bottom z = z_bottom(x), top z = z_top(x):
    12 outward triangles, ASCII STL."""
    p = []
    for k in range(8):
        x, y = (hi[0] if k & 1 else lo[0]), (hi[1] if k & 2 else lo[1])
        p.append((x, y, z_top(x) if k & 4 else z_bottom(x)))
    quads = [(0, 4, 6, 2), (1, 3, 7, 5), (0, 1, 5, 4), (2, 6, 7, 3), (0, 2, 3, 1), (4, 5, 7, 6)]
    with open(path, "w") as f:
        f.write(f"solid {name}\n")
        for q in quads:
            for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
                f.write(" facet normal 0 0 0\n  outer loop\n")
                for i in t:
                    f.write("   vertex %r %r %r\n" % p[i])
                f.write("  endloop\n endfacet\n")
        f.write(f"endsolid {name}\n")


# 40 x 40 x 10 box, a layer 0.25 thick (below the 0.31 background cells, a fifth of the roots),
# gently dipping so that its interfaces cut the lattice at every depth.
THICK = 0.25
base = lambda x: 4.5 + x / 64.0  # exact in binary
layers = {"lower": (lambda x: 0.0, base), "thin": (base, lambda x: base(x) + THICK),
          "upper": (lambda x: base(x) + THICK, lambda x: 10.0)}
solid_args, exact = [], {}
for name, (zb, zt) in layers.items():
    path = os.path.join(args.work, name + ".stl")
    write_hex_stl(path, name, (0.0, 0.0), (40.0, 40.0), zb, zt)
    solid_args += ["--solid", f"{name}={path}"]
    exact[name] = 40.0 * 40.0 * ((zt(0.0) + zt(40.0)) / 2 - (zb(0.0) + zb(40.0)) / 2)


def material_volumes(vtu):
    m = meshio.read(vtu)
    cells = m.cells_dict["hexahedron"]
    d = m.points[cells[:, 6]] - m.points[cells[:, 0]]
    vol = np.abs(d[:, 0] * d[:, 1] * d[:, 2])
    mat = np.asarray(m.cell_data_dict["MaterialIDs"]["hexahedron"]).ravel()
    return {mid: float(vol[mat == mid].sum()) for mid in np.unique(mat)}, len(cells)


# 1. Default (adaptive): both targets reached within the default budget, no warning, --strict exit 0.
out = os.path.join(args.work, "thin.vtu")
rep = os.path.join(args.work, "thin.json")
p = run([CLI, "mesh", *solid_args, "-o", out, "--report", rep, "--strict", "--threads", "2"])
with open(rep) as f:
    r = json.load(f)
check(r["strategy"] == "adaptive" and r["stop_reason"] == "targets met", f"adaptive stops on its targets ({r['stop_reason']})")
check(r["warnings"] == [] and "warning:" not in p.stderr, "no warnings")
check("auto grid" in p.stdout and "thinnest formation 'thin'" in p.stdout, "the automatic grid says what it chose and why")
vols, ncells = material_volumes(out)
for mid, name in enumerate(layers, start=1):
    dev = 100 * (vols.get(mid, 0.0) - exact[name]) / exact[name]
    check(abs(dev) <= 1.0, f"{name}: meshed volume (meshio) within 1% of exact ({dev:+.3f}%)")
last = r["cycles"][-1]
for m in last["materials"]:
    if m["name"] in exact:
        check(m["misassigned_percent"] <= 10, f"{m['name']}: misassigned {m['misassigned_percent']:.3f}% <= 10%")
check(ncells <= 2_000_000, f"within the default budget ({ncells} cells)")

# 2. A budget that cannot resolve the thin layer: named on stderr with what limited it;
#    exit 0 without --strict, 1 with it.
small = ["--max-cells", "3000", "--cells", "1000"]
p = run([CLI, "mesh", *solid_args, "-o", os.path.join(args.work, "small.vtu"), "--report", rep, *small])
with open(rep) as f:
    r = json.load(f)
warn = [w for w in p.stderr.splitlines() if w.startswith("warning:")]
check(any("'thin'" in w and "cell budget" in w and "--max-cells" in w for w in warn),
      "the unresolved thin layer is named with the budget that limited it")
check(len(r["warnings"]) == len(warn) and r["stop_reason"] == "max-cells", "report holds the same warnings")
run([CLI, "mesh", *solid_args, "-o", os.path.join(args.work, "small.vtu"), *small, "--strict", "-q"], expect=1)

# 3. paper has no targets: its warnings say so and point to adaptive.
p = run([CLI, "mesh", *solid_args, "-o", os.path.join(args.work, "paper.vtu"), "--strategy", "paper", "-q"])
warn = [w for w in p.stderr.splitlines() if w.startswith("warning:")]
check(any("'thin'" in w and "--strategy adaptive" in w for w in warn), "paper misses the thin layer and says so")

# 4. The generator's geology models (thin layers, a pinch-out, a fault wedge; UTM coordinates,
#    10:1 box, multi-part). Within a test-sized budget adaptive either meets both targets or
#    names exactly the formations it could not, with what limited it; its meshed volumes (meshio)
#    are the report's.
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")


def out_of_target(materials):
    return {m["name"] for m in materials if m["exact_volume"] and (
        abs(m["deviation_percent"]) > 1 or m["misassigned_percent"] > 10 or m["cells"] == 0)}


for kind in ("thin", "pinchout", "wedge"):
    d = os.path.join(args.work, kind)
    run([GEN, kind, "-o", d])
    out = os.path.join(args.work, kind + ".vtu")
    p = run([CLI, "mesh", os.path.join(d, "model.json"), "-o", out, "--report", rep, "--max-cells", "60000",
             "--threads", "2", "-q"])
    with open(rep) as f:
        r = json.load(f)
    mats = r["cycles"][-1]["materials"]
    warned = {w.split("'")[1] for w in r["warnings"]}
    check(warned == out_of_target(mats), f"{kind}: stopped by {r['stop_reason']}, warnings name exactly the "
          f"formations out of target ({len(warned)} of {len(mats)})")
    check(all("limited by" in w for w in r["warnings"]), f"{kind}: every warning says what limited it")
    vols, ncells = material_volumes(out)
    check(ncells <= 60000, f"{kind}: within --max-cells ({ncells})")
    check(all(abs(vols.get(m["material"], 0.0) - m["volume"]) <= 1e-6 * m["volume"] for m in mats if m["volume"]),
          f"{kind}: meshio volumes = report volumes")

# 5. Optional: a real faulted model (../shared/realdata, skipped when absent). Whatever the budget
#    allows, the warnings name exactly the formations out of target, and the meshed volumes
#    (meshio) match the report; exact volumes from the STL files by the divergence theorem.
ring = os.path.join(os.path.dirname(os.path.abspath(args.source)), "shared", "realdata", "ring_A2")
if os.path.isdir(ring):
    files = sorted(f for f in os.listdir(ring) if f.startswith("region_") and f.endswith(".stl"))
    real_args = []
    for f in files:
        real_args += ["--solid", f[:-4] + "=" + os.path.join(ring, f)]
    out = os.path.join(args.work, "ring.vtu")
    p = run([CLI, "mesh", *real_args, "-o", out, "--report", rep, "--max-cells", "100000", "--threads", "2", "-q"])
    with open(rep) as f:
        r = json.load(f)
    vols, ncells = material_volumes(out)
    check(ncells <= 100000, f"ring_A2: within --max-cells ({ncells})")
    for mid, f in enumerate(files, start=1):
        tri = np.fromfile(os.path.join(ring, f), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                          offset=84)["v"].astype(np.float64)
        exact_v = float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6)
        m = [x for x in r["cycles"][-1]["materials"] if x["material"] == mid][0]
        dev = 100 * (vols.get(mid, 0.0) - exact_v) / exact_v
        check(abs(dev - m["deviation_percent"]) < 1e-3, f"ring_A2 {f[:-4]}: meshio deviation {dev:+.3f}% = report")
    warned = {w.split("'")[1] for w in r["warnings"]}
    check(warned == out_of_target(r["cycles"][-1]["materials"]), f"ring_A2: warnings name exactly the formations out of target ({sorted(warned)})")
    # At the defaults, each real model reaches both default targets within the default budget:
    # its regions tile the box, so the float32 gaps they leave are no background formation.
    for model in ("ring_A1", "ring_A2", "ring_A4"):
        d = os.path.join(os.path.dirname(ring), model)
        model_args = []
        for f in sorted(f for f in os.listdir(d) if f.startswith("region_") and f.endswith(".stl")):
            model_args += ["--solid", f[:-4] + "=" + os.path.join(d, f)]
        p = run([CLI, "mesh", *model_args, "-o", os.path.join(args.work, model + ".vtu"), "--report", rep,
                 "--threads", "2", "--strict", "-q"])
        with open(rep) as f:
            r = json.load(f)
        mats = r["cycles"][-1]["materials"]
        check(r["stop_reason"] == "targets met" and r["warnings"] == [] and p.returncode == 0,
              f"{model}: default targets met, no warning, --strict exit 0 ({r['stop_reason']}, "
              f"{r['cycles'][-1]['cells']} cells)")
        check(all(m["material"] != 0 or not m["exact_volume"] for m in mats),
              f"{model}: no background formation with a target (the regions tile the box)")
else:
    print("skip ring_A2: ../shared/realdata absent")

finish()
