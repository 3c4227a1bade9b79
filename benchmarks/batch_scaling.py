"""Batch throughput: the same inputs with 1 and 2 pool workers and a 2-worker Dask
LocalCluster, in one run; prints shapes/s, the scaling ratio and the Dask overhead.

    python benchmarks/batch_scaling.py [--data DIR] [--every 1]
                                       [--timeout 10] [--epsilon 0.06] [--repeat 1]

Every configuration writes JSON for every input into a fresh folder (so nothing is
skipped) with the same per-input timeout, so all three do the same work. Targets (issue 5):
2 workers >= 1.7x one worker; Dask <= 15 % slower than the pool at 2 workers. With
--repeat > 1 the median wall time of each configuration is used.
"""

from __future__ import annotations

import argparse
import io
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from convexdecomp import data
from convexdecomp.batch import run_batch

CONFIGS = (("pool", 1, None), ("pool", 2, None), ("dask LocalCluster", 2, "local"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of the set (default: convexdecomp.data.fetch("
                        "'mpeg7'), downloaded once into the cache)")
    parser.add_argument("--every", type=int, default=1, help="take every k-th input")
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--epsilon", type=float, default=0.06)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    folder = Path(args.data) if args.data else data.fetch("mpeg7")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() == ".gif")
    files = files[:: args.every]
    staging = Path(tempfile.mkdtemp(prefix="convexdecomp-bench-"))
    inputs = staging / "inputs"
    inputs.mkdir()
    for f in files:  # one folder of exactly the chosen inputs
        (inputs / f.name).symlink_to(f.resolve())
    rows = []
    try:
        for name, workers, scheduler in CONFIGS:
            walls, summary = [], None
            for _ in range(args.repeat):
                out = staging / "out"
                shutil.rmtree(out, ignore_errors=True)
                start = time.perf_counter()
                summary = run_batch([str(inputs)], out, options={"epsilon": args.epsilon},
                                    workers=workers, scheduler=scheduler,
                                    timeout=args.timeout, stream=io.StringIO())
                walls.append(time.perf_counter() - start)
            wall = statistics.median(walls)
            rows.append((name, workers, wall, summary))
            print(f"# {name} x{workers}: {wall:.1f} s {summary.counts}", flush=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)

    base = rows[0][2]
    pool2 = rows[1][2]
    print(f"\n{len(files)} shapes, epsilon {args.epsilon}, timeout {args.timeout:g} s, "
          f"median of {args.repeat}")
    print(f"{'executor':<18} {'workers':>7} {'wall s':>8} {'shapes/s':>9} {'vs 1 worker':>12}"
          f" {'done':>5} {'fail':>5} {'timeout':>7} {'worker MB':>9}")
    for name, workers, wall, summary in rows:
        print(f"{name:<18} {workers:>7} {wall:>8.1f} {len(files) / wall:>9.2f} "
              f"{base / wall:>11.2f}x {summary.counts['done']:>5} "
              f"{summary.counts['failed']:>5} {summary.counts['timeout']:>7}"
              f" {summary.peak_mb:>9.0f}")
    print(f"scaling 2 workers / 1 worker: {base / pool2:.2f}x (target >= 1.7)")
    print(f"Dask overhead vs pool at 2 workers: {100 * (rows[2][2] / pool2 - 1):+.1f} % "
          "(target <= 15 %)")


if __name__ == "__main__":
    main()
