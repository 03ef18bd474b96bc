#!/usr/bin/env python3
"""Seed corpora for the fuzz targets: the bundled models' manifests and one with every field, small STL solids in both
encodings, a cube in every other surface format and a two-box GOCAD Model3d, and a two-hexahedron mesh in every VTU encoding (ascii, inline base64, appended raw
and base64; UInt32/UInt64 headers; zlib; both byte orders) and in legacy VTK (ASCII/BINARY,
CELLS counts and OFFSETS/CONNECTIVITY), and the regression inputs. Usage:
  make_seeds.py SOURCE_DIR OUT_DIR [--skip-slow]
--skip-slow leaves out the regression inputs named slow_* (kept because they once took seconds):
the suite replays them, but as seeds of a long run their mutants, 14-28 KB each, held gocad at
250-500 executions/s in its first 15 minutes, against about 9,000/s from the hand seed."""
import base64
import pathlib
import shutil
import struct
import sys
import zlib

CUBE = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_TRIS = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
             (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def stl_seeds(out):
    tris = [[CUBE[i] for i in t] for t in CUBE_TRIS]
    b = bytearray(b"binary seed".ljust(80, b"\0")) + struct.pack("<I", len(tris))
    for t in tris:
        b += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0"
    (out / "cube_binary.stl").write_bytes(bytes(b))
    lines = ["solid cube"]
    for t in tris:
        lines += ["  facet normal 0 0 0", "    outer loop"] + [f"      vertex {x} {y} {z}" for x, y, z in t]
        lines += ["    endloop", "  endfacet"]
    (out / "cube_ascii.stl").write_text("\n".join(lines + ["endsolid cube", ""]))
    (out / "two_solids.stl").write_text("\n".join(lines + ["endsolid cube"] + lines + ["endsolid cube", ""]))


def surface_seeds(dirs):
    """The cube in OFF, OBJ, PLY (ascii and both binary byte orders), GOCAD TSurf, and a GOCAD
    Model3d of two stacked boxes sharing a contact (regions signed against key triangles)."""
    v = "\n".join(f"{x} {y} {z}" for x, y, z in CUBE)
    (dirs["off"] / "cube.off").write_text(f"OFF\n8 12 0\n{v}\n" + "".join(f"3 {a} {b} {c}\n" for a, b, c in CUBE_TRIS))
    (dirs["off"] / "cube_comments.off").write_text(
        f"OFF # cube\n# comment\n8 12 18\n{v}\n" + "".join(f"3 {a} {b} {c} 255 0 0\n" for a, b, c in CUBE_TRIS))
    (dirs["obj"] / "cube.obj").write_text(
        "# cube\no cube\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in CUBE) + "vn 0 0 1\n" +
        "".join(f"f {a + 1}//1 {b + 1}//1 {c + 1}//1\n" for a, b, c in CUBE_TRIS))
    (dirs["obj"] / "cube_quads_negative.obj").write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in CUBE) + "f -8 -6 -7\nf 1 4 3\n")
    head = "ply\nformat {} 1.0\ncomment cube\nelement vertex 8\nproperty float x\nproperty float y\n" \
           "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n"
    (dirs["ply"] / "cube_ascii.ply").write_text(
        head.format("ascii") + v + "\n" + "".join(f"3 {a} {b} {c}\n" for a, b, c in CUBE_TRIS))
    for order, code in [("binary_little_endian", "<"), ("binary_big_endian", ">")]:
        body = b"".join(struct.pack(code + "3f", *p) for p in CUBE)
        body += b"".join(struct.pack(code + "B3i", 3, *t) for t in CUBE_TRIS)
        (dirs["ply"] / f"cube_{order}.ply").write_bytes(head.format(order).encode() + body)

    def tsurf(name, pts, tris):
        s = f"GOCAD TSurf 1\nHEADER {{\nname:{name}\n}}\nTFACE\n"
        s += "".join(f"VRTX {i + 1} {x} {y} {z}\n" for i, (x, y, z) in enumerate(pts))
        s += "".join(f"TRGL {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris)
        return s + "END\n"
    (dirs["tsurf"] / "cube.ts").write_text(tsurf("cube", CUBE, CUBE_TRIS))
    (dirs["tsurf"] / "two_objects.ts").write_text(tsurf("a", CUBE, CUBE_TRIS[:6]) + tsurf("b", CUBE, CUBE_TRIS[6:]))
    # Two boxes z in [0,1] and [1,2]: TFACE 1 the lower's open shell, 2 the upper's, 3 the contact.
    lower = [p for p in CUBE]
    upper = [(x, y, z + 1) for x, y, z in CUBE]
    no_top = [t for t in CUBE_TRIS if not all(CUBE[i][2] == 1 for i in t)]
    no_bottom = [t for t in CUBE_TRIS if not all(CUBE[i][2] == 0 for i in t)]
    top = [t for t in CUBE_TRIS if all(CUBE[i][2] == 1 for i in t)]
    key = lambda pts, t: "".join(f"  {pts[i][0]} {pts[i][1]} {pts[i][2]}\n" for i in t)
    ml = "GOCAD Model3d 1\nHEADER {\nname:two_boxes\n}\nTSURF lower_shell\nTSURF upper_shell\nTSURF contact\n"
    ml += "TFACE 1 boundary lower_shell\n" + key(lower, no_top[0])
    ml += "TFACE 2 boundary upper_shell\n" + key(upper, no_bottom[0])
    ml += "TFACE 3 boundary contact\n" + key(lower, top[0])
    ml += "REGION 4 Universe\n  -1 -2 0\nREGION 5 lower\n  +1 +3 0\nREGION 6 upper\n  +2 -3 0\n"
    ml += "LAYER all\n  5 6 0\nEND\n"
    ml += tsurf("lower_shell", lower, no_top) + tsurf("upper_shell", upper, no_bottom) + tsurf("contact", lower, top)
    (dirs["gocad"] / "two_boxes.ml").write_text(ml)


def mesh():
    pts = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)]
    idx = lambda x, y, z: z * 6 + y * 3 + x
    hexes = [[idx(x + dx, y, z) for (dx, y, z) in
              [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]]
             for x in (0, 1)]
    return pts, hexes, [1, 2]


def vtu_seeds(out):
    pts, hexes, mat = mesh()
    arrays = {  # name: (section, type, struct code, values, components)
        "Points": ("Points", "Float64", "d", [c for p in pts for c in p], 3),
        "connectivity": ("Cells", "Int64", "q", [i for h in hexes for i in h], 1),
        "offsets": ("Cells", "Int64", "q", [8, 16], 1),
        "types": ("Cells", "UInt8", "B", [12, 12], 1),
        "MaterialIDs": ("CellData", "Int32", "i", mat, 1),
    }
    for enc in ["ascii", "binary", "appended", "appended-base64"]:
        for header in ["UInt32", "UInt64"]:
            for compress in [False, True]:
                for order in ["LittleEndian", "BigEndian"]:
                    if enc == "ascii" and (header == "UInt64" or compress or order == "BigEndian"):
                        continue
                    e = "<" if order == "LittleEndian" else ">"
                    hc = "I" if header == "UInt32" else "Q"
                    appended = b""
                    body = {}
                    for name, (sec, typ, code, vals, comps) in arrays.items():
                        attrs = f'type="{typ}" Name="{name}" NumberOfComponents="{comps}"'
                        if enc == "ascii":
                            body[name] = f'<DataArray {attrs} format="ascii">{" ".join(map(str, vals))}</DataArray>'
                            continue
                        raw = struct.pack(e + code * len(vals), *vals)
                        if compress:
                            z = zlib.compress(raw)
                            blob = struct.pack(e + hc * 4, 1, len(raw), len(raw), len(z)) + z
                            parts = [struct.pack(e + hc * 4, 1, len(raw), len(raw), len(z)), z]
                        else:
                            blob = struct.pack(e + hc, len(raw)) + raw
                            parts = [struct.pack(e + hc, len(raw)), raw]
                        if enc == "binary":
                            txt = b"".join(base64.b64encode(p) for p in parts).decode()
                            body[name] = f'<DataArray {attrs} format="binary">{txt}</DataArray>'
                        else:
                            body[name] = f'<DataArray {attrs} format="appended" offset="{len(appended)}"/>'
                            appended += base64.b64encode(blob) if enc == "appended-base64" else blob
                    comp = ' compressor="vtkZLibDataCompressor"' if compress else ""
                    xml = (f'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" '
                           f'byte_order="{order}" header_type="{header}"{comp}>\n<UnstructuredGrid>\n'
                           f'<Piece NumberOfPoints="{len(pts)}" NumberOfCells="{len(hexes)}">\n'
                           f'<Points>{body["Points"]}</Points>\n'
                           f'<Cells>{body["connectivity"]}{body["offsets"]}{body["types"]}</Cells>\n'
                           f'<CellData>{body["MaterialIDs"]}</CellData>\n</Piece>\n</UnstructuredGrid>\n')
                    data = xml.encode()
                    if enc.startswith("appended"):
                        kind = "base64" if enc == "appended-base64" else "raw"
                        data += f'<AppendedData encoding="{kind}">\n_'.encode() + appended + b"\n</AppendedData>\n"
                    data += b"</VTKFile>\n"
                    (out / f"{enc}_{header}_{'zlib' if compress else 'plain'}_{order}.vtu").write_bytes(data)


def vtk_seeds(out):
    pts, hexes, mat = mesh()
    for binary in [False, True]:
        for modern in [False, True]:
            head = [b"# vtk DataFile Version " + (b"5.1" if modern else b"3.0"), b"seed",
                    b"BINARY" if binary else b"ASCII", b"DATASET UNSTRUCTURED_GRID"]
            def block(keyword, code, vals, text_per_line=None):
                if binary:
                    return keyword + b"\n" + struct.pack(">" + code * len(vals), *vals) + b"\n"
                return keyword + b"\n" + " ".join(map(str, vals)).encode() + b"\n"
            data = b"\n".join(head) + b"\n"
            data += block(f"POINTS {len(pts)} double".encode(), "d", [c for p in pts for c in p])
            if modern:
                data += f"CELLS {len(hexes) + 1} {8 * len(hexes)}\n".encode()
                data += block(b"OFFSETS vtktypeint64", "q", [0, 8, 16])
                data += block(b"CONNECTIVITY vtktypeint64", "q", [i for h in hexes for i in h])
            else:
                data += block(f"CELLS {len(hexes)} {9 * len(hexes)}".encode(), "i", [v for h in hexes for v in [8] + h])
            data += block(f"CELL_TYPES {len(hexes)}".encode(), "i", [12] * len(hexes))
            data += f"CELL_DATA {len(hexes)}\n".encode()
            data += block(b"SCALARS MaterialIDs int 1\nLOOKUP_TABLE default", "i", mat)
            data += block(b"FIELD FieldData 1\nlevel 1 2 int", "i", [0, 1])
            (out / f"{'binary' if binary else 'ascii'}_{'51' if modern else '30'}.vtk").write_bytes(data)


def main():
    src, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    skip_slow = "--skip-slow" in sys.argv[3:]
    dirs = {t: out / t for t in ["stl", "vtu", "vtk", "manifest", "points", "off", "obj", "ply", "tsurf", "gocad"]}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)
    stl_seeds(dirs["stl"])
    surface_seeds(dirs)
    vtu_seeds(dirs["vtu"])
    vtk_seeds(dirs["vtk"])
    for m in sorted(src.glob("data/*/model.json")):
        shutil.copy(m, dirs["manifest"] / f"{m.parent.name}_{m.name}")
    (dirs["manifest"] / "all_fields.json").write_text(
        '{"solids":[{"name":"a","material":3,"files":["a.stl","b.stl"],"volume":1.5},{"files":["c.stl"]}],'
        '"box":[0,0,0,1,2,3],"background_material":-1,"options":{"cycles":2,"grid":"4x4x4","balance":"face"}}\n')
    (dirs["points"] / "csv.txt").write_text("x,y,z\n2000,1500,-1000\n2000,1500,0\n100,100,-1999.5\n")
    (dirs["points"] / "ws.txt").write_text("# comment\n1 2 3\n\t4.5e3 -6 7\r\n1e-300;2;3\n")
    # Regression inputs seed their targets too.
    for t, d in dirs.items():
        for f in sorted((src / "tests/fuzz/regressions" / t).glob("*")):
            if skip_slow and f.name.startswith("slow_"):
                continue
            shutil.copy(f, d / f"regression_{f.name}")


if __name__ == "__main__":
    main()
