"""End to end: `hulk-robust plot` and `mesh --plot/--render` draw the run's figures.

Checked against the report itself: the volume-deviation plot has exactly one curve per
formation with a deviation (found in the SVG as the one stroked path of that formation's
colour, with one vertex per cycle), in the colour the slice legend gives that formation; the
cells plot's uniform curve is cells(0) x 8^cycle; PNGs decode with PIL. Reports with fields
missing or added (as other versions write) still plot; broken reports give an error, no file.
"""
import json
import os
import re
import xml.etree.ElementTree as ET

from hulk_e2e import check, finish, run, setup
from PIL import Image

args = setup()
CLI, W = args.cli, args.work
MODEL = os.path.join(args.source, "data", "basin", "model.json")
REPORT, PLOT, SLICE = (os.path.join(W, n) for n in ("report.json", "plots.png", "slice.png"))

p = run([CLI, "mesh", MODEL, "-o", os.path.join(W, "basin.vtu"), "--strategy", "paper", "--cycles", "3", "--report", REPORT,
         "--plot", PLOT, "--render", SLICE, "--slice", "x=2000", "--render-size", "800x600"])
for path, size in [(PLOT, (1600, 1200)), (SLICE, (800, 600))]:
    img = Image.open(path)
    img.load()
    check(img.format == "PNG" and img.size == size, f"mesh: {os.path.basename(path)} is a {size} PNG")
with open(REPORT) as f:
    report = json.load(f)
cycles = report["cycles"]
formations = {m["material"]: m["name"] for m in cycles[0]["materials"] if m.get("deviation_percent") is not None}
check(len(formations) == 5, f"report: {len(formations)} formations with a volume deviation")


def style_of(el):
    """Presentation attributes of an SVG element, from its attributes and its style."""
    d = dict(el.attrib)
    for part in (el.get("style") or "").split(";"):
        if ":" in part:
            k, v = part.split(":", 1)
            d[k.strip()] = v.strip()
    return d


def rgb_hex(value):
    m = re.match(r"rgb\(\s*([\d.]+)%\s*,\s*([\d.]+)%\s*,\s*([\d.]+)%\s*\)", value or "")
    return "#%02x%02x%02x" % tuple(round(float(g) * 2.55) for g in m.groups()) if m else None


def strokes(svg):
    """(colour, vertex count) of every stroked path of width 2 (the plot curves)."""
    out = []
    for el in ET.parse(svg).getroot().iter():
        if not el.tag.endswith("path"):
            continue
        st = style_of(el)
        if st.get("stroke-width") == "2" and rgb_hex(st.get("stroke")):
            out.append((rgb_hex(st["stroke"]), len(re.findall(r"[ML]", el.get("d", "")))))
    return out


svg = os.path.join(W, "plots.svg")
p = run([CLI, "plot", REPORT, "-o", svg, "--json"])
drawn = json.loads(p.stdout)
panels = {q["name"]: q for q in drawn["panels"]}
check({"cells", "levels", "volume", "distance"} <= set(panels), f"plot: panels {sorted(panels)}")
vol = panels["volume"]["curves"]
check(sorted(c["label"] for c in vol) == sorted(f"{m} {n}" for m, n in formations.items()),
      "volume plot: one curve per formation, labelled with its name")
for m, c in zip(sorted(formations), vol):
    want = [[k["cycle"], next(x["deviation_percent"] for x in k["materials"] if x["material"] == m)] for k in cycles]
    check(c["points"] == want, f"volume plot: curve of {formations[m]} is its deviation per cycle")
paths = strokes(svg)
for c in vol:
    mine = [n for colour, n in paths if colour == c["colour"]]
    # One curve per per-formation panel (volume deviation, and misassigned volume when reported).
    per_formation = sum(any(q["colour"] == c["colour"] for q in panel.get("curves", [])) for panel in drawn["panels"])
    check(per_formation >= 1 and mine == [len(cycles)] * per_formation,
          f"SVG: one stroked path of {c['colour']} ({c['label']}) with {len(cycles)} vertices per panel: {mine}")
check(len({c["colour"] for c in vol}) == len(vol), "volume plot: distinct colours")
# The same colours as the slice legend gives the formations.
p = run([CLI, "render", os.path.join(W, "basin.vtu"), "-o", os.path.join(W, "s.png"), "--json"])
legend = {e["material"]: e["colour"] for e in json.loads(p.stdout)["legend"]}
check(all(c["colour"] == legend[int(c["label"].split()[0])] for c in vol), "plot and slice legend agree on colours")
cells = panels["cells"]["curves"]
check([pt[1] for pt in cells[0]["points"]] == [k["cells"] for k in cycles], "cells plot: adaptive curve = report cells")
check([pt[1] for pt in cells[1]["points"]] == [cycles[0]["cells"] * 8 ** k["cycle"] for k in cycles],
      "cells plot: uniform curve = cells(0) x 8^cycle")
dist = panels["distance"]["curves"]
check([pt[1] for pt in dist[0]["points"]] == [k["mean_interface_distance"] for k in cycles], "distance plot: mean per cycle")

# One file per plot.
p = run([CLI, "plot", REPORT, "-o", os.path.join(W, "each.png"), "--each"])
for name in ("cells", "levels", "volume", "distance"):
    f = os.path.join(W, f"each-{name}.png")
    ok = os.path.exists(f) and Image.open(f).size == (800, 600)
    check(ok, f"--each: {os.path.basename(f)} 800x600")

# A report of another version: no deviation, a misassigned figure per formation.
other = json.loads(json.dumps(report))
for k in other["cycles"]:
    for m in k["materials"]:
        m["misassigned_percent"] = None if m["material"] == 0 else abs(m.pop("deviation_percent") or 0) * 3
        m.pop("deviation_percent", None)
    del k["max_interface_distance"]
alt = os.path.join(W, "other.json")
with open(alt, "w") as f:
    json.dump(other, f)
p = run([CLI, "plot", alt, "-o", os.path.join(W, "other.svg"), "--json"])
d = json.loads(p.stdout)
names = [q["name"] for q in d["panels"]]
check("misassigned_percent" in names and "volume" not in names, f"other report: misassigned panel, no volume panel ({names})")
mis = next(q for q in d["panels"] if q["name"] == "misassigned_percent")
check(len(mis["curves"]) == len(formations), "misassigned panel: one curve per formation")
check(any("deviation_percent" in n for n in d["notes"]), "other report: a note says the deviation is missing")

# Broken reports: exit 2 naming the file, nothing written.
bad = os.path.join(W, "bad.png")
for content, what in [("{not json", "not JSON"), ('{"cycles": []}', "no \"cycles\"")]:
    path = os.path.join(W, "broken.json")
    with open(path, "w") as f:
        f.write(content)
    p = run([CLI, "plot", path, "-o", bad], expect=2)
    check("broken.json" in p.stderr and what in p.stderr and not os.path.exists(bad), f"broken report: '{what}', no file")
finish()
