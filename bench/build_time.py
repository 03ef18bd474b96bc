#!/usr/bin/env python3
"""Where a cold build's time goes: builds the project in a fresh folder without ccache, timing
every compiler run, and prints a Markdown summary (CPU seconds per group of translation units,
the heaviest units, wall time, CPU time of the whole build, load average).

  bench/build_time.py [--source .] [--build /tmp/hulk-build-time] [--target hulk-robust] [--jobs 2]

Each compile runs under /usr/bin/time through CMake's compiler launcher (ccache is bypassed:
the launcher replaces it), so the per-unit figures are user+system CPU seconds of the compiler.
Wall time depends on the machine's load; CPU seconds much less, so a shared machine's run still
says where the time goes. Without --target the whole project is built (the test command's build).
"""
import argparse
import collections
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

GROUPS = [  # (name, regex on the object path), first match wins
    ("library: exact-kernel units", r"/hulk\.dir/"),
    ("library: inexact-kernel units (hulk-fast)", r"/hulk_fast\.dir/"),
    ("library: shared units", r"/hulk_common\.dir/"),
    ("command line (tools/)", r"/hulk_cli_objects\.dir/|/hulk_mesh_cli\.dir/|/hulk-gen\.dir/"),
    ("MPI backend and hulk-robust-mpi", r"p4est|mpi"),
    ("tests", r"/tests/"),
    ("benchmarks", r"/bench"),
    ("examples (deal.II)", r"dealii"),
]


def group_of(path):
    for name, rx in GROUPS:
        if re.search(rx, path):
            return name
    return "other"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--build", default=os.path.join(tempfile.gettempdir(), "hulk-build-time"))
    ap.add_argument("--target", help="build only this target (default: all)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--top", type=int, default=12)
    ap.add_argument("--cmake-arg", action="append", default=[])
    a = ap.parse_args()
    if os.path.exists(a.build):
        shutil.rmtree(a.build)
    os.makedirs(a.build)
    log = os.path.join(a.build, "compile-times.log")
    wrapper = os.path.join(a.build, "timecc.sh")
    with open(wrapper, "w") as f:
        f.write('#!/bin/bash\nout=""; prev=""\nfor x in "$@"; do [ "$prev" = "-o" ] && out="$x"; prev="$x"; done\n'
                f'exec /usr/bin/time -a -o {log} -f "%U %S $out" "$@"\n')
    os.chmod(wrapper, 0o755)
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    subprocess.run(["cmake", "-S", a.source, "-B", a.build, f"-DCCACHE_PROGRAM={wrapper}"] + a.cmake_arg,
                   check=True, stdout=subprocess.DEVNULL)
    configure = time.perf_counter() - t0
    cmd = ["cmake", "--build", a.build, f"-j{a.jobs}"] + (["--target", a.target] if a.target else [])
    t1 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    build = time.perf_counter() - t1
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    load_after = os.getloadavg()

    units = []
    with open(log) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 3 and re.match(r"^[0-9.]+$", parts[0]):
                units.append((float(parts[0]) + float(parts[1]), parts[2]))
    by_group = collections.defaultdict(lambda: [0, 0.0])
    for cpu, path in units:
        g = by_group[group_of(path)]
        g[0] += 1
        g[1] += cpu
    compile_cpu = sum(c for c, _ in units)
    total_cpu = ru.ru_utime + ru.ru_stime
    print(f"target: {a.target or 'all'}; {a.jobs} jobs; load average before {load_before[0]:.1f}, "
          f"after {load_after[0]:.1f} (1 min)\n")
    print(f"| | seconds |\n|---|---|")
    print(f"| configure (wall) | {configure:.1f} |")
    print(f"| build (wall) | {build:.1f} |")
    print(f"| CPU of the whole build (user+sys, compiles, links, cmake) | {total_cpu:.1f} |")
    print(f"| CPU of the {len(units)} compiles | {compile_cpu:.1f} |")
    print(f"| lower bound of the build's wall time on {a.jobs} idle cores (CPU / {a.jobs}) | "
          f"{total_cpu / a.jobs:.1f} |\n")
    print("| group | units | CPU s | share |\n|---|---|---|---|")
    for name, (n, cpu) in sorted(by_group.items(), key=lambda kv: -kv[1][1]):
        print(f"| {name} | {n} | {cpu:.1f} | {100 * cpu / compile_cpu:.0f}% |")
    print(f"\nHeaviest units (CPU s):\n")
    for cpu, path in sorted(units, reverse=True)[: a.top]:
        print(f"- {cpu:.1f} `{re.sub(r'^.*CMakeFiles/', '', path)}`")


if __name__ == "__main__":
    sys.exit(main())
