"""End to end: `hulk-robust render` draws a cross-section whose pixels have the legend colour of
the formation there.

Truth comes from two independent sources: the mesh read back by meshio (the cell containing the
sampled model point, its MaterialIDs), and the exact model through `classify` (the formation at
the point, where the point's cell is uniform: its 8 corners classify as the point does). The PNG
is decoded by PIL, the SVG parsed as XML. Bad slices and sizes give an error and no file.
"""
import json
import os
import re
import xml.etree.ElementTree as ET

from hulk_e2e import check, finish, run, setup
import meshio
import numpy as np
from PIL import Image

args = setup()
CLI, W = args.cli, args.work
MODEL = os.path.join(args.source, "data", "faulted", "model.json")
MESH = os.path.join(W, "faulted.vtu")
AXES = "xyz"

run([CLI, "mesh", MODEL, "-o", MESH, "--strategy", "paper", "--cycles", "2", "-q"])
mesh = meshio.read(MESH)
hexes = mesh.cells_dict["hexahedron"]
corners = mesh.points[hexes]
lo, hi = corners.min(axis=1), corners.max(axis=1)
mat = np.asarray(mesh.cell_data_dict["MaterialIDs"]["hexahedron"]).ravel()
box_lo, box_hi = lo.min(axis=0), hi.max(axis=0)
with open(MODEL) as f:
    solid_names = {s["material"]: s["name"] for s in json.load(f)["solids"]}


def hexcolour(rgb):
    return "#%02x%02x%02x" % tuple(rgb[:3])


def classify(points):
    """Material of each point from the exact model (the classify command)."""
    path = os.path.join(W, "points.csv")
    np.savetxt(path, points, delimiter=",", fmt="%.17g")
    p = run([CLI, "classify", MODEL, path])
    rows = [l.split(",") for l in p.stdout.splitlines() if l and l[0] not in "#x"]
    return np.array([int(r[3]) for r in rows])


def sample_slice(axis, value, size="900x700"):
    png = os.path.join(W, f"slice_{AXES[axis]}.png")
    p = run([CLI, "render", MESH, "-o", png, "--slice", f"{AXES[axis]}={value}", "--size", size, "--json"])
    d = json.loads(p.stdout)
    img = Image.open(png)
    img.load()
    check(img.format == "PNG" and img.size == tuple(int(v) for v in size.split("x")),
          f"{AXES[axis]}-slice: PIL decodes a {size} PNG (got {img.format} {img.size})")
    rgb = np.asarray(img.convert("RGB"))
    legend = {e["material"]: e for e in d["legend"]}
    check({m: e["name"] for m, e in legend.items() if m in solid_names} == solid_names,
          f"{AXES[axis]}-slice: legend names are the model's formations (from the VTU field data)")
    for m, e in legend.items():  # the swatch drawn in the image has the colour the legend states
        x, y, w, h = e["swatch_pixels"]
        check(hexcolour(rgb[int(y + h / 2), int(x + w / 2)]) == e["colour"], f"{AXES[axis]}-slice: swatch of {e['name']}")
    u, v = AXES.index(d["u_axis"]), AXES.index(d["v_axis"])
    px, py, pw, ph = d["plot_pixels"]
    s = d["pixels_per_unit"]
    cut = (lo[:, axis] <= value) & (value < hi[:, axis])
    check(int(cut.sum()) == d["cells_cut"], f"{AXES[axis]}-slice: {d['cells_cut']} cells cut == meshio count {int(cut.sum())}")
    idx = np.nonzero(cut)[0]
    lo_cut, hi_cut = lo[idx], hi[idx]
    other = np.arange(3) == axis
    samples, colours = [], []
    for i in range(1, 48):
        for j in range(1, 36):
            X, Y = int(px + pw * i / 48), int(py + ph * j / 36)
            point = np.empty(3)
            point[axis] = value
            point[u] = d["u_range"][0] + (X + 0.5 - px) / s
            point[v] = d["v_range"][0] + (py + ph - (Y + 0.5)) / s
            cells = idx[np.all(((lo_cut <= point) & (point < hi_cut)) | other, axis=1)]
            if len(cells) != 1:
                continue
            c = cells[0]
            # Skip pixels within 2 px of the cell's edges (outlines and antialiasing live there).
            margin = min(point[u] - lo[c, u], hi[c, u] - point[u], point[v] - lo[c, v], hi[c, v] - point[v]) * s
            if margin < 2:
                continue
            samples.append((point, c))
            colours.append(hexcolour(rgb[Y, X]))
    check(len(samples) > 400, f"{AXES[axis]}-slice: {len(samples)} pixels sampled away from cell edges")
    wrong_mesh = sum(colours[k] != legend[int(mat[c])]["colour"] for k, (_, c) in enumerate(samples))
    check(wrong_mesh == 0, f"{AXES[axis]}-slice: every sampled pixel has the legend colour of its cell's material (meshio): {wrong_mesh} wrong")
    # The exact model: the formation at each point, and at its cell's corners.
    pts = np.array([p for p, _ in samples])
    cell_corners = np.concatenate([corners[c] for _, c in samples])
    truth = classify(np.concatenate([pts, cell_corners]))
    at_point, at_corners = truth[: len(pts)], truth[len(pts):].reshape(len(pts), 8)
    uniform = np.all(at_corners == at_point[:, None], axis=1)
    wrong_model = sum(colours[k] != legend[int(at_point[k])]["colour"] for k in np.nonzero(uniform)[0])
    check(uniform.mean() > 0.8, f"{AXES[axis]}-slice: {uniform.sum()} of {len(pts)} samples in cells the model says are uniform")
    check(wrong_model == 0, f"{AXES[axis]}-slice: those pixels have the legend colour of the formation `classify` gives: {wrong_model} wrong")
    return d


d = sample_slice(1, 1500)
check(d["cells_outlined"] > 0 and d["cells_outlined"] < d["cells_cut"], "y-slice: big cells outlined, small ones not")
sample_slice(0, 1234.5)
sample_slice(2, -700)

# SVG: valid XML, the cut materials' colours as fills, text as glyphs.
svg = os.path.join(W, "slice.svg")
p = run([CLI, "render", MESH, "-o", svg, "--slice", "y=1500", "--json"])
d = json.loads(p.stdout)
root = ET.parse(svg).getroot()
check(root.tag.endswith("svg") and root.get("width", "").startswith("1200"), "SVG parses as XML with the default width")
fills = set()
for el in root.iter():
    m = re.search(r"fill:rgb\(([\d.]+)%,\s*([\d.]+)%,\s*([\d.]+)%\)", el.get("style", ""))
    if m:
        fills.add(hexcolour([round(float(g) * 2.55) for g in m.groups()]))
cut_colours = {e["colour"] for e in d["legend"] if e["cells_cut"] > 0}
check(cut_colours <= fills, f"SVG fills hold the colour of every cut material ({len(cut_colours)})")
check(any(el.tag.endswith("symbol") or "glyph" in (el.get("id") or "") for el in root.iter()), "SVG holds text glyphs")
run([CLI, "render", MESH, "-o", os.path.join(W, "forced.img"), "--format", "svg", "-q"])
with open(os.path.join(W, "forced.img")) as f:
    check("<svg" in f.read(300), "--format svg overrides the extension")
# Legacy VTK input reads the same names.
vtk = os.path.join(W, "faulted.vtk")
run([CLI, "mesh", MODEL, "-o", vtk, "--strategy", "paper", "--cycles", "1", "-q"])
p = run([CLI, "render", vtk, "-o", os.path.join(W, "vtk.png"), "--json"])
check({e["name"] for e in json.loads(p.stdout)["legend"]} >= set(solid_names.values()), "legacy VTK: names from FIELD data")

# Errors: a clear message, exit 2, no file.
bad = os.path.join(W, "bad.png")
for argv, what in [(["--slice", "y=99999"], "misses the mesh"), (["--slice", "w=3"], "expected x=VALUE"),
                   (["--size", "10x10"], "image size"), (["--slice", "y=abc"], "expected x=VALUE")]:
    p = run([CLI, "render", MESH, "-o", bad] + argv, expect=2)
    check(what in p.stderr and not os.path.exists(bad), f"{' '.join(argv)}: '{what}' and no file")
p = run([CLI, "render", MESH, "-o", os.path.join(W, "x.gif")], expect=2)
check("unknown image extension" in p.stderr, "unknown extension refused")
p = run([CLI, "render", os.path.join(W, "missing.vtu"), "-o", bad], expect=2)
check("missing.vtu" in p.stderr, "unreadable mesh named")
finish()
