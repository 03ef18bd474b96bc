"""End to end: progress output of `mesh` on a terminal (a pty), in a pipe and with -q, and the
"did you mean" suggestions for mistyped commands and options."""
import os
import pty
import re
import subprocess

from hulk_e2e import check, finish, run, setup

args = setup()
CLI, W = args.cli, args.work
MODEL = os.path.join(args.source, "data", "basin", "model.json")
MESH = ["mesh", MODEL, "-o", os.path.join(W, "basin.vtu"), "--strategy", "paper", "--cycles", "2"]


def on_terminal(argv):
    """Runs with standard error on a pseudo-terminal; returns (exit code, what it showed)."""
    master, slave = pty.openpty()
    env = dict(os.environ, TERM="xterm")
    p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave, env=env)
    os.close(slave)
    chunks = []
    while True:
        try:
            b = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not b:
            break
        chunks.append(b)
    os.close(master)
    return p.wait(), b"".join(chunks).decode(errors="replace")


# A pipe: plain lines only, one per phase and per cycle.
p = run([CLI] + MESH)
check("\r" not in p.stderr and "\033[" not in p.stderr, "pipe: no carriage returns or escape codes")
lines = p.stderr.splitlines()
check(any(re.match(r"read\+repair\+build: 5 solid\(s\), 5 part\(s\), [\d,]+ triangles, [\d,]+ BSP nodes \([\d.]+ s\)$", l) for l in lines),
      "pipe: a line when reading, repairing and building ends")
check([l for l in lines if re.match(r"cycle \d+: ", l)][:3] == [l for l in lines if l.startswith("cycle ")][:3] and
      sum(bool(re.match(r"cycle \d+: [\d,]+ cells", l)) for l in lines) == 3, "pipe: one line per cycle (0, 1, 2)")
check(any(re.match(r"writing .*basin\.vtu: [\d,]+ cells \([\d.]+ s\)$", l) for l in lines), "pipe: a line when writing ends")

# A terminal: a live line rewritten in place with the fraction and the elapsed time.
rc, shown = on_terminal([CLI] + MESH)
check(rc == 0, f"terminal: exit 0 ({rc})")
check("\r\033[K" in shown, "terminal: the live line is rewritten in place")
check(re.search(r"read\+repair\+build(: [a-z ]+)? \d+/\d+ \(\d+%\), [\d.]+ s", shown) is not None,
      "terminal: reading and building shows done/total, percentage and elapsed time")
check(re.search(r"cycles(: cycle \d done)? \d/3 \(\d+%\), [\d.]+ s", shown) is not None, "terminal: cycles show k/3 and elapsed time")
check("cycle 2: " in shown and "read+repair+build: 5 solid(s)" in shown, "terminal: the permanent lines stay")

# -q: nothing on the terminal, nothing in a pipe.
rc, shown = on_terminal([CLI] + MESH + ["-q"])
check(rc == 0 and shown == "", f"terminal -q: nothing shown ({shown[:80]!r})")
p = run([CLI] + MESH + ["-q"])
check(p.stderr == "" and p.stdout == "", "pipe -q: nothing printed")

# Did you mean.
p = run([CLI, "mesj", MODEL], expect=2)
check("did you mean 'mesh'?" in p.stderr, "mistyped subcommand: suggests mesh")
p = run([CLI] + MESH + ["--cycels", "3"], expect=2)
check("unknown option '--cycels': did you mean '--cycles'?" in p.stderr, "mistyped option: suggests --cycles")
p = run([CLI, "render", "x.vtu", "-o", "y.png", "--slcie=y=1"], expect=2)
check("did you mean '--slice'?" in p.stderr, "mistyped option with =VALUE: suggests --slice")
p = run([CLI, "frobnicate"], expect=2)
check("did you mean" not in p.stderr, "no suggestion when nothing is close")
finish()
