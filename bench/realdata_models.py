#!/usr/bin/env python3
"""Benchmark models from the real GOCAD exports in ../shared/realdata, upsampled at run time.

Every triangle of every region is split into 4^k by its edge midpoints, and the midpoints are
rounded to float32 (binary STL holds float32), so the result keeps what real exports have:
float32-rounded vertices, nearly (not exactly) coplanar neighbours, the models' slivers and
wedges, closed and outward-oriented regions (an edge's midpoint is computed the same way from
both of its triangles, so shared edges stay shared). Nothing here is committed: the data's
licence is not stated (see shared/realdata/README.md); the models are made in a work directory.

  realdata_models.py [--realdata DIR] [--model ring_A4] [--levels 2] [--solid REGION] -o DIR
"""
import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_REALDATA = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "realdata"))


def read_stl(path):
    with open(path, "rb") as f:
        data = f.read()
    n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    return np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].astype(np.float64)


def write_stl(path, tris):
    rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    out = np.zeros(len(tris), dtype=rec)
    out["v"] = tris.astype(np.float32)
    with open(path, "wb") as f:
        f.write(b"realdata upsampled by hulk-robust bench/realdata_models.py".ljust(80, b" "))
        f.write(np.uint32(len(tris)).tobytes())
        f.write(out.tobytes())


def subdivide(tris):
    """One 1-to-4 midpoint split; midpoints rounded to float32 (symmetric in the edge's ends)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    mid = lambda p, q: ((p + q) * 0.5).astype(np.float32).astype(np.float64)
    ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
    return np.concatenate([np.stack(t, axis=1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])


def region_files(model_dir):
    return sorted(f for f in os.listdir(model_dir) if f.startswith("region_") and f.endswith(".stl"))


def make(realdata, model, levels, out_dir, only=None):
    """Writes out_dir/model.json and one STL per region; returns the triangle count."""
    src = os.path.join(realdata, model)
    files = region_files(src)
    if only:
        files = [f for f in files if only in f]
        if not files:
            sys.exit(f"no region matching '{only}' in {src}")
    os.makedirs(out_dir, exist_ok=True)
    solids, total = [], 0
    for i, name in enumerate(files):
        tris = read_stl(os.path.join(src, name))
        for _ in range(levels):
            tris = subdivide(tris)
        write_stl(os.path.join(out_dir, name), tris)
        total += len(tris)
        solids.append({"name": name[:-4], "material": i + 1, "files": [name]})
    with open(os.path.join(out_dir, "model.json"), "w") as f:
        json.dump({"hulk_model": 1, "kind": f"realdata {model} x4^{levels}", "background_material": 0,
                   "solids": solids}, f, indent=1)
    return total


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--realdata", default=DEFAULT_REALDATA)
    ap.add_argument("--model", default="ring_A4")
    ap.add_argument("--levels", type=int, default=2, help="1-to-4 splits per triangle")
    ap.add_argument("--solid", help="only regions whose file name contains this")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    if not os.path.isdir(a.realdata):
        sys.exit(f"{a.realdata} not found")
    n = make(a.realdata, a.model, a.levels, a.out, a.solid)
    print(f"{n} triangles in {a.out}")


if __name__ == "__main__":
    main()
