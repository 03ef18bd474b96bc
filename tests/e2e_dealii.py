"""End to end: the deal.II route (-o NAME.dealii + examples/dealii/hulk_dealii_laplace).

For the bundled faulted model and a generated dike, in both balance modes, the example rebuilds
a Triangulation<3> from the .dealii file and solves the Laplace test in Q1 with hanging-node
constraints; the linear exact solution must come out to below 1e-8 at every node.
- --balance vertex (the default): deal.II's active cells are exactly our leaves: count, cells
  per material id, and cell by cell (the VTU the example writes back is IDENTICAL to ours under
  `hulk-robust compare`).
- --balance face: deal.II's 3D triangulation keeps at most one level across edges as well as
  faces, so it refines the leaves that have an edge neighbour two levels finer. The test checks
  that this happens only when the file is not vertex balanced, that deal.II only refines (never
  coarsens or uncovers), and that no point changes material.
Also: deal.II's GridIn::read_vtk reads `--vtk-legacy 3.0` files with our material ids, and
broken .dealii files are refused with the file named. Skipped (exit 77) when the example is not
built.
"""
import json
import os
import re
import subprocess
import sys

from hulk_e2e import check, finish, run, setup

args = setup()
CLI = args.cli
GEN = os.path.join(os.path.dirname(CLI), "hulk-gen")
EXAMPLE = os.environ.get("HULK_DEALII_LAPLACE", "")
if not EXAMPLE or not os.path.exists(EXAMPLE):
    print("skipped: hulk_dealii_laplace not built (deal.II 9.4 not found)")
    sys.exit(77)
W = args.work

dike_dir = os.path.join(W, "gen_dike")
run([GEN, "dike", "--resolution", "24", "-o", dike_dir])
models = {
    "faulted": ([os.path.join(args.source, "data", "faulted", "model.json")], ["--cells", "2048", "--cycles", "2"]),
    "dike": ([os.path.join(dike_dir, "model.json")], ["--cells", "2048", "--cycles", "3"]),
}

face_stated = []
for name, (model, opts) in models.items():
    for balance in ["vertex", "face"]:
        label = f"{name} --balance {balance}"
        stem = os.path.join(W, f"{name}_{balance}")
        rep = stem + ".json"
        run([CLI, "mesh", *model, *opts, "--balance", balance, "-o", stem + ".dealii", "-o", stem + ".vtu",
             "--report", rep, "-q"])
        with open(rep) as f:
            last = json.load(f)["cycles"][-1]
        with open(stem + ".dealii") as f:
            stated = re.search(r"^balance (\w+)$", f.read(), re.M).group(1)
        # A face-balanced mesh may happen to be vertex balanced too; a vertex-balanced one always is.
        check(stated == "vertex" or balance == "face", f"{label}: file states balance {stated}")
        if balance == "face":
            face_stated.append(stated)
        p = run([EXAMPLE, stem + ".dealii", stem + "_back.vtu"])
        lines = p.stdout.strip().splitlines()
        m = re.fullmatch(r"max error (\S+)", lines[-1]) if lines else None
        check(m is not None, f"{label}: last line is 'max error E' ({lines[-1] if lines else ''})")
        if m:
            err = float(m.group(1))
            check(err < 1e-8, f"{label}: max nodal error {err:.3g} < 1e-8")
        cells = re.search(r"^active cells (\d+)", p.stdout, re.M)
        active = int(cells.group(1)) if cells else -1
        c = subprocess.run([CLI, "compare", stem + ".vtu", stem + "_back.vtu"], capture_output=True, text=True)
        if stated == "vertex":
            check("the active cells are exactly the leaves of the file" in p.stdout and active == last["cells"],
                  f"{label}: deal.II active cells == our {last['cells']} leaves")
            printed = {int(a): int(b) for a, b in re.findall(r"^material (\d+) .*: (\d+) cells$", p.stdout, re.M)}
            ours = {mm["material"]: mm["cells"] for mm in last["materials"] if mm["cells"]}
            check(printed == ours, f"{label}: cells per material id {printed} == report {ours}")
            check(c.returncode == 0 and "result: IDENTICAL" in c.stdout,
                  f"{label}: the triangulation's VTU is IDENTICAL to ours (compare)")
        else:
            further = re.search(r"^deal.II refined (\d+) leaves further", p.stdout, re.M)
            check(further is not None and active > last["cells"],
                  f"{label}: deal.II refines {further.group(1) if further else '?'} leaves further "
                  f"({active} active cells for {last['cells']} leaves)")
            check(c.returncode == 1 and "coarsened in B 0, not covered by B 0" in c.stdout
                  and "material differences" not in c.stdout and "not covered by A 0" in c.stdout,
                  f"{label}: deal.II only refines our leaves, no point changes material (compare)")

check("face" in face_stated, f"--balance face gave a mesh that is not vertex balanced ({face_stated})")

# deal.II reads the legacy VTK 3.0 variant (flat: hanging nodes unconnected) with our ids.
vtk = os.path.join(W, "faulted3.vtk")
rep = os.path.join(W, "faulted3.json")
run([CLI, "mesh", models["faulted"][0][0], "--cells", "4096", "--cycles", "1", "--vtk-legacy", "3.0",
     "-o", vtk, "--report", rep, "-q"])
with open(vtk) as f:
    check(f.readline().strip() == "# vtk DataFile Version 3.0", "--vtk-legacy 3.0 header")
with open(rep) as f:
    last = json.load(f)["cycles"][-1]
p = run([EXAMPLE, "--vtk", vtk])
got = re.search(r": (\d+) cells, ", p.stdout)
check(got is not None and int(got.group(1)) == last["cells"], "GridIn::read_vtk: all cells")
printed = {int(a): int(b) for a, b in re.findall(r"^material (\d+) .*: (\d+) cells$", p.stdout, re.M)}
check(printed == {mm["material"]: mm["cells"] for mm in last["materials"] if mm["cells"]},
      f"GridIn::read_vtk: material ids per cell as ours ({printed})")
vtu3 = os.path.join(W, "faulted3.vtu")
run([CLI, "mesh", models["faulted"][0][0], "--cells", "4096", "--cycles", "1", "-o", vtu3, "-q"])
c = run([CLI, "compare", vtu3, vtk])
check("result: IDENTICAL" in c.stdout, "VTK 3.0 ASCII == VTU under compare")
p = run([EXAMPLE, "--vtk", os.path.join(W, "faulted_vertex.vtu")], expect=2)  # not a legacy file

# Broken hierarchy files: exit 2 and the file named, never a crash.
good = os.path.join(W, "dike_vertex.dealii")
with open(good) as f:
    text = f.read()
broken = {
    "truncated": text[: len(text) // 2].rsplit("\n", 1)[0] + "\n",
    "noheader": text.replace("hulk-dealii 1", "hulk-dealii 7"),
    "outside": text.replace("\nleaves ", "\nroots 1 1 1\nleaves "),
}
for kind, body in broken.items():
    path = os.path.join(W, f"broken_{kind}.dealii")
    with open(path, "w") as f:
        f.write(body)
    p = run([EXAMPLE, path], expect=2)
    check(path in p.stderr, f"broken .dealii ({kind}) refused naming the file: {p.stderr.strip()[:100]}")
finish()
