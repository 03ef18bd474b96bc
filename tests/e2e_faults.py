#!/usr/bin/env python3
"""Hostile command lines and faults through the CLI: documented exit codes (0 ok, 1 defects or
refusal, 2 unreadable input or bad options, 3 output failure, 130/143 interrupted), a clear
message, and nothing left behind: no file at a final output name, no temporary.
  - SIGTERM / SIGINT while meshing and while writing (after one output was already renamed);
  - a file-size limit (RLIMIT_FSIZE, i.e. ulimit -f) and a full disk (a 1 MB tmpfs, when the
    test may mount one) during writing;
  - outputs that are directories, FIFOs or device nodes, refused before meshing;
  - size and level bombs refused in under a second and under 100 MB;
  - manifest values out of range, unknown option keys, overlapping solids."""
import json
import os
import resource
import signal
import stat
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hulk_e2e import check, finish, run, setup  # noqa: E402

args = setup()
cli, work = args.cli, args.work
basin = os.path.join(args.source, "data/basin/model.json")
# Under the sanitizer build (.ci/run) shadow memory and instrumentation inflate time and RSS.
sanitized = "libasan" in subprocess.run(["ldd", cli], capture_output=True, text=True).stdout
MAX_SECONDS, MAX_MB = (10.0, 800) if sanitized else (1.0, 100)


def listing(d):
    return sorted(os.listdir(d))


def fresh(name):
    d = os.path.join(work, name)
    os.makedirs(d)
    return d


def measured(cmd, **kw):
    """Runs cmd; returns (exit code, stderr, seconds, peak RSS in MB) of that child alone."""
    t = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw)
    err = p.stderr.read()
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, err, time.monotonic() - t, ru.ru_maxrss / 1024


# --- interrupts -------------------------------------------------------------------------------
BIG = ["--grid", "96x96x96", "--cycles", "0", "--strategy", "uniform", "-q", "--threads", "2"]


def interrupt(sig, when):
    d = fresh(f"interrupt_{sig.name}_{when}")
    outs = [os.path.join(d, n) for n in ("a.vtu", "b.vtk", "c.msh")]
    cmd = [cli, "mesh", basin] + sum((["-o", o] for o in outs), []) + ["--report", os.path.join(d, "r.json")]
    # "meshing": signalled once cycle 1 is reported (the handler is installed, cycles go on);
    # "writing": once the second output's temporary exists (a.vtu is already in place).
    cmd += ["--strategy", "paper", "--cycles", "6"] if when == "meshing" else BIG
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = None
    if when == "meshing":
        for line in p.stderr:
            if line.startswith("cycle 1:"):
                seen = listing(d)
                break
    else:
        deadline = time.monotonic() + 120
        while p.poll() is None and time.monotonic() < deadline:
            names = listing(d)
            if "a.vtu" in names and any(n.startswith(".b.vtk.tmp.") for n in names):
                seen = names
                break
            time.sleep(0.001)
    if p.poll() is None:
        p.send_signal(sig)
    err = p.communicate(timeout=120)[1]
    check(seen is not None, f"{sig.name} during {when}: caught the run in that phase (saw {seen})")
    if when == "writing":
        check(seen is not None and "a.vtu" in seen, f"{sig.name} during writing: a.vtu had been renamed into place")
    expect = 128 + sig.value
    check(p.returncode == expect, f"{sig.name} during {when}: exit {p.returncode} (expected {expect})")
    check("interrupted" in err or "terminated" in err, f"{sig.name} during {when}: message on stderr: {err.strip()!r}")
    check(listing(d) == [], f"{sig.name} during {when}: nothing left behind ({listing(d)})")


interrupt(signal.SIGTERM, "writing")
interrupt(signal.SIGINT, "writing")
interrupt(signal.SIGTERM, "meshing")

# --- file-size limit and full disk -------------------------------------------------------------
d = fresh("fsize")
out = os.path.join(d, "big.vtu")


def limit_fsize():
    resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, 1 << 20))


rc, err, _, _ = measured([cli, "mesh", basin, "-o", out, "-q", "--cycles", "1"], preexec_fn=limit_fsize)
check(rc == 3, f"ulimit -f 1 MB: exit {rc} (expected 3, not death by SIGXFSZ)")
check(out in err and "File too large" in err, f"ulimit -f: message names the file and the cause: {err.strip()!r}")
check(listing(d) == [], f"ulimit -f: no partial file, no temporary ({listing(d)})")

d = fresh("diskfull")
mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", d], capture_output=True).returncode == 0
if mounted:
    try:
        for name in ("full.vtu", "full.exo"):
            out = os.path.join(d, name)
            rc, err, _, _ = measured([cli, "mesh", basin, "-o", out, "-q", "--cycles", "1"])
            check(rc == 3, f"disk full ({name}): exit {rc} (expected 3)")
            check(out in err, f"disk full ({name}): message names the file: {err.strip()!r}")
            check(listing(d) == [], f"disk full ({name}): nothing left ({listing(d)})")
        rep = os.path.join(d, "report.json")
        pad = os.path.join(d, "pad")
        with open(pad, "wb") as f:  # leave a few hundred bytes: the mesh fits, the report does not
            try:
                f.write(b"\0" * (1 << 20))
            except OSError:
                pass
        small = os.path.join(work, "small.vtu")
        rc, err, _, _ = measured([cli, "mesh", basin, "-o", small, "-q", "--cycles", "0", "--report", rep])
        check(rc == 3 and rep in err, f"disk full while writing the report: exit {rc}, names it: {err.strip()!r}")
        check(listing(d) == ["pad"], f"disk full report: no 0-byte temporary left ({listing(d)})")
    finally:
        subprocess.run(["umount", d])
else:
    print("skip disk-full checks (cannot mount a tmpfs here)")

# --- output targets refused before meshing -----------------------------------------------------
d = fresh("targets")
os.mkfifo(os.path.join(d, "fifo.vtu"))
os.mkdir(os.path.join(d, "dir.vtu"))
for target, extra in [(os.path.join(d, "fifo.vtu"), []), (os.path.join(d, "dir.vtu"), []),
                      ("/dev/null", ["--format", "vtu"])]:
    rc, err, secs, _ = measured([cli, "mesh", basin, "-o", target, "-q"] + extra)
    check(rc == 2 and target in err, f"-o {target}: refused with exit {rc} (bad option): {err.strip()!r}")
    check(secs < 5 and "cycle" not in err, f"-o {target}: refused before meshing ({secs:.2f} s)")
rep_dir = os.path.join(d, "reportdir")
os.mkdir(rep_dir)
rc, err, _, _ = measured([cli, "mesh", basin, "-o", os.path.join(d, "ok.vtu"), "-q", "--report", rep_dir])
check(rc == 2 and rep_dir in err, f"--report DIR: exit {rc}: {err.strip()!r}")
check(sorted(listing(d)) == ["dir.vtu", "fifo.vtu", "reportdir"], f"--report DIR: nothing written ({listing(d)})")
check(stat.S_ISCHR(os.stat("/dev/null").st_mode), "/dev/null is still a character device")
check(stat.S_ISFIFO(os.stat(os.path.join(d, "fifo.vtu")).st_mode), "the FIFO is still a FIFO")

# --- size and level bombs ----------------------------------------------------------------------
out = os.path.join(work, "bomb.vtu")
for extra, opt in [(["--grid", "1024x1024x1024", "--max-cells", "1000"], "--max-cells"),
                   (["--grid", "2048x2048x2048"], "--grid"),
                   (["--cells", "10000000000"], "--cells"),
                   (["--initial-refinement", "40"], "--initial-refinement"),
                   (["--max-level", "64"], "--max-level"),
                   (["--cycles", "100000"], "--cycles"),
                   (["--threads", "4294967295"], "--threads"),
                   (["--grid", "512x512x512", "--max-memory", "100M"], "--max-memory"),
                   (["--box", "-1e308,-1e308,-1e308,1e308,1e308,1e308"], "--box")]:
    rc, err, secs, mb = measured([cli, "mesh", basin, "-o", out, "-q"] + extra)
    what = " ".join(extra)
    check(rc == 2, f"{what}: exit {rc} (expected 2)")
    check(opt in err, f"{what}: message names {opt}: {err.strip()!r}")
    check(secs < MAX_SECONDS and mb < MAX_MB,
          f"{what}: refused in {secs:.2f} s (< {MAX_SECONDS} s), peak {mb:.0f} MB (< {MAX_MB} MB)")
    check(not os.path.exists(out), f"{what}: no output")

# --- manifests ---------------------------------------------------------------------------------
stl = os.path.join(args.source, "data/basin/layer1.stl")
def manifest(name, body):
    p = os.path.join(work, name)
    with open(p, "w") as f:
        json.dump(body, f)
    return p
for bad, word in [({"material": 1e20}, "material"), ({"material": 3e9}, "material"), ({"material": -7}, "material"),
                  ({"material": 1.7}, "material")]:
    m = manifest("m.json", {"solids": [dict({"name": "l1", "files": [stl]}, **bad)]})
    rc, err, _, _ = measured([cli, "mesh", m, "-o", out, "-q"])
    check(rc == 2 and word in err, f"manifest {bad}: exit {rc}: {err.strip()!r}")
for opts, word in [({"cells": -5}, "cells"), ({"max_cells": -1}, "max_cells"), ({"cycle": 3}, "unknown key"),
                   ({"cycles": 2.5}, "cycles"), ({"drop_background": "yes"}, "drop_background")]:
    m = manifest("m.json", {"solids": [{"name": "l1", "files": [stl]}], "options": opts})
    rc, err, _, _ = measured([cli, "mesh", m, "-o", out, "-q"])
    check(rc == 2 and word in err, f"manifest options {opts}: exit {rc}: {err.strip()!r}")
m = manifest("m.json", {"solids": [{"name": "a\nb", "files": [stl]}]})
rc, err, _, _ = measured([cli, "mesh", m, "-o", out, "-q"])
check(rc == 2 and "control character" in err, f"material name with a newline: exit {rc}")

# --- FIFO as input, malformed digest -----------------------------------------------------------
fifo = os.path.join(work, "in.stl")
os.mkfifo(fifo)
try:
    p = subprocess.run([cli, "check", fifo], capture_output=True, text=True, timeout=20)
    check(p.returncode == 2 and "regular file" in p.stderr, f"FIFO as STL input: exit {p.returncode}, no hang: {p.stderr.strip()!r}")
except subprocess.TimeoutExpired:
    check(False, "FIFO as STL input: hung")
small = os.path.join(work, "small.vtu")
run([cli, "mesh", basin, "-o", small, "-q", "--cycles", "0"])
bad = manifest("bad_digest.json", {"hulk_digest": 1, "cells": "many", "materials": 7})
p = run([cli, "compare", bad, small], expect=2)
check("bad_digest.json" in p.stderr, f"compare with a malformed digest names it: {p.stderr.strip()!r}")

# --- overlapping solids ------------------------------------------------------------------------
def cube_stl(path, lo, hi):
    c = [(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    with open(path, "w") as f:
        f.write("solid cube\n")
        for a, b, cc, dd in quads:
            for t in ((a, b, cc), (a, cc, dd)):
                f.write("facet normal 0 0 0\nouter loop\n")
                for i in t:
                    f.write("vertex %r %r %r\n" % c[i])
                f.write("endloop\nendfacet\n")
        f.write("endsolid cube\n")
ca, cb = os.path.join(work, "cube_a.stl"), os.path.join(work, "cube_b.stl")
cube_stl(ca, (0, 0, 0), (2, 2, 2))
cube_stl(cb, (1, 1, 1), (3, 3, 3))
grid = ["--box", "0,0,0,3,3,3", "--grid", "6x6x6", "--cycles", "0", "--initial-refinement", "0"]
p = run([cli, "mesh", "--solid", "A=" + ca, "--solid", "B=" + cb, "-o", out] + grid, expect=1)
check("'A' and 'B' overlap" in p.stderr and "--allow-overlap" in p.stderr,
      f"overlap refused naming both solids: {p.stderr.strip()!r}")
check(not os.path.exists(out), "overlap: nothing written")
rep = os.path.join(work, "overlap.json")
run([cli, "mesh", "--solid", "A=" + ca, "--solid", "B=" + cb, "-o", out, "-q", "--allow-overlap", "--report", rep] + grid)
r = json.load(open(rep))
lost = {s["name"]: s.get("volume_lost_to_overlap") for s in r["solids"]}
# Cells of 0.5 on [0,3]^3: the 8 cells centred in [1,2]^3 (the common cube, volume 1) go to A.
check(lost == {"A": 0.0, "B": 1.0}, f"--allow-overlap: volume lost per solid {lost} (expected A 0, B 1)")
check(len(r["overlaps"]) == 1 and r["overlaps"][0]["first"] == "A", f"report lists the overlap: {r['overlaps']}")
# Touching solids (sharing the face x = 2) are not an overlap.
cube_stl(cb, (2, 0, 0), (3, 2, 2))
run([cli, "mesh", "--solid", "A=" + ca, "--solid", "B=" + cb, "-o", out, "-q"] + grid)

finish()
