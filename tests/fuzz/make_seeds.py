#!/usr/bin/env python3
"""Seed corpora for the fuzz targets: the bundled models' manifests and one with every field, small STL solids in both
encodings, and a two-hexahedron mesh in every VTU encoding (ascii, inline base64, appended raw
and base64; UInt32/UInt64 headers; zlib; both byte orders) and in legacy VTK (ASCII/BINARY,
CELLS counts and OFFSETS/CONNECTIVITY). Usage: make_seeds.py SOURCE_DIR OUT_DIR"""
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
    dirs = {t: out / t for t in ["stl", "vtu", "vtk", "manifest", "points"]}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)
    stl_seeds(dirs["stl"])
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
        for f in (src / "tests/fuzz/regressions" / t).glob("*"):
            shutil.copy(f, d / f"regression_{f.name}")


if __name__ == "__main__":
    main()
