"""--conforming end to end: the mixed files read back by meshio, gmsh -check and GetFEM.

- meshio reads VTU, VTK, Exodus and Gmsh; cell counts by type equal the report's; every element
  has positive volume in its format's corner order; volumes sum to the box; on the VTU an
  independent face matcher finds every interior face exactly twice and every other face on the box;
- `gmsh -check` reads the .msh without errors;
- GetFEM (a real FE library) solves -div(grad u) = 0, u = 0 on xmin, u = 1 on xmax with Q1 /
  pyramid / P1 Lagrange elements on the conforming .msh: max nodal error < 1e-6 against
  (x - xmin)/(xmax - xmin); the same solve on the non-conforming .msh of the same mesh is off by
  percents (so the test can fail);
- PFLOTRAN, TOUGH, GRDECL and MFEM refuse --conforming before meshing, writing nothing.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hulk_e2e as e2e  # noqa: E402

import meshio  # noqa: E402

args = e2e.setup()
check, run = e2e.check, e2e.run
W = args.work
model = os.path.join(args.source, "data", "faulted", "model.json")
small = ["--cells", "300", "--cycles", "2", "--threads", "2", "-q"]
# Two cases: the faulted basin in vertex balance with every format read back and the
# non-conforming control; the dike in face balance, where edges carry quarter points.
CASES = [
    ("vertex", model, small, ["vtu", "vtk", "exo", "msh"], True),
    ("face", os.path.join(args.source, "data", "dike", "model.json"),
     ["--cells", "500", "--initial-refinement", "1", "--cycles", "2", "--threads", "2", "-q"], ["vtu", "msh"], False),
]

# Face lists per meshio cell type, in VTK corner order (what meshio uses for every format).
FACES = {
    "hexahedron": [(0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2), (0, 3, 2, 1), (4, 5, 6, 7)],
    "pyramid": [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4), (0, 3, 2, 1)],
    "tetra": [(0, 1, 3), (1, 2, 3), (0, 3, 2), (0, 2, 1)],
}
TETS = {
    "hexahedron": [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)],
    "pyramid": [(0, 1, 2, 4), (0, 2, 3, 4)],
    "tetra": [(0, 1, 2, 3)],
}


def signed_volumes(points, cells, kind):
    vol = np.zeros(len(cells))
    mins = np.full(len(cells), np.inf)
    for t in TETS[kind]:
        a, b, c, d = (points[cells[:, i]] for i in t)
        v = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0
        vol += v
        mins = np.minimum(mins, v)
    return vol, mins


def check_mesh(path, report, box, label, match_faces):
    m = meshio.read(path)
    counts = {k: 0 for k in FACES}
    total = 0.0
    worst = np.inf
    faces = {}
    for block in m.cells:
        if block.type not in FACES:
            continue  # boundary quads/triangles of Gmsh and Exodus side sets
        counts[block.type] += len(block.data)
        vol, mins = signed_volumes(m.points, block.data, block.type)
        total += vol.sum()
        worst = min(worst, mins.min() if len(mins) else np.inf)
        for f in FACES[block.type] if match_faces else []:
            for key in map(lambda r: tuple(sorted(r)), block.data[:, list(f)].tolist()):
                faces[key] = faces.get(key, 0) + 1
    want = report["conforming"]["elements"]
    check(counts == {"hexahedron": want["HEX8"], "pyramid": want["PYRAMID5"], "tetra": want["TET4"]},
          f"{label}: meshio reads {counts}, the report says {want}")
    check(worst > 0, f"{label}: every element has positive volume in the format's corner order (min tet {worst:.3g})")
    bv = np.prod(box[3:] - box[:3])
    check(abs(total - bv) <= 1e-9 * bv, f"{label}: volumes sum to the box ({total:.9g} vs {bv:.9g})")
    if not match_faces:
        return m
    # Unmatched faces must lie on a box side.
    lo, hi = box[:3], box[3:]
    bad = 0
    for key, n in faces.items():
        if n == 2:
            continue
        if n != 1:
            bad += 1
            continue
        p = m.points[list(key)]
        on = any(np.all(p[:, a] == lo[a]) or np.all(p[:, a] == hi[a]) for a in range(3))
        bad += not on
    check(bad == 0, f"{label}: every face shared by exactly two elements or on the box ({bad} bad)")
    return m


def laplace_error(msh):
    """Max nodal error of the GetFEM Laplace solve on a Gmsh file (see the module docstring).

    The file is read by meshio and handed to GetFEM with add_convex in GetFEM's own vertex
    orders (lexicographic for GT_QK and GT_PYRAMID): GetFEM 5.4's gmsh importer misorders
    pyramids (20,012 outer faces instead of 3,542 on this mesh, 1% error), a GetFEM bug.
    add_convex merges coincident points, so the non-conforming file stays cracked.
    """
    code = f"""
import getfem as gf, numpy as np, meshio
mm = meshio.read({msh!r})
m = gf.Mesh('empty', 3)
perm = {{'hexahedron': [0, 1, 3, 2, 4, 5, 7, 6], 'pyramid': [0, 1, 3, 2, 4], 'tetra': [0, 1, 2, 3]}}
gts = {{'hexahedron': 'GT_QK(3,1)', 'pyramid': 'GT_PYRAMID(1)', 'tetra': 'GT_PK(3,1)'}}
for b in mm.cells:
    if b.type in perm:
        pts = mm.points[b.data[:, perm[b.type]]]
        m.add_convex(gf.GeoTrans(gts[b.type]), np.transpose(pts, (2, 1, 0)))
mf = gf.MeshFem(m, 1)
mf.set_classical_fem(1)
mim = gf.MeshIm(m, 3)
P = m.pts()
lo, hi = P[0].min(), P[0].max()
fx = m.outer_faces()
nrm = m.normal_of_faces(fx)
XMIN, XMAX = 1, 2
m.set_region(XMIN, fx[:, nrm[0] < -0.999])
m.set_region(XMAX, fx[:, nrm[0] > 0.999])
md = gf.Model('real')
md.add_fem_variable('u', mf)
md.add_Laplacian_brick(mim, 'u')
md.add_initialized_data('g0', [0.0])
md.add_initialized_data('g1', [1.0])
md.add_Dirichlet_condition_with_multipliers(mim, 'u', mf, XMIN, 'g0')
md.add_Dirichlet_condition_with_multipliers(mim, 'u', mf, XMAX, 'g1')
md.solve()
u = md.variable('u')
x = mf.basic_dof_nodes()[0]
print(mf.nbdof(), np.abs(u - (x - lo) / (hi - lo)).max())
"""
    p = subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stdout[-2000:], p.stderr[-2000:])
        return None, None
    dofs, err = p.stdout.split()[-2:]
    return int(dofs), float(err)


have_getfem = subprocess.run(["/usr/bin/python3", "-c", "import getfem"], capture_output=True).returncode == 0
for balance, case_model, opts, exts, control in CASES:
    out = os.path.join(W, balance)
    os.makedirs(out)
    rep = os.path.join(out, "report.json")
    files = [os.path.join(out, "c." + e) for e in exts]
    cmd = [args.cli, "mesh", case_model, "--conforming", "--balance", balance, "--report", rep] + opts
    for f in files:
        cmd += ["-o", f]
    run(cmd)
    report = json.load(open(rep))
    conf = report["conforming"]
    check(conf["elements"]["PYRAMID5"] > 0 and conf["elements"]["TET4"] > 0 and conf["transition_cells"] > 0,
          f"{balance}: transition cells ({conf})")
    check(0 < conf["min_scaled_jacobian"] <= conf["max_scaled_jacobian"] <= 1,
          f"{balance}: scaled Jacobian range in (0, 1]: {conf['min_scaled_jacobian']:.3f}..{conf['max_scaled_jacobian']:.3f}")
    box = np.array(json.load(open(case_model))["box"], dtype=float)
    for f in files:
        # The face matcher is the slow part: once per case, on the VTU.
        check_mesh(f, report, box, f"{balance} {os.path.basename(f)}", f.endswith(".vtu"))
    if balance == "face":
        check(conf["min_scaled_jacobian"] < 0.4, f"{balance}: quarter-point fans present (min scaled Jacobian {conf['min_scaled_jacobian']:.3f})")
    msh = files[exts.index("msh")]
    if "exo" in exts:
        # Exodus: one block per (type, material), `material` variable.
        exo = meshio.read(files[exts.index("exo")])
        types = sorted({b.type for b in exo.cells})
        check(types == ["hexahedron", "pyramid", "tetra"], f"{balance}: Exodus blocks hold {types}")
        mat = np.concatenate([np.asarray(a).ravel() for a in exo.cell_data["material"]])
        vtu = meshio.read(files[0])
        vmat = np.concatenate([np.asarray(a).ravel() for a in vtu.cell_data["MaterialIDs"]])
        check(sorted(mat.tolist()) == sorted(vmat.tolist()), f"{balance}: Exodus `material` = VTU MaterialIDs (as a multiset)")
    if shutil.which("gmsh"):
        p = subprocess.run(["gmsh", "-check", msh], capture_output=True, text=True)
        text = p.stdout + p.stderr
        check(p.returncode == 0 and "Error" not in text, f"{balance}: gmsh -check reads c.msh")
        if "Error" in text:
            print(text[-2000:])
    if have_getfem:
        dofs, err = laplace_error(msh)
        check(err is not None and err < 1e-6, f"{balance}: GetFEM Laplace on the conforming mesh: {dofs} dofs, max error {err}")
        if control:
            nc = os.path.join(out, "nc.msh")
            run([args.cli, "mesh", case_model, "--balance", balance, "-o", nc] + opts)
            dofs, err = laplace_error(nc)
            check(err is not None and err > 1e-2, f"{balance}: GetFEM Laplace on the non-conforming mesh fails: max error {err}")
    else:
        print("skip: python3-getfem not installed")

# Refusals: before any cycle, nothing written (exit 2: bad input).
for name in ["r.uge", "MESH", "r.grdecl", "r.mfem", "r.dealii"]:
    path = os.path.join(W, name)
    p = run([args.cli, "mesh", model, "--conforming", "-o", os.path.join(W, "ok.vtu"), "-o", path] + small, expect=2)
    check("--conforming" in p.stderr and name in p.stderr, f"refusal names the option and the file: {p.stderr.strip()[:160]}")
    check(not os.path.exists(path) and not os.path.exists(os.path.join(W, "ok.vtu")), f"{name}: nothing written")

e2e.finish()
