"""Agreement with people: parts scored against the 2D Shape Structure Dataset's annotations.

Every contour of the shape-structure set (``convexdecomp data fetch shape-structure``) is
decomposed directly as a polygon
(its own coordinates) and scored against every valid human annotation of that shape:

- area-weighted Rand index over the dataset's triangles (each triangle goes to the part
  holding its centroid), and
- precision / recall / F1 of cut end points (a match is within 2 % of the contour length,
  along the contour), see :mod:`convexdecomp.agreement`.

Valid annotations: rows of the right length whose annotator's quality score is > 0.858
(the dataset authors' filter; annotators without a score are dropped). Per shape the
scores are averaged over its annotations, then over shapes.

Label levels: **coarse** merges every level-2/3 piece into the part it hangs from (only
the main shape and its level-1 parts remain); **fine** keeps every connected run of equal
labels as a part.

Rows: this project at each epsilon and cost; pymunk's convex_decomposition at the same
tolerance (epsilon * R; its hulls overlap, a triangle goes to the first hull holding its
centroid, cut ends are hull vertices where the hull leaves the contour); one part (the
floor); human against human, leave-one-out (the ceiling; at most 60 annotations of a
shape are used for it, which only matters for the 4 gold-standard shapes).

    python benchmarks/shape_structure.py [--data DIR]
        [--every 1] [--eps 0.03 0.06 0.10] [--cost length minima]
        [--modes raw refined perceptual] [--workers 2]
        [--out rows.jsonl]
    python benchmarks/shape_structure.py --summarise rows.jsonl
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from convexdecomp import ConvexDecompError, decompose
from convexdecomp import data as datasets
from convexdecomp.agreement import (
    coarse_parts,
    cut_vertices,
    endpoint_scores,
    parts_from_labels,
    rand_index,
)
from convexdecomp.memory import peak_memory_mb
from convexdecomp.metrics import shape_radius
from convexdecomp.mutex import MARGIN

QUALITY = 0.858
CEILING_CAP = 60
TIMEOUT = 30.0


def annotations_rows(text: str) -> list:
    """Rows of an annotations file (robust to the one broken file)."""
    try:
        return json.loads(text)["annotations"]
    except json.JSONDecodeError:
        found = re.findall(r"\[([-0-9, ]+)\]", text)
        rows = []
        for row in found:
            try:
                rows.append([int(v) for v in row.split(",")])
            except ValueError:
                rows.append(None)
        return rows


def read_contour(data: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Contour points (without the trailing copies of point 0) and triangles of a shape."""
    shape = json.loads((data / "JSON" / "Shapes" / f"{name}.json").read_text())
    points = np.array([[p["x"], p["y"]] for p in shape["points"]], dtype=float)
    while len(points) > 1 and np.allclose(points[-1], points[0]):
        points = points[:-1]
    triangles = np.array([[t["p1"], t["p2"], t["p3"]] for t in shape["triangles"]])
    return points, triangles


def prepare(data: Path, name: str, teams: dict) -> dict | None:
    """Contour, triangles and the valid annotations of one shape (None if it has none)."""
    points, triangles = read_contour(data, name)
    path = data / "JSON" / "Annotations" / f"{name}.json"
    if not path.exists():
        return None
    rows = annotations_rows(path.read_text())
    scores = teams.get(name, {}).get("score", [])
    valid = [np.array(r) for k, r in enumerate(rows)
             if r is not None and len(r) == len(triangles)
             and k < len(scores) and scores[k] is not None and scores[k] > QUALITY]
    if not valid:
        return None
    return {"name": name, "points": points, "triangles": triangles, "annotations": valid}


def human_truths(record: dict, ring) -> dict:
    """Per variant: (part id per triangle, cut end positions along `ring`) per annotation."""
    points, triangles = record["points"], record["triangles"]
    truths = {}
    for variant in ("coarse", "fine"):
        out = []
        for labels in record["annotations"]:
            parts = (coarse_parts(triangles, labels, points) if variant == "coarse"
                     else parts_from_labels(triangles, labels))
            out.append((parts, ends_on_contour(ring, points[cut_vertices(triangles, parts)])))
        truths[variant] = out
    return truths


def score(parts, ends, truths, areas, perimeter) -> dict:
    """Mean Rand index and endpoint P/R/F1 of one decomposition against every truth."""
    ri, pr = [], []
    for truth_parts, truth_ends in truths:
        ri.append(rand_index(parts, truth_parts, areas))
        pr.append(endpoint_scores(ends, truth_ends, perimeter))
    pr = np.array(pr)
    return {"rand": float(np.mean(ri)), "precision": float(pr[:, 0].mean()),
            "recall": float(pr[:, 1].mean()), "f1": float(pr[:, 2].mean())}


def assign_triangles(parts: list, centroids: np.ndarray) -> np.ndarray:
    """Index of the (first) part holding each triangle centroid; nearest part otherwise."""
    tree = shapely.STRtree(parts)
    points = shapely.points(centroids)
    hit_point, hit_part = tree.query(points, predicate="intersects")
    labels = np.full(len(centroids), -1)
    order = np.lexsort((hit_part, hit_point))
    first = np.unique(hit_point[order], return_index=True)
    labels[first[0]] = hit_part[order][first[1]]
    missing = np.nonzero(labels < 0)[0]
    if len(missing):
        labels[missing] = tree.query_nearest(points[missing], all_matches=False)[1]
    return labels


def ends_on_contour(ring, xy: np.ndarray) -> np.ndarray:
    """Arc length along `ring` of each point (its projection), all at once."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return shapely.line_locate_point(ring, shapely.points(xy)) if len(xy) else np.empty(0)


#: What each of our rows runs: decompose()'s refine and parts options.
MODES = {"raw": {"refine": False}, "refined": {"refine": True},
         "perceptual": {"refine": True, "parts": "perceptual"}}


def run_ours(polygon, ring, centroids, eps, cost, mode):
    start = time.perf_counter()
    result = decompose(polygon, epsilon=eps, cost=cost, timeout=TIMEOUT, **MODES[mode])
    seconds = time.perf_counter() - start
    labels = assign_triangles(list(result.parts), centroids)
    ends = np.array([p for c in result.cuts for p in c.segment]).reshape(-1, 2)
    positions = np.unique(np.round(ends_on_contour(ring, ends), 9))
    return labels, positions, len(result.parts), seconds, result.max_depth, result.solver


def run_pymunk(polygon, ring, centroids, eps):
    import pymunk.autogeometry as ag

    start = time.perf_counter()
    outer = np.asarray(shapely.orient_polygons(polygon, exterior_cw=False).exterior.coords)
    hulls = ag.convex_decomposition(list(map(tuple, outer)), eps * shape_radius(polygon))
    seconds = time.perf_counter() - start
    polys = [Polygon(h) for h in hulls if len(h) >= 3]
    polys = [p if p.is_valid else p.buffer(0) for p in polys]
    labels = assign_triangles(polys, centroids)
    boundary = polygon.exterior
    tol = 1e-6 * ring.length
    ends = []
    for hull in hulls:  # a hull edge off the contour is a cut; its ends are cut ends
        hull = np.asarray(hull, dtype=float)
        off = shapely.distance(boundary, shapely.points((hull[:-1] + hull[1:]) / 2)) > tol
        ends += [e for a, b in zip(hull[:-1][off], hull[1:][off], strict=True) for e in (a, b)]
    positions = np.unique(np.round(ends_on_contour(ring, np.array(ends).reshape(-1, 2)), 9))
    return labels, positions, len(polys), seconds


def evaluate(args) -> dict:
    """All rows of one shape (run in a worker process)."""
    data, name, teams, epsilons, costs, modes, with_pymunk = args
    record = prepare(Path(data), name, teams)
    if record is None:
        return {"name": name, "skipped": True}
    points, triangles = record["points"], record["triangles"]
    polygon = shapely.make_valid(Polygon(points))
    if polygon.geom_type != "Polygon":
        polygon = max(shapely.get_parts(polygon), key=lambda p: p.area)
    ring = polygon.exterior
    tri_xy = points[triangles]
    centroids = tri_xy.mean(axis=1)
    u, v = tri_xy[:, 1] - tri_xy[:, 0], tri_xy[:, 2] - tri_xy[:, 0]
    areas = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    # Human and machine cut ends are both measured along the same ring (ring.project).
    truths = human_truths(record, ring)
    perimeter = ring.length
    out = {"name": name, "annotations": len(record["annotations"]), "rows": []}

    def add(method, eps, cost, labels, ends, parts, seconds, **extra):
        row = {"method": method, "eps": eps, "cost": cost, "parts": parts,
               "seconds": seconds, **extra}
        for variant, truth in truths.items():
            for key, value in score(labels, ends, truth, areas, perimeter).items():
                row[f"{variant}_{key}"] = value
        out["rows"].append(row)

    add("one part", None, None, np.zeros(len(triangles), int), np.empty(0), 1, 0.0)
    for variant, truth in truths.items():  # leave-one-out ceiling, per variant
        use = truth[:CEILING_CAP]
        ri, f1 = [], []
        for i, (parts, ends) in enumerate(use):
            others = use[:i] + use[i + 1 :]
            if not others:
                continue
            s = score(parts, ends, others, areas, perimeter)
            ri.append(s["rand"])
            f1.append(s["f1"])
        if ri:
            out.setdefault("human", {})[variant] = {"rand": float(np.mean(ri)),
                                                   "f1": float(np.mean(f1))}
    for eps in epsilons:
        for cost in costs:
            for mode in modes:
                method = f"cd {mode}"
                try:
                    labels, ends, parts, seconds, depth, solver = run_ours(
                        polygon, ring, centroids, eps, cost, mode)
                    refine_s = dict(solver.get("seconds", {})).get("refine", 0.0)
                    add(method, eps, cost, labels, ends, parts, seconds, max_depth=depth,
                        refine_seconds=refine_s, cuts_refined=solver.get("cuts_refined", 0),
                        joined=solver.get("perceptual_joins", 0))
                except ConvexDecompError as exc:
                    out["rows"].append({"method": method, "eps": eps, "cost": cost,
                                        "error": str(exc).splitlines()[0]})
        if with_pymunk:
            labels, ends, parts, seconds = run_pymunk(polygon, ring, centroids, eps)
            add("pymunk", eps, None, labels, ends, parts, seconds)
    out["peak_mb"] = peak_memory_mb()  # this worker's high-water mark so far
    return out


def summarise(results: list[dict]) -> str:
    shapes = [r for r in results if not r.get("skipped")]
    groups: dict[tuple, list[dict]] = {}
    failures: dict[tuple, int] = {}
    for r in shapes:
        for row in r["rows"]:
            key = (row["method"], row["eps"], row["cost"])
            if "error" in row:
                failures[key] = failures.get(key, 0) + 1
            else:
                groups.setdefault(key, []).append(row)
    lines = [f"{len(shapes)} shapes, {sum(r['annotations'] for r in shapes)} annotations "
             f"(quality > {QUALITY}); mean over shapes of the mean over annotations; "
             "'in eps': shapes whose every part is within epsilon; 'refine': refinement's "
             "share of the decomposition time (sum over shapes)",
             f"{'method':<14}{'eps':>5} {'cost':<7}{'shapes':>7}{'fail':>5}{'parts':>7}"
             f"{'RI coarse':>10}{'F1 coarse':>10}{'RI fine':>9}{'F1 fine':>9}{'t50 ms':>8}"
             f"{'in eps':>8}{'refine':>8}"]

    def line(name, eps, cost, n, fail, parts, ric, f1c, rif, f1f, t, held="-", share="-"):
        eps_text = f"{eps:.2f}" if eps is not None else "-"
        return (f"{name:<14}{eps_text:>5} {cost or '-':<7}{n:>7}{fail:>5}{parts:>7}"
                f"{ric:>10.3f}{f1c:>10.3f}{rif:>9.3f}{f1f:>9.3f}{t:>8}{held:>8}{share:>8}")

    for key in sorted(groups, key=lambda k: (k[0] != "one part", k[1] or 0, k[2] or "",
                                             k[0])):
        rows = groups[key]
        mean = {m: statistics.fmean(r[m] for r in rows) for m in (
            "coarse_rand", "coarse_f1", "fine_rand", "fine_f1", "parts")}
        t = statistics.median(r["seconds"] for r in rows) * 1000
        held = share = "-"
        if "max_depth" in rows[0]:
            inside = sum(r["max_depth"] <= r["eps"] * (1 + MARGIN) for r in rows)
            held = f"{100 * inside / len(rows):.0f}%"
            total = sum(r["seconds"] for r in rows)
            share = f"{100 * sum(r.get('refine_seconds', 0.0) for r in rows) / total:.1f}%"
        lines.append(line(key[0], key[1], key[2], len(rows), failures.get(key, 0),
                          f"{mean['parts']:.2f}", mean["coarse_rand"], mean["coarse_f1"],
                          mean["fine_rand"], mean["fine_f1"],
                          f"{t:.0f}" if key[0] != "one part" else "-", held, share))
    humans = [r["human"] for r in shapes if "human" in r and len(r["human"]) == 2]
    if humans:
        lines.append(line("human (LOO)", None, None, len(humans), 0, "-",
                          statistics.fmean(h["coarse"]["rand"] for h in humans),
                          statistics.fmean(h["coarse"]["f1"] for h in humans),
                          statistics.fmean(h["fine"]["rand"] for h in humans),
                          statistics.fmean(h["fine"]["f1"] for h in humans), "-"))
    peak = max((r.get("peak_mb", 0.0) for r in shapes), default=0.0)
    lines.append(f"peak memory of a worker: {peak:.0f} MB")
    return "\n".join(lines)


def annotation_teams(data: Path) -> dict:
    """``{shape: {"team": [...], "score": [...]}}``: the participant and quality score of
    each annotation row, in row order (null score: a participant who annotated no
    gold-standard shape).

    Read from ``annotation_teams.json`` when the folder has it, else derived from the
    dataset's ``dataset.mat`` (its ``triplets`` rows, (participant, shape, annotation), are
    in annotation order) and ``QualityScores.mat``, as the fetched set has them.
    """
    derived = data / "annotation_teams.json"
    if derived.is_file():
        return json.loads(derived.read_text())
    from scipy.io import loadmat

    mat = loadmat(data / "dataset.mat")
    scores = loadmat(data / "QualityScores.mat")["scores"].ravel()
    names = [str(row[1][0]).removesuffix(".json") for row in mat["shape"]]
    teams: dict = {}
    for team, shape, _ in mat["triplets"].tolist():
        entry = teams.setdefault(names[shape - 1], {"team": [], "score": []})
        entry["team"].append(team)
        score = scores[team - 1]
        entry["score"].append(None if np.isnan(score) else float(score))
    return teams


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=None,
                        help="folder of the set (default: convexdecomp.data.fetch("
                        "'shape-structure'), downloaded once into the cache)")
    parser.add_argument("--every", type=int, default=1)
    parser.add_argument("--eps", type=float, nargs="+", default=[0.03, 0.06, 0.10])
    parser.add_argument("--cost", nargs="+", default=["length", "minima"])
    parser.add_argument("--modes", nargs="+", choices=list(MODES), default=list(MODES),
                        help="our rows: raw (the paper's cuts), refined (default of "
                        "decompose) and perceptual (parts='perceptual')")
    parser.add_argument("--no-pymunk", action="store_true")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default=None, help="append per-shape results (JSON lines)")
    parser.add_argument("--summarise", nargs="+", default=None, metavar="ROWS.jsonl")
    parser.add_argument("--figure", default=None, metavar="OUT.png",
                        help="draw human majority parts beside ours for --figure-shapes")
    parser.add_argument("--figure-shapes", nargs="+",
                        default=["camel-1", "elephant-1", "bird-1", "horse-1"])
    args = parser.parse_args()
    if args.summarise:
        results = [json.loads(line) for f in args.summarise for line in open(f)]
        print(summarise(results))
        return
    data = Path(args.data) if args.data else datasets.fetch("shape-structure")
    if args.figure:
        majority_figure(data, args.figure_shapes, Path(args.figure),
                        args.eps[0], args.cost[0], args.modes)
        return
    teams = annotation_teams(data)
    names = sorted(p.stem for p in (data / "JSON" / "Shapes").glob("*.json"))[:: args.every]
    jobs = [(str(data), n, {n: teams.get(n, {})}, args.eps, args.cost, args.modes,
             not args.no_pymunk)
            for n in names]
    results = []
    out = open(args.out, "a") if args.out else None  # noqa: SIM115
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        for k, result in enumerate(pool.map(evaluate, jobs, chunksize=2)):
            results.append(result)
            if out:
                out.write(json.dumps(result) + "\n")
                out.flush()
            if (k + 1) % 50 == 0:
                print(f"# {k + 1}/{len(jobs)} shapes, {time.perf_counter() - start:.0f} s",
                      flush=True)
    if out:
        out.close()
    print(summarise(results))



def majority_figure(data: Path, names: list[str], out: Path, eps: float, cost: str,
                    modes: list[str]) -> None:
    """Human majority parts (coarse) beside this project's parts in each of `modes`, one
    row per shape."""
    from convexdecomp.figures import Panel, compose
    from convexdecomp.io.writers import Drawing, Line, Poly, part_colors

    titles = {"raw": "the paper's cuts", "refined": "refined (default)",
              "perceptual": "perceptual"}
    panels = []
    for name in names:
        points, triangles = read_contour(data, name)
        labels = np.array(json.loads(
            (data / "JSON" / "Majority" / f"{name}.json").read_text())["majority"])
        human = coarse_parts(triangles, labels, points)
        polygon = Polygon(points)
        human_parts = [shapely.union_all([Polygon(points[t]) for t in triangles[human == k]])
                       for k in range(human.max() + 1)]
        rows = [("people (majority, coarse)", human_parts, [])]
        for mode in modes:
            result = decompose(polygon, epsilon=eps, cost=cost, **MODES[mode])
            rows.append((f"{titles[mode]}", list(result.parts),
                         [np.asarray(c.segment) for c in result.cuts]))
        size = 200
        scale = (size - 20) / max(np.ptp(points, axis=0))
        for k, (title, parts, cuts) in enumerate(rows):
            items = [Poly([np.asarray(g.exterior.coords)], color, "#333333", 0.8, "part")
                     for part, color in zip(parts, part_colors(len(parts)), strict=True)
                     for g in shapely.get_parts(part)]
            lines = [Line(c, "#e00000", 2.0, "cut") for c in cuts]
            width = int(np.ptp(points[:, 0]) * scale) + 20
            height = int(np.ptp(points[:, 1]) * scale) + 20
            drawing = Drawing(width, height, (scale, -10 / scale, -10 / scale, -1.0),
                              [("parts", items), ("cuts", lines)])
            panels.append(Panel(drawing, [name if k == 0 else "", title]))
    svg, image = compose(panels, 1 + len(modes))
    image.save(out)
    out.with_suffix(".svg").write_text(svg)


if __name__ == "__main__":
    main()
