"""Runs one benchmark command as a child process: wall time and peak memory (shared by the bench/ scripts)."""
import os
import subprocess
import sys
import tempfile
import time


def run_child(cmd):
    """Runs cmd; returns (wall seconds, max RSS in MiB). Exits with the child's stderr when it fails."""
    # stderr to a file: a pipe read only after the wait would block a child with many warnings.
    with tempfile.TemporaryFile() as errf:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=errf)
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        errf.seek(0)
        err = errf.read().decode(errors="replace")[-4000:]
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"failed ({code}): {' '.join(cmd)}\n{err}")
    return wall, usage.ru_maxrss / 1024.0
