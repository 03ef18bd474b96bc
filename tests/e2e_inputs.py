"""End to end: surface formats and whole-model files through the CLI.

hulk-gen writes a basin as STL + model.json, as GOCAD .ts + model_ts.json and as one GOCAD .ml;
meshio (an independent writer) converts the STLs to OFF, OBJ and PLY. Meshing every form of the
model must give the mesh of the STL manifest (`compare` exit 0). `check model.ml` passes and a
broken .ml is refused with file and line (exit 2); `--priority` reorders the materials. With
../shared/realdata present, RINGMesh's A1 and A4 meshed from their .ml equal the meshes of the
independently converted region STLs.
"""
import json
import os

from hulk_e2e import check, finish, run, setup
import meshio

args = setup()
CLI = args.cli
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")
W = args.work
COARSE = ["--cells", "4096", "--cycles", "2", "-q"]


def path(*names):
    return os.path.join(W, *names)


run([GEN, "basin", "--layers", "3", "--resolution", "12", "--gocad", "-o", path("basin")])
names = [s["name"] for s in json.load(open(path("basin", "model.json")))["solids"]]
run([CLI, "mesh", path("basin", "model.json"), "-o", path("stl.vtu")] + COARSE)

run([CLI, "mesh", path("basin", "model.ml"), "-o", path("ml.vtu")] + COARSE)
run([CLI, "compare", path("stl.vtu"), path("ml.vtu")])
run([CLI, "mesh", path("basin", "model_ts.json"), "-o", path("ts.vtu")] + COARSE)
run([CLI, "compare", path("stl.vtu"), path("ts.vtu")])
fields = meshio.read(path("ml.vtu")).field_data
check(all(n in fields for n in names), f"ml.vtu names its materials after the regions {names}")

# OFF, OBJ and PLY written by meshio from the STLs, given as --solid and as a directory.
for ext in ["off", "obj", "ply"]:
    os.makedirs(path(ext), exist_ok=True)
    solids = []
    for n in names:
        m = meshio.read(path("basin", n + ".stl"))
        out = path(ext, f"{n}.{ext}")
        meshio.write(out, meshio.Mesh(m.points, [("triangle", m.cells_dict["triangle"])]))
        solids += ["--solid", f"{n}={out}"]
    run([CLI, "mesh"] + solids + ["--box", ",".join(map(str, json.load(open(path("basin", "model.json")))["box"])),
                                  "-o", path(ext + ".vtu")] + COARSE)
    run([CLI, "compare", path("stl.vtu"), path(ext + ".vtu")])
    run([CLI, "mesh", path(ext), "-o", path(ext + "_dir.vtu")] + COARSE)
    run([CLI, "compare", path("stl.vtu"), path(ext + "_dir.vtu")])
    run([CLI, "check", path(ext, f"{names[0]}.{ext}")])

# check on the .ml: every region valid; JSON lists them with their names.
p = run([CLI, "check", path("basin", "model.ml")])
check("result: all solids valid" in p.stdout, "check model.ml: all solids valid")
j = json.loads(run([CLI, "check", path("basin", "model.ml"), "--json"]).stdout)
check([s["name"] for s in j["solids"]] == names, "check --json: one solid per region, in file order")
check(any("Universe" in n for n in j["notes"]), "check --json: the Universe left out is noted")

# --priority: the named region first (material 1), the others after it in file order.
run([CLI, "mesh", path("basin", "model.ml"), "--priority", names[2], "-o", path("prio.vtu")] + COARSE)
f = meshio.read(path("prio.vtu")).field_data
check(int(f[names[2]][0]) == 1 and int(f[names[0]][0]) == 2, "--priority: named region gets material 1")
run([CLI, "compare", path("stl.vtu"), path("prio.vtu")], expect=1)
p = run([CLI, "mesh", path("basin", "model.ml"), "--priority", "granite", "-o", path("x.vtu")] + COARSE, expect=2)
check("no solid named 'granite'" in p.stderr, "--priority: unknown name refused with the names there are")

# A broken .ml: a region naming a part that does not exist.
text = open(path("basin", "model.ml")).read().replace("  +1 0\n", "  +1 -77 0\n", 1)
open(path("bad.ml"), "w").write(text)
p = run([CLI, "check", path("bad.ml")], expect=2)
check("bad.ml:" in p.stderr and "TFACE 77" in p.stderr, "check bad.ml: file, line and the unknown TFACE")
p = run([CLI, "mesh", path("bad.ml"), "-o", path("bad.vtu")], expect=2)
check(not os.path.exists(path("bad.vtu")), "mesh bad.ml: nothing written")

# RINGMesh models: the .ml against the converter's STLs, meshed.
real = os.path.join(args.source, "..", "shared", "realdata")
if os.path.isdir(real):
    for d, ml in [("ring_A1", "modelA1.ml"), ("ring_A4", "modelA4.ml")]:
        regions = []
        for line in open(os.path.join(real, d, ml)):
            if line.strip() == "END":
                break
            if line.startswith("REGION ") and line.split()[2] != "Universe":
                regions.append(line.split()[2])
        solids = []
        for region in regions:
            stl = [f for f in os.listdir(os.path.join(real, d)) if f.endswith("_" + region + ".stl")]
            check(len(stl) == 1, f"{d}: one STL for region {region}")
            solids += ["--solid", f"{region}={os.path.join(real, d, stl[0])}"]
        run([CLI, "mesh", os.path.join(real, d, ml), "-o", path(d + "_ml.vtu"), "--cells", "2048", "--cycles", "1", "-q"])
        run([CLI, "mesh"] + solids + ["-o", path(d + "_stl.vtu"), "--cells", "2048", "--cycles", "1", "-q"])
        run([CLI, "compare", path(d + "_ml.vtu"), path(d + "_stl.vtu")])
else:
    print("skip: no", real)

finish()
