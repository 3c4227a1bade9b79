"""Command line, thin over the API: ``convexdecomp decompose INPUT -o OUT``, ``path INPUT
--from X,Y --to X,Y``, ``batch INPUTS --out DIR``, ``robot IN.urdf -o OUT.urdf``,
``figures --data DIR --out OUT`` and ``view INPUT``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

# Start-up budget: only what the parser needs is imported here (numpy and shapely, no
# scipy); each command imports its engine, writers and extras inside its function.
from .batch.formats import FORMATS
from .costs import COSTS
from .cover import METHODS, NODE_LIMIT
from .errors import ConvexDecompError
from .io.files import atomic_write_bytes
from .io.readers import DEFAULT_MAX_PIXELS, MESH_SUFFIXES, is_solid_input
from .io.writers import LAYERS, OUTPUT_SUFFIXES, check_layers, write_labels, write_output
from .options import COLLIDER_MODES, PART_MODES, SOLID_FITS, SOLID_STRATEGIES
from .solid.exports import SOLID_OUTPUTS

__all__ = ["main", "build_parser", "EXAMPLES"]

#: The 2D view's slider steps (fractions of R).
VIEW_EPSILONS = (0.02, 0.04, 0.06, 0.08, 0.10, 0.12, 0.14, 0.16)
#: Example shapes shipped with the package (see the README for their credits).
EXAMPLES = ("fork-1.gif", "camel-1.gif", "glyph_B.geojson", "fuze.obj")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also used to test the documented flags)."""
    parser = argparse.ArgumentParser(
        prog="convexdecomp",
        description="Cut shapes into approximately convex parts with minimal total cut length "
        "(Liu, Liu & Latecki, CVPR 2010).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("decompose", help="decompose one image or polygon file")
    d.add_argument("input", help="binary image (PNG, GIF, BMP, TIFF) or GeoJSON / WKT file; "
                   "a 3D mesh (OBJ, STL, PLY, OFF, GLB, GLTF), a boolean grid or point set "
                   f"(.npy, .xyz); example:NAME for a bundled example ({', '.join(EXAMPLES)}), "
                   "SET:FILE for a file of a data set (e.g. mpeg7:camel-1.gif)")
    _add_shape_options(d, solid=True)
    d.add_argument("-o", "--output", action="append", default=[], metavar="OUT",
                   help=f"output file, format by suffix (2D: {', '.join(OUTPUT_SUFFIXES)}; "
                   f"3D: {', '.join(SOLID_OUTPUTS)}); may be given several times")
    d.add_argument("--labels", metavar="L.png", default=None,
                   help="images: write a 16-bit label image (0 = background, 1..k = parts)")
    d.add_argument("--layers", default="parts,cuts",
                   help="SVG/PNG: comma-separated layers among "
                   f"{','.join(LAYERS)} (default parts,cuts)")
    d.add_argument("--reeb-direction", type=float, default=90.0, metavar="DEGREES",
                   help="direction of the height function for the reeb layer (default 90: "
                   "the y axis, down the rows of an image)")
    d.add_argument("--pieces", metavar="P.json", default=None,
                   help="write convex pieces for a 2D physics engine (CCW, y up), each with "
                   "at most --max-vertices corners, covering the shape")
    d.add_argument("--max-vertices", type=int, default=8,
                   help="most corners of a --pieces polygon (default 8, Box2D's limit)")
    d.add_argument("--primitives", default="", metavar="KINDS",
                   help="--pieces: let parts become these primitives where one fits as well as "
                   "the polygons (comma-separated among circle,box; default none)")
    d.add_argument("--navmesh", metavar="N.json", default=None,
                   help="2D: write the navigation mesh: the parts split into convex polygons, "
                   "their shared edges (portals) and neighbours (docs/formats.md)")
    d.add_argument("--timeout", type=float, default=None,
                   help="seconds allowed to the decomposition (checked between stages)")
    d.add_argument("--force", action="store_true", help="overwrite existing output files")
    d.add_argument("--quiet", action="store_true",
                   help="3D: no progress line on stderr (it is drawn only on a terminal)")

    p = sub.add_parser("path", help="the shortest path inside a 2D shape between two points",
                       description="Decompose the shape (or read a navmesh JSON written by "
                       "'decompose --navmesh') and find the exact Euclidean shortest path "
                       "inside it; prints its length, writes it as GeoJSON with -o.")
    p.add_argument("input", help="a 2D input as for decompose, or a navmesh .json")
    p.add_argument("--from", dest="start", required=True, type=_point, metavar="X,Y",
                   help="start point, in the input's coordinates (an image's: x right, y down)")
    p.add_argument("--to", dest="goal", required=True, type=_point, metavar="X,Y",
                   help="goal point")
    p.add_argument("-o", "--output", default=None, metavar="PATH.geojson",
                   help="write the path as a GeoJSON Feature (LineString, its length)")
    _add_shape_options(p)
    p.add_argument("--timeout", type=float, default=None,
                   help="seconds allowed to the decomposition (checked between stages)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")

    f = sub.add_parser("figures", help="regenerate the paper's figures and an HTML gallery",
                       description="Figs. 7, 8, 10, 12 and a table from the MPEG-7 images, "
                       "as SVG and PNG, and OUT/index.html showing them all.")
    f.add_argument("--data", default=None,
                   help="folder of MPEG-7 images, CLASS-N.gif (default: the set of 'convexdecomp "
                   "data fetch mpeg7' if fetched, else the bundled examples)")
    f.add_argument("--polygons", default=None,
                   help="folder of polygons with holes for fig. 8 (default DATA/../polygons, else "
                   "the polygons shipped in the package)")
    f.add_argument("--out", required=True, help="output folder")
    f.add_argument("--gallery", type=int, default=None,
                   help="fig. 12: number of classes (default all)")
    f.add_argument("--timeout", type=float, default=120.0,
                   help="seconds allowed per decomposition (default 120)")
    f.add_argument("--force", action="store_true", help="overwrite an existing gallery")

    v = sub.add_parser("view", help="an HTML page of one result: a 2D shape with an epsilon "
                       "slider, or a mesh's hulls to turn and zoom")
    v.add_argument("input", help="image, polygon or mesh file, or example:NAME")
    v.add_argument("--epsilon", type=float, nargs="+", default=None,
                   help="2D: the slider's epsilon values (fractions of R; default 0.02, "
                   "0.04, ..., 0.16); 3D: one value")
    v.add_argument("--epsilon-coacd", type=float, default=None,
                   help="3D: the bound in CoACD's units (the mesh's longest side is 2)")
    v.add_argument("--out", default=None, help="output folder (default NAME-view)")
    v.add_argument("--no-open", action="store_true", help="do not open a browser")
    v.add_argument("--force", action="store_true", help="overwrite an existing page")

    b = sub.add_parser(
        "batch", help="decompose many inputs; resumable, on a process pool or Dask",
        description="Decompose every input (images, polygons, meshes, grids, point sets; a "
        "folder may mix them) into OUT, keeping each input's relative path; each input is "
        "written in the asked-for formats its kind has (2D: json geojson svg png labels; "
        "3D: json obj glb npy urdf xml hulls). "
        "OUT/manifest.jsonl records each input; running the same command again skips what "
        "is done. Exit status 0: all done; 1: some input failed or timed out; 2: bad options.")
    b.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="files, folders (searched recursively) or glob patterns")
    b.add_argument("--out", required=True, help="output folder")
    b.add_argument("-f", "--format", action="append", choices=FORMATS, default=None,
                   metavar="FORMAT",
                   help="output format per input, may be repeated (default json)")
    _add_shape_options(b, solid=True)
    b.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: the number of cores)")
    b.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on Dask: 'local' for a LocalCluster, or a scheduler address "
                   "such as tcp://host:8786 (needs convexdecomp[dask])")
    b.add_argument("--timeout", type=float, default=None,
                   help="seconds allowed per input; past it the input is recorded as timed out")
    b.add_argument("--force", action="store_true",
                   help="overwrite files in OUT that no earlier batch wrote")
    _add_robot_parser(sub)
    from .data import add_parser as add_data_parser

    add_data_parser(sub)
    return parser


def _add_robot_parser(sub) -> None:
    """``robot IN.urdf|IN.xml -o OUT``: every mesh of a robot made convex colliders."""
    from .robot.cache import CACHE_VARIABLE, default_cache_folder

    r = sub.add_parser(
        "robot", help="turn a URDF or MJCF robot into one with convex colliders",
        description="Decompose every collision mesh (or visual mesh) of a URDF or MJCF robot "
        "into convex colliders and write the robot with them: URDF collision elements become "
        "one per hull (OBJ files in meshes/LINK/ beside the output); MJCF mesh geoms get "
        "convex geoms beside them and turn visual-only. Everything else is kept; paths are "
        "rewritten to load from the output's folder. Exit status 2, with nothing written, "
        "on broken XML, a missing mesh or an unknown package.")
    r.add_argument("input", help="a URDF (.urdf) or MJCF (.xml) file")
    r.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the output robot (.urdf for a URDF, .xml for an MJCF), outside the "
                   "input's folder")
    r.add_argument("--from", dest="source", choices=("collision", "visual"),
                   default="collision", help="decompose the collision meshes (default) or "
                   "the visual meshes (robots that ship visual meshes alone)")
    r.add_argument("--colliders", choices=COLLIDER_MODES, default="hulls",
                   help="'hulls' (default); 'auto': a box, sphere, capsule or cylinder where "
                   "one fits within epsilon; 'primitives': also join parts one covers")
    _add_bound_options(r, "each mesh's R", "the robot's units (metres), after mesh scale",
                       coacd="each mesh's longest side")
    r.add_argument("--resolution", type=int, default=None,
                   help="cells along each mesh's longest side (default 120)")
    r.add_argument("--max-hulls", type=int, default=None,
                   help="at most this many hulls per mesh")
    r.add_argument("--max-hull-vertices", type=int, default=None,
                   help="simplify each hull to at most this many vertices, conservatively")
    r.add_argument("--jobs", type=int, default=None,
                   help="meshes decomposed in parallel, in worker processes (default: the "
                   "cores)")
    r.add_argument("--package", action="append", default=[], metavar="NAME=DIR",
                   help="where package://NAME/ is, if not above the robot file nor in "
                   "ROS_PACKAGE_PATH; may be repeated (tried first)")
    r.add_argument("--cache", default=None, metavar="DIR",
                   help="cache of decomposed meshes, by content hash (default "
                   f"${CACHE_VARIABLE}, else {default_cache_folder()})")
    r.add_argument("--no-cache", action="store_true",
                   help="neither read nor fill the cache")
    r.add_argument("--force", action="store_true", help="overwrite an existing output")
    r.add_argument("--quiet", action="store_true",
                   help="no progress bar on stderr (it is drawn only on a terminal)")


def _robot(args: argparse.Namespace) -> int:
    """``robot``: decompose a robot's meshes and write the robot with them."""
    from .robot import decompose_robot
    from .robot.paths import parse_package_option

    bar = None

    def progress(row, done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            from .batch.progress import Progress

            bar = Progress(total=total, unit="mesh")
        bar.finished("failed" if row.warning and not row.hulls else "done",
                     parts=row.hulls, seconds=row.seconds)

    show = not args.quiet and sys.stderr.isatty()
    try:
        packages = dict(parse_package_option(p) for p in args.package)
        report = decompose_robot(
            args.input, args.output, source=args.source, colliders=args.colliders,
            epsilon=args.epsilon, epsilon_abs=args.epsilon_abs,
            epsilon_coacd=args.epsilon_coacd, resolution=args.resolution,
            max_hulls=args.max_hulls, max_hull_vertices=args.max_hull_vertices,
            jobs=args.jobs, cache=False if args.no_cache else args.cache,
            packages=packages, force=args.force, progress=progress if show else None)
    except ConvexDecompError as exc:
        return _error(exc)
    finally:
        if bar is not None:
            bar.close()
    print(report.table())
    for warning in report.warnings:
        print(f"convexdecomp: warning: {warning}", file=sys.stderr)
    return 0


def _add_bound_options(parser: argparse.ArgumentParser, relative: str, units: str,
                       coacd: str | None) -> None:
    """The one concavity bound a run takes: --epsilon (a fraction of `relative`),
    --epsilon-abs (in `units`) or, in 3D, --epsilon-coacd (`coacd` taken as 2 long)."""
    bound = parser.add_mutually_exclusive_group()
    bound.add_argument("--epsilon", type=float, default=None,
                       help=f"concavity bound as a fraction of {relative} (default 0.06)")
    bound.add_argument("--epsilon-abs", type=float, default=None,
                       help=f"concavity bound in {units}")
    if coacd is not None:
        bound.add_argument("--epsilon-coacd", type=float, default=None,
                           help=f"concavity bound in CoACD's units ({coacd} is 2; CoACD's "
                           "default threshold is 0.05)")


def _add_shape_options(parser: argparse.ArgumentParser, solid: bool = False) -> None:
    """The decomposition options shared by ``decompose`` and ``batch``."""
    _add_bound_options(parser, "R", "input units (pixels for images)",
                       coacd="3D: the mesh's longest side" if solid else None)
    if solid:
        parser.add_argument("--resolution", type=int, default=None,
                            help="3D meshes: cells along the longest side (default 120, "
                            "whatever epsilon)")
        parser.add_argument("--cell-size", type=float, default=1.0,
                            help="boolean grids (.npy): side of one cell (default 1)")
        parser.add_argument("--max-hulls", type=int, default=None,
                            help="3D: join the least concave touching parts until at most "
                            "this many hulls remain")
        parser.add_argument("--strategy", choices=SOLID_STRATEGIES, default="planes",
                            help="3D: how a part over epsilon is cut: 'planes' (default) "
                            "through its deepest pocket, or 'reeb', the paper's mutex-pair "
                            "cover first")
        parser.add_argument("--fit", choices=SOLID_FITS, default=None,
                            help="3D: what epsilon bounds: 'solid' (default for meshes): no "
                            "hull sticks out of the solid by more than epsilon and the hulls "
                            "cover it (collision-aware); 'part' (default for grids and point "
                            "sets): every hull within epsilon of its own part")
        parser.add_argument("--colliders", choices=COLLIDER_MODES,
                            default="hulls",
                            help="3D meshes: 'auto' puts a box, sphere, capsule or cylinder "
                            "on each part where one fits within epsilon, the hull elsewhere; "
                            "'primitives' also joins parts one primitive covers (default "
                            "'hulls'); URDF, MJCF and GLB (OMI physics) carry them")
        parser.add_argument("--disjoint", action="store_true",
                            help="3D meshes: clip overlapping hulls apart by a plane between "
                            "their parts where that keeps the fit (the overlap left is in "
                            "the JSON's overlap_volume)")
        parser.add_argument("--max-hull-vertices", type=int, default=None,
                            help="3D: simplify each hull to at most this many vertices, "
                            "conservatively (it still contains its part)")
    parser.add_argument("--directions", type=int, default=None,
                        help="number of height-function directions (default 16 in 2D, "
                        "33 in 3D)")
    parser.add_argument("--method", choices=METHODS, default="ilp",
                        help="exact set-cover MILP (default) or the paper's LP then greedy")
    parser.add_argument("--cost", choices=COSTS, default="length",
                        help="what a cut costs: its length (the paper, default) or 'minima': "
                        "length discounted at concave boundary (minima + short-cut rules)")
    parser.add_argument("--no-refine", dest="refine", action="store_false",
                        help="2D: keep the cover's cuts where they are (default: slide each "
                        "to the concave corners near its ends while its parts hold)")
    parser.add_argument("--parts", choices=PART_MODES, default="epsilon",
                        help="2D: 'epsilon' (default) keeps every part within epsilon; "
                        "'perceptual' joins parts across cuts people would not make "
                        "(joined parts may exceed epsilon, reported)")
    parser.add_argument("--node-limit", type=int, default=NODE_LIMIT,
                        help="most branch-and-bound nodes of one cover (default "
                        f"{NODE_LIMIT:,}): a work limit, so results do not depend on load")
    parser.add_argument("--invert", action="store_true",
                        help="images: the shape is the dark pixels")
    parser.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS,
                        help="images with more pixels are refused (default "
                        f"{DEFAULT_MAX_PIXELS:,}, Pillow's limit)")
    parser.add_argument("--max-memory", default=None, metavar="SIZE",
                        help="memory budget such as 4G or 512M: an array that would be "
                        "larger is refused before it is built (default: half of this "
                        "machine's memory)")
    parser.add_argument("--simplify", type=float, default=None,
                        help="boundary simplification tolerance (images: pixels, default 0.5)")


def _shape_options(args: argparse.Namespace) -> dict:
    options = {"epsilon": args.epsilon, "epsilon_abs": args.epsilon_abs,
               "method": args.method, "node_limit": args.node_limit, "invert": args.invert,
               "simplify": args.simplify, "cost": args.cost, "refine": args.refine,
               "parts": args.parts, "max_pixels": args.max_pixels,
               "max_memory": args.max_memory}
    if args.directions is not None:
        options["directions"] = args.directions
    return options


def _error(exc: ConvexDecompError) -> int:
    """Report a user-facing error in one line; exit status 2."""
    print(f"convexdecomp: error: {exc}", file=sys.stderr)
    return 2


def resolve_input(name: str) -> str:
    """A path, ``example:NAME`` for one of the examples shipped with the package, or
    ``SET:FILE`` for a file of a data set (see :func:`convexdecomp.data.resolve`)."""
    from .data import resolve

    return resolve(name)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input or options)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "data":
        from .data import run

        return run(args)
    if args.command == "batch":
        return _batch(args)
    if args.command in ("figures", "view"):
        return _pictures(args)
    if args.command == "path":
        return _path(args)
    if args.command == "robot":
        return _robot(args)
    outputs = [Path(o) for o in args.output] + [Path(p) for p in (args.labels, args.pieces,
                                                                  args.navmesh) if p]
    try:
        args.input = resolve_input(args.input)
        if is_solid_input(args.input):
            return _decompose_solid(args)
        if args.disjoint:
            raise ConvexDecompError(f"--disjoint clips a mesh's 3D hulls apart; "
                                    f"{args.input!r} is 2D: drop --disjoint")
        for out in args.output:
            if Path(out).suffix.lower() not in OUTPUT_SUFFIXES:
                raise ConvexDecompError(
                    f"output {out!r}: unknown suffix, must be one of {', '.join(OUTPUT_SUFFIXES)}")
        layers = check_layers([n.strip() for n in args.layers.split(",") if n.strip()])
        if args.pieces:
            from .physics import check_max_vertices, check_primitives

            check_max_vertices(args.max_vertices)
            args.primitives = check_primitives([k.strip() for k in args.primitives.split(",")
                                                if k.strip()])
        _refuse_existing(outputs, args.force)
        if Path(args.input).resolve() in [o.resolve() for o in outputs]:
            raise ConvexDecompError("an output has the same path as the input")
        from .api import decompose

        result = decompose(args.input, timeout=args.timeout, **_shape_options(args))
        for out in args.output:
            write_output(result, out, layers=layers, reeb_direction=args.reeb_direction)
        if args.labels:
            write_labels(result, args.labels)
        if args.pieces:
            from .physics import convex_pieces, pieces_document

            document = pieces_document(result, convex_pieces(result, args.max_vertices,
                                                             primitives=args.primitives))
            atomic_write_bytes(args.pieces, json.dumps(document).encode())
        if args.navmesh:
            result.navmesh.save(args.navmesh, force=True)  # refused above unless --force
    except ConvexDecompError as exc:
        return _error(exc)
    print(f"{Path(args.input).name}: {len(result.parts)} parts, {len(result.cuts)} cuts, "
          f"cut length {result.total_cut_length / result.R:.3f} R, "
          f"max depth {result.max_depth:.4f} R (epsilon {result.epsilon:.4f}), "
          f"{result.seconds:.2f} s")
    deep = result.part_depth > result.epsilon * (1 + 1e-6)
    if deep.any() and args.parts == "perceptual":
        print(f"perceptual parts: {result.solver.get('perceptual_joins', 0)} joins across "
              f"weak cuts; {int(deep.sum())} parts deeper than epsilon (up to "
              f"{result.part_depth.max():.4f} R)")
    elif deep.any():
        print(f"convexdecomp: warning: {int(deep.sum())} of {len(result.parts)} parts are "
              f"deeper than epsilon (up to {result.part_depth.max():.4f} R); no cut that "
              "would fix them was found", file=sys.stderr)
        return 1
    return 0


def _point(text: str) -> tuple[float, float]:
    """An X,Y point from the command line."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a point X,Y (two numbers and a "
                                         "comma, e.g. 12.5,40)") from None
    return x, y


def _path(args: argparse.Namespace) -> int:
    """``path``: the shortest path between two points of a 2D shape or navmesh."""
    try:
        args.input = resolve_input(args.input)
        if args.output:
            _refuse_existing([Path(args.output)], args.force)
        if is_solid_input(args.input):
            raise ConvexDecompError(f"path is for 2D shapes; {args.input!r} is 3D")
        from .planar.paths import NavMesh, is_navmesh_file

        if is_navmesh_file(args.input):
            mesh = NavMesh.load(args.input)
        else:
            from .api import decompose

            mesh = decompose(args.input, timeout=args.timeout, **_shape_options(args)).navmesh
        path = mesh.shortest_path(args.start, args.goal)
        if args.output:
            feature = {"type": "Feature",
                       "geometry": {"type": "LineString",
                                    "coordinates": [list(c) for c in path.coords]},
                       "properties": {"kind": "path", "length": path.length}}
            atomic_write_bytes(args.output, json.dumps(feature).encode())
    except ConvexDecompError as exc:
        return _error(exc)
    print(f"{Path(args.input).name}: path of length {path.length:.6g} with "
          f"{len(path.coords) - 2} bends")
    return 0


def _refuse_existing(outputs: list[Path], force: bool) -> None:
    """Stop before any work if an output file exists and `force` is not given."""
    existing = [str(o) for o in outputs if o.exists()]
    if existing and not force:
        raise ConvexDecompError(
            f"output {', '.join(existing)} already exists; pass --force to overwrite")


def _decompose_solid(args: argparse.Namespace) -> int:
    """``decompose`` for a mesh, a grid or a point set."""
    from .io.readers import MESH_SUFFIXES
    from .solid import decompose_solid
    from .solid.exports import check_output_path, write_solid_output
    from .solid.hull_simplify import simplify_hull
    from .solid.voxels import load_mesh

    for flag, given in (("--labels", args.labels), ("--pieces", args.pieces),
                        ("--navmesh", args.navmesh), ("--invert", args.invert),
                        ("--simplify", args.simplify)):
        if given:
            raise ConvexDecompError(f"{flag} is for 2D inputs; {args.input!r} is 3D")
    kinds = [check_output_path(o) for o in args.output]
    _refuse_existing([Path(o) for o, k in zip(args.output, kinds, strict=True)
                      if k != "folder"], args.force)
    _check_max_hull_vertices(args)
    options = {"epsilon": args.epsilon, "epsilon_abs": args.epsilon_abs,
               "epsilon_coacd": args.epsilon_coacd, "resolution": args.resolution,
               "cell_size": args.cell_size, "method": args.method,
               "node_limit": args.node_limit, "max_hulls": args.max_hulls,
               "timeout": args.timeout, "max_memory": args.max_memory,
               "strategy": args.strategy, "fit": args.fit,
               "colliders": args.colliders, "disjoint": args.disjoint}
    if args.directions is not None:
        options["directions"] = args.directions
    # URDF and MJCF carry the input mesh as their visual: read it once, for both uses.
    visual = (load_mesh(args.input) if Path(args.input).suffix.lower() in MESH_SUFFIXES
              and any(k in (".urdf", ".xml", ".glb") for k in kinds) else None)
    line = _ProgressLine(sys.stderr, Path(args.input).name, quiet=args.quiet)
    try:
        result = decompose_solid(args.input if visual is None else visual,
                                 progress=line if line.enabled else None, **options)
    finally:
        line.close()
    if args.max_hull_vertices is not None:
        result = result.with_hulls([simplify_hull(h, args.max_hull_vertices)
                                    for h in result.hulls])
    written: set[Path] = set()
    for out in args.output:
        written.update(write_solid_output(result, out, visual=visual, force=args.force,
                                          written=written))
    vertices = max((len(h.vertices) for h in result.hulls), default=0)
    if "warning" in result.metadata:
        print(f"convexdecomp: warning: {result.metadata['warning']}", file=sys.stderr)
    print(f"{Path(args.input).name}: {result.n_parts} hulls (at most {vertices} vertices "
          f"each), {len(result.cuts)} cuts, max concavity {result.max_concavity:.4f} R "
          f"(epsilon {result.epsilon:.4f}), {result.seconds:.2f} s")
    return 0


class _ProgressLine:
    """One progress line on `stream`, rewritten in place (carriage return), drawn only
    when the stream is a terminal and not `quiet`, at most every `every` seconds (a
    display rate: the result does not depend on it)."""

    def __init__(self, stream, label: str, quiet: bool = False, every: float = 0.1):
        isatty = getattr(stream, "isatty", None)
        self.enabled = not quiet and bool(isatty and isatty())
        self.stream, self.label, self.every = stream, label, every
        self.drawn, self._last = False, None

    def __call__(self, update) -> None:
        import time

        now = time.monotonic()
        if self._last is not None and now - self._last < self.every:
            return
        self._last = now
        what = (f"{update.parts} parts done, {update.pending} to go" if update.stage ==
                "cutting" else f"{update.parts} parts, building and joining hulls")
        self.stream.write(f"\r{self.label}: {what}, worst concavity left "
                          f"{update.worst:.4f} R\x1b[K")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        """Clear the line, if one was drawn."""
        if self.drawn:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self.drawn = False


def _pictures(args: argparse.Namespace) -> int:
    from .figures import make_figures, make_view

    try:
        if args.command == "figures":
            out = Path(args.out)
        else:
            args.input = resolve_input(args.input)
            out = Path(args.out or f"{Path(args.input).stem}-view")
        if (out / "index.html").exists() and not args.force:
            raise ConvexDecompError(f"{out / 'index.html'} already exists; pass --force to "
                                    "overwrite it, or choose another --out")
        if args.command == "figures":
            figures = make_figures(args.data, out, polygons=args.polygons,
                                   gallery=args.gallery, timeout=args.timeout,
                                   log=lambda line: print(line, file=sys.stderr, flush=True))
            drawn = sum(len(f.panels) for f in figures)
            if not drawn:
                notes = "; ".join(n for f in figures for n in f.notes[:1])
                print(f"convexdecomp: error: no figure could be drawn ({notes})",
                      file=sys.stderr)
                return 1
            print(f"{drawn} panels in {len(figures)} figures; open {out / 'index.html'}")
            return 0
        if is_solid_input(args.input):
            page = _solid_view(args, out)
        else:
            if args.epsilon_coacd is not None:
                raise ConvexDecompError("--epsilon-coacd is for 3D inputs; give --epsilon")
            page = make_view(args.input, out, epsilons=tuple(args.epsilon or VIEW_EPSILONS))
    except ConvexDecompError as exc:
        return _error(exc)
    print(f"wrote {page}")
    if not args.no_open:
        _open_in_browser(page)
    return 0


def _solid_view(args: argparse.Namespace, out: Path) -> Path:
    """``view`` of a mesh, grid or point set: the hulls over the mesh, in WebGL."""
    from .solid import decompose_solid
    from .solid.voxels import load_mesh
    from .viewer import write_hull_viewer

    if args.epsilon is not None and len(args.epsilon) != 1:
        raise ConvexDecompError("a 3D view takes one --epsilon (or --epsilon-coacd)")
    mesh = (load_mesh(args.input) if Path(args.input).suffix.lower() in MESH_SUFFIXES
            else None)
    result = decompose_solid(args.input if mesh is None else mesh,
                             epsilon=args.epsilon[0] if args.epsilon else None,
                             epsilon_coacd=args.epsilon_coacd)
    if result.dim != 3:
        raise ConvexDecompError(f"the viewer shows 3D results; {args.input!r} is "
                                f"{result.dim}D (write JSON with decompose instead)")
    return write_hull_viewer(result, mesh, out, title=Path(args.input).name)


def _open_in_browser(page: Path) -> None:
    """Open the page where a desktop is there to show it; otherwise just say where it is."""
    import os
    import webbrowser

    has_screen = sys.platform in ("darwin", "win32") or os.environ.get(
        "DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if has_screen and webbrowser.open(page.resolve().as_uri()):
        return
    print("no browser to open here; open the file above in one", file=sys.stderr)


def _check_max_hull_vertices(args: argparse.Namespace) -> None:
    if args.max_hull_vertices is not None and args.max_hull_vertices < 8:
        raise ConvexDecompError(f"--max-hull-vertices must be at least 8, got "
                                f"{args.max_hull_vertices}")


def _batch(args: argparse.Namespace) -> int:
    from .batch import run_batch

    options = {**_shape_options(args), "epsilon_coacd": args.epsilon_coacd,
               "resolution": args.resolution, "cell_size": args.cell_size,
               "max_hulls": args.max_hulls, "max_hull_vertices": args.max_hull_vertices,
               "strategy": args.strategy, "fit": args.fit,
               "colliders": args.colliders, "disjoint": args.disjoint}
    try:
        _check_max_hull_vertices(args)
        summary = run_batch(
            args.inputs, args.out, options=options,
            formats=tuple(args.format or ["json"]), workers=args.workers,
            scheduler=args.scheduler, timeout=args.timeout, force=args.force,
        )
    except ConvexDecompError as exc:
        return _error(exc)
    except KeyboardInterrupt:
        print("convexdecomp: interrupted; finished inputs are kept, run the same command "
              "again to resume", file=sys.stderr)
        return 130
    print(summary.table)
    for path, error in summary.failures[:20]:
        print(f"failed: {path}: {error}", file=sys.stderr)
    if len(summary.failures) > 20:
        print(f"... and {len(summary.failures) - 20} more; see {args.out}/manifest.jsonl",
              file=sys.stderr)
    return 0 if summary.ok else 1


if __name__ == "__main__":
    sys.exit(main())
