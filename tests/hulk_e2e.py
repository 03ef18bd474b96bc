"""Shared plumbing of the tests/e2e_*.py scripts: arguments, a clean work directory, and
check/run helpers that record failures (ctest reads the exit code of finish())."""
import argparse
import os
import shutil
import subprocess
import sys


def setup():
    """Parses --cli --source --work, empties the work directory, returns the arguments."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    return args


failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(cmd, expect=0, env=None):
    """Runs a command, checks its exit code, returns the CompletedProcess (text output)."""
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != expect:
        print("command:", " ".join(cmd), "\nstdout:", p.stdout[-3000:], "\nstderr:", p.stderr[-3000:])
    check(p.returncode == expect, f"exit {expect}: {os.path.basename(cmd[0])} {' '.join(cmd[1:3])}")
    return p


def finish():
    print(f"{len(failures)} failed" if failures else "all checks passed")
    sys.exit(1 if failures else 0)
