#!/usr/bin/env python3
"""Builds the fuzz targets (clang-14, libFuzzer, ASan + UBSan) and runs each for a given time.

  tests/fuzz/run_fuzz.py [--seconds 45] [--long] [--runs N] [--targets stl,vtu] [--build build-fuzz]

--long runs each target for 3 hours (or --seconds when given); --runs N stops a target after N
executions (the long campaign: --long --runs 10000000 --timeout 30). Every target starts from the
seed corpus (tests/fuzz/make_seeds.py) plus its regression inputs (a long run: not the slow_* ones,
which slow it down many times over, see make_seeds.py) and keeps a working corpus in
BUILD/corpus/TARGET. A crash, leak, timeout or out-of-memory input is written to
BUILD/findings/TARGET and the script exits 1; copy it to tests/fuzz/regressions/TARGET/ (the
normal suite replays every file there) and fix the reader. Executions per target are printed
and written to BUILD/fuzz_results.json."""
import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

TARGETS = ["stl", "vtu", "vtk", "manifest", "points", "off", "obj", "ply", "tsurf", "gocad"]


def main():
    here = pathlib.Path(__file__).resolve().parent
    source = here.parent.parent
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=int)
    ap.add_argument("--long", action="store_true")
    ap.add_argument("--targets", default=",".join(TARGETS))
    ap.add_argument("--build", default=str(source / "build-fuzz"))
    ap.add_argument("--jobs", type=int, default=1, help="targets run in parallel")
    ap.add_argument("--runs", type=int, help="stop each target after this many executions (then --seconds is a cap)")
    ap.add_argument("--no-build", action="store_true", help="run the fuzz binaries as built (another run is using them)")
    ap.add_argument("--timeout", type=int, default=10,
                    help="seconds one input may take (wall clock: raise it when the fuzzers share the machine)")
    a = ap.parse_args()
    seconds = a.seconds or (3 * 3600 if a.long else 45)
    build = pathlib.Path(a.build)
    if not a.no_build:
        subprocess.run(["cmake", "-S", str(source), "-B", str(build), "-DHULK_FUZZ=ON",
                        "-DCMAKE_CXX_COMPILER=clang++-14", "-DCMAKE_BUILD_TYPE=RelWithDebInfo"],
                       check=True, stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, stdout=subprocess.DEVNULL)
    seeds = build / "seeds"
    # A long run leaves the slow regression inputs out of its seeds (make_seeds.py says why);
    # made afresh, so a short run's copies of them do not linger.
    if seeds.exists():
        shutil.rmtree(seeds)
    subprocess.run([sys.executable, str(here / "make_seeds.py"), str(source), str(seeds)] + (["--skip-slow"] if a.long else []),
                   check=True)
    targets = [t for t in a.targets.split(",") if t]
    env = dict(os.environ, ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=0",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    procs = {}
    results, failed = {}, []
    def start(t):
        corpus = build / "corpus" / t
        findings = build / "findings" / t
        corpus.mkdir(parents=True, exist_ok=True)
        findings.mkdir(parents=True, exist_ok=True)
        log = open(build / f"fuzz_{t}.log", "w")
        # malloc limit: no input of at most max_len bytes may make a reader allocate 1 GB.
        cmd = [str(build / "tests/fuzz" / f"fuzz_{t}"), str(corpus), str(seeds / t),
               f"-max_total_time={seconds}"] + ([f"-runs={a.runs}"] if a.runs else []) + ["-max_len=65536", f"-timeout={a.timeout}", "-rss_limit_mb=2048",
               "-malloc_limit_mb=1024", "-print_final_stats=1", f"-artifact_prefix={findings}/"]
        return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env), log
    pending = list(targets)
    while pending or procs:
        while pending and len(procs) < a.jobs:
            t = pending.pop(0)
            procs[t] = start(t)
        # Take whichever target ends first, so a free slot never waits on a slower target.
        pid, status = os.wait()
        t = next(k for k, (p, _) in procs.items() if p.pid == pid)
        p, log = procs[t]
        p.returncode = rc = os.waitstatus_to_exitcode(status)
        log.close()
        del procs[t]
        text = (build / f"fuzz_{t}.log").read_text(errors="replace")
        m = re.findall(r"stat::number_of_executed_units:\s*(\d+)", text)
        execs = int(m[-1]) if m else 0
        found = sorted(str(f) for f in (build / "findings" / t).glob("*"))
        results[t] = {"seconds": seconds, "executions": execs, "exit": rc, "findings": found}
        print(f"fuzz_{t}: {execs} executions in {seconds} s, exit {rc}, findings {len(found)}"
              + ("".join(f"\n  {f}" for f in found)), flush=True)
        if rc != 0 or found:
            failed.append(t)
            tail = text.splitlines()[-40:]
            print("\n".join("    " + l for l in tail))
    (build / "fuzz_results.json").write_text(json.dumps(results, indent=2) + "\n")
    if failed:
        print(f"FUZZ FINDINGS in: {', '.join(failed)} (logs: {build}/fuzz_TARGET.log)")
        return 1
    print(f"no findings in {len(targets)} target(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
