"""Start-up: wall time of short commands, each in a fresh interpreter, and what they import.

Each command runs `--runs` times (default 5) after one warm-up run (warm disk); the table
gives the median, the fastest and the slowest wall time, and the import time that
``python -X importtime`` reports for the same command (the sum of its top-level imports,
one extra run), so that the time spent importing can be told from the time spent working.
The last column names the heavy libraries the command loaded.

    python benchmarks/startup.py [--runs 5] [--out DIR] [--src DIR]

``--src DIR`` imports convexdecomp from DIR instead of the installed package, to compare
with another revision (``git archive COMMIT src | tar -x -C /tmp/old``, then ``--src
/tmp/old/src``); the children then run with ``python -S`` and DIR ahead of this
interpreter's site-packages (no .pth file, so no editable-install finder).

The commands: ``python -c pass`` (the interpreter alone), ``python -c "import
convexdecomp"``, ``convexdecomp --help`` and ``convexdecomp decompose example:fork-1.gif
-o fork.json`` (the issue's target: at most 0.5 s). The CLI runs as the ``convexdecomp``
entry point does (``sys.exit(convexdecomp.cli.main())``), in this interpreter.
"""

from __future__ import annotations

import argparse
import os
import site
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Libraries that a command should load only when it needs them.
HEAVY = ("scipy", "networkx", "trimesh", "igl", "dask", "distributed", "skimage",
         "matplotlib", "PIL", "cc3d", "highspy")
#: Registered by a child before its command (which may end in sys.exit, as --help does):
#: print the heavy libraries it loaded.
REPORT = ("import atexit, sys; atexit.register(lambda: print('HEAVY', ','.join(sorted("
          f"{{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r})))))")
#: The entry point's own code (``convexdecomp = convexdecomp.cli:main``).
CLI = "; import sys; from convexdecomp.cli import main; sys.exit(main())"


def commands(out: Path) -> dict[str, list[str]]:
    return {
        "python -c pass": ["-c", "pass"],
        "import convexdecomp": ["-c", REPORT + "; import convexdecomp"],
        "convexdecomp --help": ["-c", REPORT + CLI, "--help"],
        "decompose fork-1.gif -o fork.json": [
            "-c", REPORT + CLI, "decompose", "example:fork-1.gif", "-o",
            str(out / "fork.json"), "--force"],
    }


def run(args: list[str], importtime: bool = False,
        src: str | None = None) -> subprocess.CompletedProcess:
    flags = ["-X", "importtime"] if importtime else []
    env = None
    if src is not None:
        flags.append("-S")
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, *site.getsitepackages()])}
    return subprocess.run([sys.executable, *flags, *args], capture_output=True, text=True,
                          env=env)


def import_seconds(stderr: str) -> float:
    """Sum of the cumulative times of the top-level imports in ``-X importtime`` output."""
    total = 0
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "[us]" in line:
            continue
        _, cumulative, name = line.removeprefix("import time:").split("|")
        if not name[1:].startswith(" "):  # top level: one space after the bar
            total += int(cumulative)
    return total / 1e6


def heavy_of(stdout: str) -> str:
    lines = [line for line in stdout.splitlines() if line.startswith("HEAVY")]
    names = lines[-1].removeprefix("HEAVY").strip() if lines else ""
    return names or "-"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per command (default 5)")
    parser.add_argument("--out", default=None, help="folder for fork.json (default: temp)")
    parser.add_argument("--src", default=None,
                        help="import convexdecomp from this folder (another revision)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        out.mkdir(parents=True, exist_ok=True)
        rows = []
        for name, command in commands(out).items():
            warm = run(command, src=args.src)
            times = []
            for _ in range(args.runs):
                start = time.perf_counter()
                done = run(command, src=args.src)
                times.append(time.perf_counter() - start)
                if done.returncode != 0 or warm.returncode != 0:
                    print(f"{name}: exit {done.returncode}\n{done.stderr}", file=sys.stderr)
                    return 1
            imports = import_seconds(run(command, importtime=True, src=args.src).stderr)
            rows.append((name, statistics.median(times), min(times), max(times), imports,
                         heavy_of(warm.stdout)))
    print(f"{'command':36s} {'median s':>9s} {'min s':>7s} {'max s':>7s} {'imports s':>10s}"
          "  heavy modules loaded")
    for name, median, low, high, imports, heavy in rows:
        print(f"{name:36s} {median:9.3f} {low:7.3f} {high:7.3f} {imports:10.3f}  {heavy}")
    print(f"(median of {args.runs} runs each after one warm-up; target for the decompose "
          "command: 0.5 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
