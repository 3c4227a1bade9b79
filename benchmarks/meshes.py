"""3D benchmark: convexdecomp against CoACD and V-HACD on the same meshes, in one run.

For every mesh of the meshes set (``convexdecomp data fetch meshes``; cleaned once by
convexdecomp.solid.voxels.load_mesh and handed to all three tools), prints the number of
hulls, the most vertices of a hull, seconds (wall; the rows also have the CPU seconds of
all the run's threads, steadier on a shared machine), and a concavity figure computed the
same way for all three (convexdecomp.solid.measure.collision_hausdorff: how far the union of hulls
sticks out of the solid, and how far the mesh surface lies outside every hull, in CoACD's
units where the longest bounding-box side is 2) and the run's peak resident memory (MB;
each run in a fresh interpreter, so the figure is its own). Then totals, and the issue's
targets.

    python benchmarks/meshes.py [--data DIR] [--threshold 0.05]
                                [--tools ours coacd vhacd] [--only NAME ...]
                                [--samples 100000] [--out rows.jsonl]
    python benchmarks/meshes.py --summarise rows.jsonl [rows2.jsonl ...]

Needs the bench extra: pip install -e ".[bench]" (coacd, vhacdx).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from convexdecomp import data
from convexdecomp.io.readers import MESH_SUFFIXES
from convexdecomp.memory import peak_memory_mb
from convexdecomp.solid import decompose_solid
from convexdecomp.solid.measure import collision_hausdorff
from convexdecomp.solid.voxels import load_mesh

TOOLS = ("ours", "coacd", "vhacd")


def run_ours(mesh, threshold: float):
    start = time.perf_counter()
    result = decompose_solid(mesh, epsilon_coacd=threshold)
    return list(result.hulls), time.perf_counter() - start


def run_coacd(mesh, threshold: float):
    import coacd
    import trimesh

    coacd.set_log_level("error")
    start = time.perf_counter()
    parts = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), threshold=threshold)
    seconds = time.perf_counter() - start
    return [trimesh.Trimesh(v, f) for v, f in parts], seconds


def run_vhacd(mesh, threshold: float):
    import trimesh
    import vhacdx

    start = time.perf_counter()
    parts = vhacdx.compute_vhacd(np.asarray(mesh.vertices, dtype=np.float64),
                                 np.asarray(mesh.faces, dtype=np.uint32))
    seconds = time.perf_counter() - start
    return [trimesh.Trimesh(v, f) for v, f in parts], seconds


RUNNERS = {"ours": run_ours, "coacd": run_coacd, "vhacd": run_vhacd}


#: Surface samples of the judge (at 20,000 it is noisy at about 0.005).
SAMPLES = 100_000


def measure(path: Path, tool: str, threshold: float, samples: int = SAMPLES) -> dict:
    mesh = load_mesh(path)
    row = {"mesh": f"{path.parent.name}/{path.name}", "tool": tool}
    cpu = time.process_time()
    try:
        hulls, seconds = RUNNERS[tool](mesh, threshold)
        cpu = time.process_time() - cpu  # all threads' CPU: steadier than wall time here
    except Exception as exc:  # a peer's crash is a result too
        return {**row, "error": f"{type(exc).__name__}: {exc}"}
    peak = peak_memory_mb()  # before the measure's own arrays
    score = collision_hausdorff(mesh, hulls, samples=samples)
    return {**row, "hulls": len(hulls), "samples": samples, "cpu_seconds": cpu,
            "max_vertices": max((len(h.vertices) for h in hulls), default=0),
            "seconds": seconds, "peak_mb": peak, **score}


def summarise(rows: list[dict], threshold: float) -> str:
    by = {(r["mesh"], r["tool"]): r for r in rows}
    meshes = sorted({r["mesh"] for r in rows})
    tools = [t for t in TOOLS if any(r["tool"] == t for r in rows)]
    head = f"{'mesh':28s}" + "".join(
        f" | {t:>6s} hulls  maxv      s  Hausd    MB" for t in tools)
    lines = [head, "-" * len(head)]
    totals = {t: {"hulls": 0, "seconds": 0.0, "fail": 0, "worst": 0.0} for t in tools}
    for m in meshes:
        cells = []
        for t in tools:
            r = by.get((m, t))
            if r is None or "error" in r:
                cells.append(f" | {'fail' if r else '-':>36s}")
                totals[t]["fail"] += r is not None
                continue
            cells.append(f" | {r['hulls']:12d} {r['max_vertices']:5d} {r['seconds']:6.1f} "
                         f"{r['hausdorff']:6.3f} {r.get('peak_mb', float('nan')):5.0f}")
            totals[t]["peak"] = max(totals[t].get("peak", 0.0), r.get("peak_mb", 0.0))
            totals[t]["hulls"] += r["hulls"]
            totals[t]["seconds"] += r["seconds"]
            totals[t]["worst"] = max(totals[t]["worst"], r["hausdorff"])
        lines.append(f"{m:28s}" + "".join(cells))
    lines.append("-" * len(head))
    lines.append(f"{'total':28s}" + "".join(
        f" | {totals[t]['hulls']:12d} {'':5s} {totals[t]['seconds']:6.0f} "
        f"{totals[t]['worst']:6.3f} {totals[t].get('peak', float('nan')):5.0f}"
        for t in tools))
    lines.append("fails: " + ", ".join(f"{t} {totals[t]['fail']}" for t in tools))
    if "ours" in tools and "coacd" in tools:
        both = [m for m in meshes if all("error" not in by.get((m, t), {"error": 1})
                                         for t in ("ours", "coacd"))]
        worse = [(m, by[(m, "ours")]["hausdorff"] - by[(m, "coacd")]["hausdorff"])
                 for m in both]
        over = [(m, d) for m, d in worse if d > 0.01]
        ratios = [(m, by[(m, "ours")]["hulls"] / max(by[(m, "coacd")]["hulls"], 1))
                  for m in both]
        many = [(m, r) for m, r in ratios if r > 1.25]
        hulls = sum(by[(m, "ours")]["hulls"] for m in both)
        coacd_hulls = sum(by[(m, "coacd")]["hulls"] for m in both)
        ours_s = sum(by[(m, "ours")]["seconds"] for m in both)
        coacd_s = sum(by[(m, "coacd")]["seconds"] for m in both)
        lines += [
            f"targets at threshold {threshold} ({len(both)} meshes both finished):",
            f"  Hausdorff <= CoACD + 0.01 on every mesh: {len(both) - len(over)}/{len(both)}"
            + (" (over: " + ", ".join(f"{m} +{d:.3f}" for m, d in over) + ")" if over else ""),
            f"  total hulls {hulls} vs CoACD {coacd_hulls}: ratio {hulls / max(coacd_hulls, 1):.2f}"
            " (target <= 0.7)",
            f"  no mesh over 1.25 x CoACD's hulls: {len(both) - len(many)}/{len(both)}"
            + (" (over: " + ", ".join(f"{m} {r:.2f}" for m, r in many) + ")" if many else ""),
            f"  total time {ours_s:.0f} s vs CoACD {coacd_s:.0f} s: ratio "
            f"{ours_s / max(coacd_s, 1e-9):.3f} (target <= 0.2, stretch 0.1)",
            "  slowest mesh: {} {:.0f} s (target <= 30 s)".format(*max(
                ((m, by[(m, "ours")]["seconds"]) for m in both), key=lambda t: t[1])),
        ]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of the set (default: convexdecomp.data.fetch("
                        "'meshes'), downloaded once into the cache)")
    parser.add_argument("--threshold", type=float, default=0.05)
    parser.add_argument("--tools", nargs="+", choices=TOOLS, default=list(TOOLS))
    parser.add_argument("--only", nargs="+", default=None, help="mesh file names to run")
    parser.add_argument("--samples", type=int, default=SAMPLES,
                        help="surface samples of the collision-aware Hausdorff judge")
    parser.add_argument("--out", default=None, help="append one JSON line per run here")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS")
    args = parser.parse_args(argv)
    if args.summarise:
        rows = [json.loads(line) for f in args.summarise
                for line in Path(f).read_text().splitlines() if line.strip()]
        print(summarise(rows, args.threshold))
        return
    folder = Path(args.data) if args.data else data.fetch("meshes")
    paths = sorted(p for p in folder.rglob("*") if p.suffix.lower() in MESH_SUFFIXES)
    if args.only:
        paths = [p for p in paths if p.name in args.only]
    rows = []
    # Each run in a fresh interpreter, so that its peak memory is its own.
    fresh = ProcessPoolExecutor(1, mp_context=get_context("spawn"), max_tasks_per_child=1)
    for path in paths:
        for tool in args.tools:
            row = fresh.submit(measure, path, tool, args.threshold, args.samples).result()
            rows.append(row)
            print(json.dumps(row), flush=True)
            if args.out:
                with open(args.out, "a") as out:
                    out.write(json.dumps(row) + "\n")
    fresh.shutdown()
    print(summarise(rows, args.threshold))


if __name__ == "__main__":
    main()
