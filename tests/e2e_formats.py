"""End to end: one material numbering in every format, meshio round trips, early output checks.

1. The bundled faulted model in a box that reaches 500 m above the layers (so background cells,
   material 0, exist) is written once to every format. Each file is read back by a reader that
   is not ours (meshio, netCDF4 for Exodus) or by a parser written here from the format's
   documentation, and every cell is matched to a VTU cell by its centre: the ids must agree cell
   by cell, using for the formats that need positive ids only the mapping the file itself
   states in its comments.
2. meshio round trip: every format meshio reads (VTU, VTK, Exodus, Gmsh) is read by meshio,
   written by meshio as VTU, and `hulk-robust compare` finds it identical to our VTU.
3. Bad outputs fail before any cycle runs, with the output named; a writer failing at the end
   leaves the other outputs written and says which one failed.
"""
import os
import re
import stat
import subprocess
import time

from hulk_e2e import check, finish, run, setup
import meshio
import netCDF4
import numpy as np

args = setup()
CLI = args.cli
W = args.work
MODEL = os.path.join(args.source, "data", "faulted", "model.json")
BOX = "0,0,-2000,4000,3000,500"
MOVED = re.compile(r"material (-?\d+) \(([^)]*)\) -> (\d+)")


def moved_ids(text):
    """number written -> material id, from the file's own comment ("material 0 (x) -> 6")."""
    return {int(to): int(mid) for mid, _, to in MOVED.findall(text)}


class Reference:
    """The VTU cells on their finest lattice: a point finds the cell that contains it."""

    def __init__(self, path):
        m = meshio.read(path)
        hexes = m.cells_dict["hexahedron"]
        corners = m.points[hexes]
        self.lo_c, self.hi_c = corners.min(axis=1), corners.max(axis=1)
        self.mat = np.asarray(m.cell_data_dict["MaterialIDs"]["hexahedron"]).ravel()
        self.names = {name: int(np.ravel(v)[0]) for name, v in m.field_data.items()}
        self.lo, self.hi = self.lo_c.min(axis=0), self.hi_c.max(axis=0)
        self.h = (self.hi_c - self.lo_c).min(axis=0)
        n = np.rint((self.hi - self.lo) / self.h).astype(int)
        self.grid = np.full(n, -1, dtype=np.int64)
        a = np.rint((self.lo_c - self.lo) / self.h).astype(int)
        b = np.rint((self.hi_c - self.lo) / self.h).astype(int)
        for c in range(len(hexes)):
            self.grid[a[c, 0]:b[c, 0], a[c, 1]:b[c, 1], a[c, 2]:b[c, 2]] = c
        self.n = len(hexes)

    def locate(self, centres):
        ijk = np.floor((np.asarray(centres) - self.lo) / self.h).astype(int)
        ijk = np.clip(ijk, 0, np.array(self.grid.shape) - 1)
        return self.grid[ijk[:, 0], ijk[:, 1], ijk[:, 2]]

    def agree(self, label, centres, ids):
        """Every cell of the format lands in a distinct reference cell with the same id."""
        cell = self.locate(centres)
        ids = np.asarray(ids).astype(np.int64)
        check(len(ids) == self.n, f"{label}: {len(ids)} cells == {self.n}")
        check(len(np.unique(cell)) == self.n and bool((cell >= 0).all()), f"{label}: one cell per VTU cell by centre")
        bad = int((self.mat[cell] != ids).sum())
        check(bad == 0, f"{label}: material id of every cell equals the VTU's ({bad} differ)")


def hex_centres(points, hexes):
    return np.asarray(points)[np.asarray(hexes)].mean(axis=1)


def read_exodus(path):
    """netCDF4: coordinates, each block's connectivity, block id (eb_prop1) and the material variable."""
    with netCDF4.Dataset(path) as d:
        pts = np.stack([d.variables[v][:] for v in ("coordx", "coordy", "coordz")], axis=1)
        block_ids = np.asarray(d.variables["eb_prop1"][:])
        centres, ids, var = [], [], []
        for b, bid in enumerate(block_ids):
            conn = np.asarray(d.variables[f"connect{b + 1}"][:]) - 1
            centres.append(hex_centres(pts, conn))
            ids.append(np.full(len(conn), int(bid)))
            var.append(np.asarray(d.variables[f"vals_elem_var1eb{b + 1}"][0]))
        return np.concatenate(centres), np.concatenate(ids), np.concatenate(var)


def read_mfem(path):
    with open(path) as f:
        text = f.read()
    lines = text.splitlines()
    attr_of = {}
    for l in lines:
        m = re.match(r"# attribute (\d+) = material (-?\d+) ", l)
        if m:
            attr_of[int(m.group(1))] = int(m.group(2))
    e = lines.index("elements")
    ne = int(lines[e + 1])
    elems = [list(map(int, l.split())) for l in lines[e + 2:e + 2 + ne]]
    v = lines.index("vertices")
    nv = int(lines[v + 1])
    pts = np.array([list(map(float, l.split())) for l in lines[v + 3:v + 3 + nv]])
    attrs = np.array([el[0] for el in elems])
    return hex_centres(pts, [el[2:10] for el in elems]), np.array([attr_of[a] for a in attrs]), attr_of


def read_tough(path):
    with open(path) as f:
        lines = f.read().split("\nCONNE")[0].splitlines()
    head, recs = lines[0], [l for l in lines[1:] if l.strip()]
    moved = moved_ids(head)
    centres = np.array([[float(r[50:60]), float(r[60:70]), float(r[70:80])] for r in recs])
    numbers = np.array([int(r[15:20]) for r in recs])
    return head, centres, np.array([moved.get(n, n) for n in numbers])


def read_pflotran(uge, mat_file):
    with open(uge) as f:
        n = int(f.readline().split()[1])
        cells = np.array([list(map(float, f.readline().split())) for _ in range(n)])
    mats = np.loadtxt(mat_file, dtype=np.int64).reshape(-1, 2)
    check(bool((mats[:, 0] == cells[:, 0]).all()), "PFLOTRAN: material file lists the .uge cell ids in order")
    return cells[:, 1:4], mats[:, 1]


def read_dealii(path):
    with open(path) as f:
        lines = [l for l in f.read().splitlines() if not l.startswith("#")]
    rec = {l.split()[0]: l.split()[1:] for l in lines if l.split()[0] in ("box", "roots", "leaves", "balance")}
    box = np.array(list(map(float, rec["box"])))
    lo, hi = box[:3], box[3:]
    roots = np.array(list(map(int, rec["roots"])))
    start = lines.index(f"leaves {rec['leaves'][0]}") + 1
    leaves = np.array([list(map(int, l.split())) for l in lines[start:start + int(rec["leaves"][0])]])
    h = (hi - lo) / (roots[None, :] * (2.0 ** leaves[:, :1]))
    return lo + (leaves[:, 1:4] + 0.5) * h, leaves[:, 4], rec["balance"][0]


# 1. Every format from one run.
os.makedirs(os.path.join(W, "all"))
out = {k: os.path.join(W, "all", "faulted" + k) for k in [".vtu", ".vtk", ".exo", ".uge", ".msh", ".mfem", ".dealii"]}
out["tough"] = os.path.join(W, "all", "MESH")
cmd = [CLI, "mesh", MODEL, "--box", BOX, "--cells", "2048", "--cycles", "2", "-q"]
for o in out.values():
    cmd += ["-o", o]
run(cmd)
ref = Reference(out[".vtu"])
check(0 in set(ref.mat.tolist()) and {1, 2, 3, 4, 5} <= set(ref.mat.tolist()),
      "VTU holds background 0 and layers 1..5 (the mapping is exercised)")
check(ref.names.get("layer1") == 1 and ref.names.get("background") == 0, "VTU field data: names -> ids")

v = meshio.read(out[".vtk"])
ref.agree("legacy VTK (meshio)", hex_centres(v.points, v.cells_dict["hexahedron"]),
          np.ravel(v.cell_data_dict["MaterialIDs"]["hexahedron"]))

c, bid, var = read_exodus(out[".exo"])
ref.agree("Exodus block ids (netCDF4)", c, bid)
ref.agree("Exodus element variable material (netCDF4)", c, var)

g = meshio.read(out[".msh"])
with open(out[".msh"]) as f:
    msh_moved = moved_ids(f.read().split("$Comments")[1])
check(msh_moved == {6: 0}, f"Gmsh $Comments states background 0 -> tag 6 ({msh_moved})")
tags = np.ravel(g.cell_data_dict["gmsh:physical"]["hexahedron"])
ref.agree("Gmsh physical tags (meshio)", hex_centres(g.points, g.cells_dict["hexahedron"]),
          [msh_moved.get(int(t), int(t)) for t in tags])
check(bool(set(tags.tolist()) == {1, 2, 3, 4, 5, 6}), "Gmsh: layers keep tags 1..5, background is 6")
gnames = {n: int(t[0]) for n, t in g.field_data.items() if int(t[1]) == 3}
check(all(gnames[n] == ref.names[n] for n in gnames if n != "background") and gnames.get("background") == 6,
      "Gmsh physical names: tag == VTU id for every layer")

c, ids, attr_of = read_mfem(out[".mfem"])
ref.agree("MFEM attributes (mapping from its comments)", c, ids)
check(all(a == m for a, m in attr_of.items() if m >= 1) and attr_of.get(6) == 0, "MFEM: attribute = id, background 0 -> 6")

head, c, ids = read_tough(out["tough"])
check(head.startswith("ELEME -- MAT = material id (ROCKS number)") and "material 0 (background) -> 6" in head,
      f"TOUGH ELEME record states the mapping ({head!r})")
ref.agree("TOUGH ELEME material (7-digit centres)", c, ids)

c, ids = read_pflotran(out[".uge"], os.path.join(W, "all", "faulted_materials.txt"))
ref.agree("PFLOTRAN .uge + materials file", c, ids)

c, ids, balance = read_dealii(out[".dealii"])
ref.agree("deal.II hierarchy leaves", c, ids)
check(balance == "vertex", "deal.II file: balance vertex (the default)")

# GRDECL needs a structured grid: its own run, against the VTU of the same run.
grd, grd_vtu = os.path.join(W, "all", "s.grdecl"), os.path.join(W, "all", "s.vtu")
run([CLI, "mesh", MODEL, "--box", BOX, "--grid", "10x8x6", "--initial-refinement", "0", "--cycles", "0",
     "-o", grd, "-o", grd_vtu, "-q"])
sref = Reference(grd_vtu)
with open(grd) as f:
    text = f.read()
gmap = {int(a): int(b) for a, b in re.findall(r"-- SATNUM (\d+) = material (-?\d+) ", text)}
check(gmap.get(6) == 0 and all(gmap[k] == k for k in range(1, 6)), f"GRDECL comments: SATNUM = id, background 0 -> 6 ({gmap})")
sat = np.array(text.split("\nSATNUM\n")[1].split("/")[0].split(), dtype=np.int64)
nx, ny, nz = 10, 8, 6
k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
h = (sref.hi - sref.lo) / np.array([nx, ny, nz])
# Layer k = 0 is on top (Eclipse depth axis points down); i runs fastest.
centres = np.stack([sref.lo[0] + (i.ravel() + 0.5) * h[0], sref.lo[1] + (j.ravel() + 0.5) * h[1],
                    sref.hi[2] - (k.ravel() + 0.5) * h[2]], axis=1)
sref.agree("GRDECL SATNUM (mapping from its comments)", centres, [gmap[s] for s in sat])

# 2. meshio round trips: meshio reads, meshio writes VTU, our compare says identical.
for label, path, key in [("VTU", out[".vtu"], "MaterialIDs"), ("VTK", out[".vtk"], "MaterialIDs"),
                         ("Exodus", out[".exo"], "material"), ("Gmsh", out[".msh"], "gmsh:physical")]:
    m = meshio.read(path)
    hexes = np.concatenate([c.data for c in m.cells if c.type == "hexahedron"])
    mat = np.concatenate([np.ravel(d) for c, d in zip(m.cells, m.cell_data[key]) if c.type == "hexahedron"])
    if label == "Gmsh":
        mat = np.array([msh_moved.get(int(t), int(t)) for t in mat])
    back = os.path.join(W, "all", f"meshio_{label}.vtu")
    meshio.write(back, meshio.Mesh(m.points, [("hexahedron", hexes)],
                                   cell_data={"MaterialIDs": [mat.astype(np.int32)]}))
    p = run([CLI, "compare", out[".vtu"], back])
    check("result: IDENTICAL" in p.stdout, f"meshio round trip of {label}: compare IDENTICAL")

# meshio and MFEM: .mesh is Medit to meshio; .mfem is not claimed (an exception, not an exit).
PROBE = "import meshio, sys\ntry:\n  meshio.read(sys.argv[1])\nexcept Exception as e:\n  print('refused:', type(e).__name__)\n"
p = subprocess.run(["/usr/bin/python3", "-c", PROBE, out[".mfem"]], capture_output=True, text=True)
check(p.returncode == 0 and "refused:" in p.stdout, f"meshio refuses a .mfem file with an exception ({p.stdout.strip()})")
as_mesh = os.path.join(W, "all", "same.mesh")
with open(out[".mfem"]) as a, open(as_mesh, "w") as b:
    b.write(a.read())
p = subprocess.run(["/usr/bin/python3", "-c", PROBE, as_mesh], capture_output=True, text=True)
check(p.returncode != 0 and "medit" in p.stderr and "refused:" not in p.stdout,
      "the same file named .mesh: meshio's Medit reader exits the interpreter (why .mfem is preferred)")

# 3. Early checks: each bad output stops the run before any cycle (no progress line), exit != 0.
fifo = os.path.join(W, "fifo.vtu")
os.mkfifo(fifo)
os.makedirs(os.path.join(W, "adir.vtu"))
ro = os.path.join(W, "readonly")
os.makedirs(ro)
bad = [
    (os.path.join(W, "missing", "m.vtu"), 2, "does not exist"),
    (os.path.join(W, "adir.vtu"), 2, "is a directory"),
    (fifo, 2, "is a FIFO"),
    (os.path.join(W, "m.unknown"), 2, "unknown extension"),
    (os.path.join(W, "x.grdecl"), 1, "GRDECL holds only a plain structured grid"),
]
for path, code, words in bad:
    good = os.path.join(W, "good.vtu")
    t = time.time()
    p = run([CLI, "mesh", MODEL, "--cycles", "3", "-o", good, "-o", path], expect=code)
    check(words in p.stderr and path in p.stderr and "cycle 0" not in p.stderr,
          f"refused before meshing: {os.path.basename(path)} ({p.stderr.strip()[:120]})")
    check(not os.path.exists(good), f"nothing written for a bad {os.path.basename(path)}")
p = run([CLI, "mesh", MODEL, "--format", "vtu", "-o", "/dev/null", "-q"], expect=2)
check("is a device" in p.stderr, "a device node is refused")
p = run([CLI, "mesh", MODEL, "--drop-background", "-o", os.path.join(W, "d.dealii"), "-q"], expect=1)
check("needs every leaf" in p.stderr, "deal.II with --drop-background refused early")
p = run([CLI, "mesh", MODEL, "--balance", "face", "-o", os.path.join(W, "f.mfem"), "-q"], expect=1)
check("--balance vertex" in p.stderr, "MFEM with --balance face refused early")
os.chmod(ro, stat.S_IRUSR | stat.S_IXUSR)
if os.geteuid() != 0:  # root writes anywhere: the probe cannot fail there
    p = run([CLI, "mesh", MODEL, "-o", os.path.join(ro, "r.vtu"), "-q"], expect=2)
    check("cannot create files in folder" in p.stderr, "read-only folder refused early")

# A writer that fails only at the end (TOUGH's ROCKS numbers stop at 99, known once the
# material table is built): the other outputs are still written, the message names the failure.
manyids = os.path.join(W, "late")
os.makedirs(manyids)
p = run([CLI, "mesh", "--solid", "a=" + os.path.join(args.source, "data", "dike", "dike.stl"),
         "--material-id", "150", "--cycles", "0", "-o", os.path.join(manyids, "ok.vtu"),
         "-o", os.path.join(manyids, "MESH"), "-o", os.path.join(manyids, "ok.msh")], expect=1)
check(os.path.exists(os.path.join(manyids, "ok.vtu")) and os.path.exists(os.path.join(manyids, "ok.msh")),
      "the other outputs are written when one writer fails")
check(not os.path.exists(os.path.join(manyids, "MESH")), "the failed output leaves no file")
check("1 of 3 outputs not written" in p.stderr and "MESH (tough)" in p.stderr and "written: " in p.stderr,
      f"the message names the failed output and the written ones ({p.stderr.strip()[-200:]})")
finish()
