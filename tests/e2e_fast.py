"""End to end: hulk-fast (inexact kernel) against hulk-robust on a fault whose plane holds cell centres.

Model: two blocks tiling the box [0,1024]^3 across a normal fault, the plane z = c + x/2 (dip
26.6 degrees). The fault surface is a 16 x 16 grid of jittered vertices (float32-exact, every one
exactly on the plane), so the double-evaluated orientation of a point on the plane has rounding
error. The mesh lattice puts whole rows of cell centres exactly on the fault.

Oracle (independent of the project): the footwall is the closed set z <= c + x/2 and it comes
first, so a centre on the fault is footwall; evaluated in exact rationals. Checked:
  (a) every hulk-robust cell has the oracle's material;
  (b) hulk-fast differs, only in cells whose centre lies exactly on the fault, and
      `hulk-robust compare --json` reports exactly those cells (count, volume per material pair,
      bounding box), which this script finds on its own from the two files read by meshio.
The STL solids are checked closed, consistently oriented and of the analytic volume first.
Without HULK_FAST_CLI in the environment (HULK_BUILD_FAST=OFF) the test is skipped.
"""
import json
import os
import random
import struct
import sys
from collections import Counter
from fractions import Fraction

from hulk_e2e import check, finish, run, setup
import meshio
import numpy as np

args = setup()
CLI = args.cli
FAST = os.environ.get("HULK_FAST_CLI", "")
if not FAST:
    print("SKIP: no HULK_FAST_CLI (configure with -DHULK_BUILD_FAST=ON)")
    sys.exit(0)
W = args.work


# ---- model -------------------------------------------------------------------------------------

def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def normal(t):
    a, b, c = t
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def oriented(t, outward):
    d = sum(n * o for n, o in zip(normal(t), outward))
    assert d != 0, t
    return t if d > 0 else (t[0], t[2], t[1])


def fan(apex, chain, outward):
    return [oriented((apex, chain[k], chain[k + 1]), outward) for k in range(len(chain) - 1)]


def fault_blocks(size, c, m, seed, q=2.0 ** -13, jitter=0.2):
    """Footwall {z <= c + x/2} and hanging wall of the box [0,size]^3, sharing the fault."""
    rnd = random.Random(seed)
    h = size / m
    r = int(jitter * h / q)
    P = {}
    for i in range(m + 1):
        for j in range(m + 1):
            x = i * h + (rnd.randint(-r, r) * q if 0 < i < m else 0.0)
            y = j * h + (rnd.randint(-r, r) * q if 0 < j < m else 0.0)
            P[i, j] = (x, y, c + x / 2)  # exactly on the plane, and float32-exact
    assert all(f32(v) == v for p in P.values() for v in p)
    up = (-0.5, 0.0, 1.0)
    fault = []
    for i in range(m):
        for j in range(m):
            a, b, cc, d = P[i, j], P[i + 1, j], P[i + 1, j + 1], P[i, j + 1]
            fault += [oriented((a, b, cc), up), oriented((a, cc, d), up)]

    def walls(z, s):  # side walls between the fault's rim and the face z (s: its outward sign)
        C = lambda x, y: (x, y, z)
        rim = {(-1, 0, 0): [P[0, j] for j in range(m + 1)], (1, 0, 0): [P[m, j] for j in range(m + 1)],
               (0, -1, 0): [P[i, 0] for i in range(m + 1)], (0, 1, 0): [P[i, m] for i in range(m + 1)]}
        corner = {(-1, 0, 0): (C(0, 0), C(0, size)), (1, 0, 0): (C(size, 0), C(size, size)),
                  (0, -1, 0): (C(0, 0), C(size, 0)), (0, 1, 0): (C(0, size), C(size, size))}
        out = []
        for n, chain in rim.items():
            a, b = corner[n]
            out += fan(a, chain, n) + [oriented((a, b, chain[-1]), n)]
        out += [oriented((C(0, 0), C(size, 0), C(size, size)), (0, 0, s)),
                oriented((C(0, 0), C(size, size), C(0, size)), (0, 0, s))]
        return out

    foot = fault + walls(0.0, -1)
    hanging = [(t[0], t[2], t[1]) for t in fault] + walls(size, 1)
    return foot, hanging


def write_stl(path, tris):
    with open(path, "wb") as f:
        f.write(b"hulk e2e_fast".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", *(v / 1.0 for v in normal(t))))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")


def closed_and_oriented(tris):
    directed = Counter((a, b) for t in tris for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])))
    return all(n == 1 and directed.get((b, a)) == 1 for (a, b), n in directed.items())


def exact_volume(tris):
    v = Fraction(0)
    for a, b, c in tris:
        a, b, c = ([Fraction(x) for x in p] for p in (a, b, c))
        v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0]))
    return v / 6


def write_model(d, size, c, m, seed):
    os.makedirs(d, exist_ok=True)
    foot, hanging = fault_blocks(size, c, m, seed)
    check(closed_and_oriented(foot) and closed_and_oriented(hanging), f"{d}: both blocks closed and oriented")
    vfoot = Fraction(size) ** 2 * (Fraction(c) + Fraction(size) / 4)
    check(exact_volume(foot) == vfoot and exact_volume(hanging) == Fraction(size) ** 3 - vfoot,
          f"{d}: block volumes are the analytic ones")
    write_stl(os.path.join(d, "footwall.stl"), foot)
    write_stl(os.path.join(d, "hangingwall.stl"), hanging)
    with open(os.path.join(d, "model.json"), "w") as f:
        json.dump({"hulk_model": 1, "box": [0, 0, 0, size, size, size], "background_material": 0,
                   "solids": [{"name": "footwall", "material": 1, "files": ["footwall.stl"]},
                              {"name": "hangingwall", "material": 2, "files": ["hangingwall.stl"]}]}, f)
    return os.path.join(d, "model.json")


# ---- meshes ------------------------------------------------------------------------------------

def cells(path):
    """{(lo, hi) box: material} from the file, by meshio."""
    m = meshio.read(path)
    hexes = m.cells_dict["hexahedron"]
    mat = np.asarray(m.cell_data_dict["MaterialIDs"]["hexahedron"]).astype(int)
    pts = m.points[hexes]
    lo, hi = pts.min(axis=1), pts.max(axis=1)
    return {(tuple(l), tuple(u)): int(k) for l, u, k in zip(lo.tolist(), hi.tolist(), mat)}


def plane_offset(box, c):
    """Exact sign of z - x/2 - c at the cell centre."""
    (lo, hi) = box
    x = (Fraction(lo[0]) + Fraction(hi[0])) / 2
    z = (Fraction(lo[2]) + Fraction(hi[2])) / 2
    d = z - x / 2 - Fraction(c)
    return (d > 0) - (d < 0)


def scenario(name, c, mesh_args, min_on_plane):
    model = write_model(os.path.join(W, name), 1024.0, c, 16, seed=1)
    out = {}
    for tag, cli in (("robust", CLI), ("fast", FAST)):
        out[tag] = os.path.join(W, f"{name}-{tag}.vtu")
        run([cli, "mesh", model, "--strategy", "paper", "--box", "0,0,0,1024,1024,1024", *mesh_args, "-o", out[tag], "-q"])
    A, B = cells(out["robust"]), cells(out["fast"])
    oracle = {b: (1 if plane_offset(b, c) <= 0 else 2) for b in A}
    on_plane = [b for b in A if plane_offset(b, c) == 0]
    print(f"{name}: {len(A)} cells, {len(on_plane)} centres exactly on the fault")
    check(len(on_plane) >= min_on_plane, f"{name}: the lattice puts >= {min_on_plane} centres on the fault")
    bad = [b for b in A if A[b] != oracle[b]]
    check(not bad, f"{name}: (a) every hulk-robust cell has the oracle's material ({len(bad)} wrong)")
    check(set(A) == set(B), f"{name}: both builds made the same cells")
    diff = sorted(b for b in A if b in B and A[b] != B[b])
    print(f"{name}: hulk-fast differs in {len(diff)} of the {len(on_plane)} on-fault cells:",
          dict(Counter((A[b], B[b]) for b in diff)))
    check(len(diff) >= 3, f"{name}: (b) hulk-fast puts >= 3 cells in another material")
    check(all(plane_offset(b, c) == 0 for b in diff), f"{name}: (b) only cells centred exactly on the fault differ")

    p = run([CLI, "compare", out["robust"], out["fast"], "--json"], expect=1)
    try:
        j = json.loads(p.stdout)
    except json.JSONDecodeError:
        check(False, f"{name}: compare --json parses")
        return
    vol = lambda b: float(np.prod(np.subtract(b[1], b[0])))
    check(j["identical"] is False and j["material_changed"]["cells"] == len(diff),
          f"{name}: compare reports {len(diff)} cells with another material")
    check(abs(j["material_changed"]["volume"] - sum(vol(b) for b in diff)) < 1e-6,
          f"{name}: compare's changed volume")
    pairs = Counter()
    for b in diff:
        pairs[(A[b], B[b])] += vol(b)
    got = {(e["a"], e["b"]): e["volume"] for e in j["material_pairs"]}
    check(got == dict(pairs), f"{name}: compare's volume per material pair {got}")
    if diff:
        lo = np.min([b[0] for b in diff], axis=0).tolist()
        hi = np.max([b[1] for b in diff], axis=0).tolist()
        check(j["difference_box"] == lo + hi, f"{name}: compare's difference box {j['difference_box']}")
    check(j["only_in_a"]["cells"] == 0 and j["only_in_b"]["cells"] == 0 and j["size"]["volume"] == 0,
          f"{name}: compare finds no size differences")
    run([CLI, "compare", out["robust"], out["robust"]], expect=0)


# The adaptive mesher (8^3 roots, 4 cycles): finest cells of 8 m, centres at 8i + 4, on the fault
# when c = 2 mod 4. The uniform grid (16^3 cells of 64 m, no cycles): centres 64i + 32, c = 16 mod 32.
scenario("adaptive", 210.0, ["--grid", "8x8x8", "--cycles", "4"], min_on_plane=200)
scenario("uniform", 208.0, ["--grid", "16x16x16", "--cycles", "0"], min_on_plane=100)

finish()
