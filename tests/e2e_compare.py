"""End to end: `hulk-robust compare` and `digest` on CLI-made meshes and meshio rewrites.

A mesh from `hulk-robust mesh` is rewritten by meshio with shuffled cells, renumbered points and
float32 points: `digest` must be identical and `compare` exit 0. VTK vs VTU of one run: identical.
One cell's material changed by numpy: exit 1, exactly that cell and volume. Unreadable: exit 2.
The stored reference digest tests/reference/basin3.json is reproduced through the CLI
(hulk-gen + mesh + compare against the digest), as a user checking another build would.
"""
import json
import os

from hulk_e2e import check, finish, run, setup
import meshio
import numpy as np

args = setup()
CLI = args.cli
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")
W = args.work


def path(name):
    return os.path.join(W, name)


ref = json.load(open(os.path.join(args.source, "tests", "reference", "basin3.json")))
spec, opt = ref["model"], ref["mesh"]
run([GEN, spec["kind"], "--layers", str(spec["layers"]), "--resolution", str(spec["resolution"]), "-o", path("basin")])
run([CLI, "mesh", path("basin/model.json"), "--strategy", opt["strategy"], "--cells", str(opt["cells"]), "--initial-refinement",
     str(opt["initial_refinement"]), "--cycles", str(opt["cycles"]), "-o", path("a.vtu"), "-o", path("a.vtk"), "-q"])
# The stored reference digest, reproduced through the command line.
run([CLI, "compare", os.path.join(args.source, "tests", "reference", "basin3.json"), path("a.vtu")])

# meshio rewrite: shuffled cells, renumbered points, rotated corner numbering kept valid.
m = meshio.read(path("a.vtu"))
h = m.cells_dict["hexahedron"]
mat = np.asarray(m.cell_data_dict["MaterialIDs"]["hexahedron"])
rng = np.random.default_rng(2)
perm = rng.permutation(len(h))
pp = rng.permutation(len(m.points))
inv = np.empty_like(pp)
inv[pp] = np.arange(len(pp))
hh = inv[h[perm]]
meshio.write(path("shuffled.vtu"), meshio.Mesh(m.points[pp], [("hexahedron", hh)],
                                               cell_data={"MaterialIDs": [mat[perm]]}))
meshio.write(path("single.vtu"), meshio.Mesh(m.points[pp].astype(np.float32), [("hexahedron", hh)],
                                             cell_data={"material": [mat[perm].astype(np.int32)]}))
d = {}
for f in ["a.vtu", "a.vtk", "shuffled.vtu", "single.vtu"]:
    d[f] = json.loads(run([CLI, "digest", path(f)]).stdout)
check(d["a.vtu"] == d["a.vtk"], "digest: VTU == VTK")
check(d["a.vtu"] == d["shuffled.vtu"], "digest: ours == meshio rewrite with shuffled cells")
check(d["a.vtu"]["hash"] == d["single.vtu"]["hash"], "digest hash: float32 rewrite (lattice key) == ours")
check(d["a.vtu"]["cells"] == len(h), "digest: cell count")
# Per-material volume against numpy on the meshio-read cells.
p = m.points[h]
vol = np.prod(p.max(axis=1) - p.min(axis=1), axis=1)
for e in d["a.vtu"]["materials"]:
    got = float(vol[mat == e["material"]].sum())
    check(abs(got - e["volume"]) <= 1e-9 * got, f"digest: material {e['material']} volume {e['volume']:.9g} == numpy {got:.9g}")

run([CLI, "compare", path("a.vtu"), path("a.vtk")])
run([CLI, "compare", path("a.vtu"), path("shuffled.vtu")])
# Points rounded to float32: the generated models sit on a float32 lattice, so use an odd box.
run([CLI, "mesh", path("basin/model.json"), "--strategy", opt["strategy"], "--cells", str(opt["cells"]), "--cycles", "1",
     "--box", "0.1,0.3,-2000.7,4000.3,3000.1,0.9", "-o", path("odd.vtu"), "-q"])
o = meshio.read(path("odd.vtu"))
p32 = o.points.astype(np.float32)
check(bool((p32.astype(np.float64) != o.points).any()), "odd box: float32 rounding changes points")
meshio.write(path("odd32.vtu"), meshio.Mesh(p32, [("hexahedron", o.cells_dict["hexahedron"])],
                                            cell_data={"MaterialIDs": [o.cell_data_dict["MaterialIDs"]["hexahedron"]]}))
j = json.loads(run([CLI, "compare", path("odd.vtu"), path("odd32.vtu"), "--json"]).stdout)
check(j["mode"] == "lattice-tolerant" and j["identical"], f"float32 rewrite matched in lattice-tolerant mode ({j['mode']})")
check(json.loads(run([CLI, "digest", path("odd.vtu")]).stdout)["hash"] ==
      json.loads(run([CLI, "digest", path("odd32.vtu")]).stdout)["hash"], "digest hash: float32 rewrite of the odd box")
run([CLI, "compare", path("odd.vtu"), path("odd32.vtu"), "--exact"], expect=1)

# One cell's material changed in the rewritten file.
k = int(len(h) // 2)
mat2 = mat[perm].copy()
mat2[k] = 99
meshio.write(path("changed.vtu"), meshio.Mesh(m.points[pp], [("hexahedron", hh)], cell_data={"MaterialIDs": [mat2]}))
j = json.loads(run([CLI, "compare", path("a.vtu"), path("changed.vtu"), "--json"], expect=1).stdout)
pk = m.points[pp][hh[k]]
box = list(pk.min(axis=0)) + list(pk.max(axis=0))
vk = float(np.prod(pk.max(axis=0) - pk.min(axis=0)))
check(j["material_changed"]["cells"] == 1, "changed: one cell")
check(len(j["material_pairs"]) == 1 and j["material_pairs"][0]["a"] == int(mat2[k] * 0 + mat[perm][k])
      and j["material_pairs"][0]["b"] == 99, "changed: the material pair")
check(abs(j["material_pairs"][0]["volume"] - vk) <= 1e-9 * vk, "changed: the cell's volume")
check(j["difference_box"] == box, "changed: the difference box is that cell")
run([CLI, "compare", os.path.join(args.source, "tests", "reference", "basin3.json"), path("changed.vtu")], expect=1)

# Different refinement of the same model: covering analysis, no material volume without cause.
run([CLI, "mesh", path("basin/model.json"), "--strategy", opt["strategy"], "--cells", str(opt["cells"]), "--cycles", str(opt["cycles"] + 1),
     "-o", path("finer.vtu"), "-q"])
j = json.loads(run([CLI, "compare", path("a.vtu"), path("finer.vtu"), "--json"], expect=1).stdout)
check(j["coverage"] == "full" and j["size"]["max_level_difference"] >= 1, "finer: level difference reported")
check(j["only_in_a"]["volume_not_in_b"] == 0 and j["only_in_b"]["volume_not_in_a"] == 0, "finer: same region covered")

# Unreadable inputs.
open(path("junk.vtu"), "w").write("<VTKFile")
run([CLI, "compare", path("junk.vtu"), path("a.vtu")], expect=2)
run([CLI, "compare", path("a.vtu"), path("missing.vtk")], expect=2)
run([CLI, "digest", path("junk.vtu")], expect=2)

finish()
