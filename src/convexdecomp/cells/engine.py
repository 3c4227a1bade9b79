"""The solve-verify loop on cells: 3D solids, point sets and grids of any dimension, all
put on a grid first (:mod:`convexdecomp.solid.lattice`).

The same steps as the planar engine (DESIGN.md section 2), on a :class:`CellGraph`:

1. For every direction, the slab components are the Reeb nodes
   (:func:`~convexdecomp.cells.graph.slab_structure`), and :func:`mutex_node_pairs` finds
   the epsilon-mutex pairs, one central cell per node.
2. Candidate cuts are the cross-sections between two touching slab components (their
   cell faces). On a Reeb tree, "cut j separates pair i" is the Euler-interval test of
   :func:`tree_sides`; for each pair and direction, the cheapest separating cut on each
   of the pair's two branches becomes a column (DESIGN.md section 3, "Size"). A pair that
   no single cut separates (it sits across a hole: a Reeb cycle) gets a *path row*: some
   chosen cut must cross a shortest cell path between its two cells.
3. :func:`~convexdecomp.cover.solve_cover` picks the cheapest cuts (area cost), the cells
   are split along them, and each piece goes round again.
4. Each piece is verified by its hull before anything else: its concavity is the largest
   distance from a point of its convex hull to the piece (the Hausdorff measure CoACD
   uses; DESIGN.md section 5), and a piece within epsilon is final, so steps 1-3 run only
   on pieces that violate. In 3D a dent that level sets go around (a dimple, the inside
   of a cup) has no mutex pair in any direction, so a violating piece without pairs first
   gets the normal of the violating hull facet as one more direction (DESIGN.md section
   3, "Directions") and, if that finds no pair either, a plane cut through its deepest
   point (DESIGN.md section 4: planes through deep concavities).

Every split makes at least two non-empty pieces, so the loop ends. Pieces smaller than an
epsilon-cube (crossing staircase cuts leave such slivers) are merged back into the
neighbour they share most faces with.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .. import _core, threads
from ..arrays import groups
from ..clock import Clock
from ..cover import NODE_LIMIT, solve_cover
from ..mutex import mutex_node_pairs, tree_sides
from ..threads import thread_map
from .concavity import SolidField, cells_concavity, with_anchors
from .dissolve import dissolve_small_parts
from .graph import CellGraph, SlabStructure, slab_structure

#: Most mutex pairs (rows) and path rows per round.
MAX_PAIRS = 400
MAX_PATH_ROWS = 16
#: Planes through a deep concavity tried per cut, besides the axis planes through its
#: pocket (the least concave result wins).
PLANE_TRIES = 4
#: Cells and edges on which the candidate planes are ranked (every k-th of a piece's).
RANK_SAMPLE = 50_000

__all__ = ["CellCut", "CellDecomposition", "decompose_cells", "live_cuts", "merge_parts",
           "moved_cuts", "recut_parts"]


@dataclass(frozen=True)
class CellCut:
    """One chosen cut: the cell faces it removes, on the plane ``x . normal = offset``.

    `kind` is ``"reeb"`` for a slab cross-section chosen by the cover, ``"plane"`` for a
    plane through a deep concavity, ``"moved"`` for the faces a dissolved part left
    between two others (:mod:`~convexdecomp.cells.dissolve`; its plane fitted to them).
    """

    normal: np.ndarray
    offset: float
    edges: np.ndarray
    area: float
    kind: str


@dataclass
class CellDecomposition:
    """Part of every cell, the cuts, and each part's hull concavity (input units)."""

    part_of: np.ndarray
    cuts: list[CellCut]
    concavity: np.ndarray
    stats: dict = field(default_factory=dict)


#: Cells along a side of the smallest piece a cut may leave, at most: epsilon / 3 cells
#: where the lattice follows epsilon (its 7-bit rounding makes that up to 1.6 % over 3),
#: and no more where it is finer (a mesh's lattice is its shape's whatever epsilon: a
#: larger epsilon then leaves the same pieces to the same cuts and only stops sooner).
PIECE_SIDE_CELLS = 3.0 * (1 + 2.0**-6)


def smallest_piece(eps_abs: float, graph: CellGraph) -> int:
    """Fewest cells of a piece a cut may leave (slivers under it join a neighbour)."""
    return max(2, int(min(eps_abs / graph.cell_size, PIECE_SIDE_CELLS) ** graph.dim))


def decompose_cells(
    graph: CellGraph,
    eps_abs: float,
    directions: np.ndarray,
    *,
    method: str = "ilp",
    node_limit: int = NODE_LIMIT,
    deadline: float | None = None,
    max_parts: int | None = None,
    slack: float = 0.0,
    strategy: str = "planes",
    progress: Callable[[int, int, float], None] | None = None,
    field: SolidField | None = None,
) -> CellDecomposition:
    """Cut the cells of `graph` into parts whose hull concavity is at most `eps_abs`.

    Parameters
    ----------
    graph : CellGraph
        The cells; each connected component is decomposed on its own.
    eps_abs : float
        Concavity bound, in the units of `graph.points`.
    directions : (t, n) float
        Unit directions of the height functions.
    method, node_limit
        Passed to :func:`~convexdecomp.cover.solve_cover`.
    deadline : float, optional
        A ``time.perf_counter()`` value past which the run stops with
        :class:`~convexdecomp.errors.DecompositionTimeout`.
    max_parts : int, optional
        Join parts past epsilon until at most this many remain (:func:`merge_parts`).
    slack : float
        A piece is final when its lattice concavity is at most ``eps_abs - slack``: room
        for the lattice's own error when the cells stand for a finer shape (a mesh).
    strategy : {"planes", "reeb"}
        How a piece over the bound is cut. ``"planes"``: by the plane through its
        deepest pocket that leaves the least concave pieces (the axis planes, the
        directions and its hull's facet normal are tried), the mutex-pair cover where no
        plane splits it. ``"reeb"``: the paper's way first, the cover of the mutex pairs
        of every direction, and the plane only where the cover finds no pair.
    progress : callable, optional
        Called after every piece is measured with the parts done, the pieces still to
        measure and the worst concavity left (the largest of the pieces to go, by their
        parent's, or of the parts done when none is left; input units).
    field : SolidField, optional
        The collision-aware fit: a part is within the bound when its hull's surface is
        within it of this solid (the whole object, of which `graph` may be a piece),
        not of the part itself; the splits and joins are judged the same way. None: the
        paper's per-part measure.

    Examples
    --------
    >>> block = np.zeros((12, 4, 12), bool)
    >>> block[:, :, :4] = True; block[:4, :, 4:] = True  # an L in the x-z plane
    >>> from convexdecomp.directions import half_sphere_directions
    >>> result = decompose_cells(CellGraph.from_mask(block), 2.0,
    ...                          half_sphere_directions(3, 9))
    >>> len(result.concavity), bool(result.concavity.max() <= 2.0)
    (2, True)
    """
    clock = Clock(deadline)
    min_cells = smallest_piece(eps_abs, graph)
    bound = eps_abs - slack
    directions = np.asarray(directions, dtype=float)
    stats = {"rounds": 0, "pairs": 0, "path_rows": 0, "reeb_cuts": 0, "plane_cuts": 0,
             "facet_directions": 0, "unresolved": 0, "milp_calls": 0, "optimal": True,
             "gap": 0.0}
    n = len(graph.points)
    _, component = connected_components(
        _edge_graph(n, graph.edges),
        directed=False)
    # Each pending piece: its cells, the graph it was cut from and its ids there (a
    # piece's subgraph is taken from its parent's, not from the whole object's).
    # and the piece's concavity when the split that made it measured it already, else
    # None; the last is its parent's depth, for the progress report).
    pending = [(cells, graph, cells, None, np.inf) for cells in
               (np.nonzero(component == c)[0] for c in np.unique(component)[::-1])]
    accepted: list[np.ndarray] = []
    concavity: list[float] = []
    cuts: list[CellCut] = []
    while pending:
        cells, parent, local, found, _ = pending.pop()
        stats["rounds"] += 1
        if found is None:
            found = cells_concavity(parent, local, field)
        depth, deepest, normal = found.depth, found.point, found.normal
        clock.lap("verify")
        if progress is not None:
            left = [p[4] for p in pending] + ([] if depth <= bound else [depth])
            progress(len(accepted) + (depth <= bound), len(pending) + (depth > bound),
                     max(left) if left else max(concavity + [depth]))
        if depth <= bound:
            accepted.append(cells)
            concavity.append(depth)
            continue
        piece = parent.subgraph(local)
        found = with_anchors(piece, found)  # a split try measured it without them
        anchors = np.array([found.pocket, found.witness, deepest])
        planes = np.vstack([np.eye(piece.dim), directions, normal])
        parts, new_cuts, measured = [], [], None
        if strategy == "planes":
            parts, new_cuts, measured = _split_by_plane(piece, anchors, planes,
                                                        min_cells, depth, field)
        if len(parts) < 2:
            parts, new_cuts = _split_by_pairs(piece, eps_abs, directions, min_cells, method,
                                              node_limit, stats)
        if len(parts) < 2:
            stats["facet_directions"] += 1
            parts, new_cuts = _split_by_pairs(piece, eps_abs, normal[None], min_cells,
                                              method, node_limit, stats)
        if len(parts) < 2 and strategy == "reeb":
            parts, new_cuts, measured = _split_by_plane(piece, anchors, planes,
                                                        min_cells, depth, field)
        clock.lap("pairs and cover")
        if len(parts) < 2:
            stats["unresolved"] += 1
            accepted.append(cells)
            concavity.append(depth)
            continue
        for cut in new_cuts:
            cuts.append(CellCut(cut.normal, cut.offset, cells[cut.edges], cut.area, cut.kind))
            stats["plane_cuts"] += cut.kind == "plane"
        if measured is None or len(measured) != len(parts):
            measured = [None] * len(parts)
        pending.extend((cells[p], piece, p, f, depth)
                       for p, f in zip(reversed(parts), reversed(measured), strict=True))
    part_of = np.empty(len(graph.points), dtype=np.int64)
    for i, cells in enumerate(accepted):
        part_of[cells] = i
    part_of, concavity = merge_parts(graph, part_of, np.asarray(concavity, dtype=float),
                                     bound, max_parts, field)
    clock.lap("merge")
    part_of, concavity, dissolved = dissolve_small_parts(graph, part_of, concavity, bound,
                                                         field)
    part_of, concavity = _number_parts(graph, part_of, concavity)
    stats["dissolved"] = len(dissolved)
    clock.lap("dissolve")
    cuts = live_cuts(cuts, part_of)
    cuts += moved_cuts(graph, part_of, cuts)
    stats["reeb_cuts"] = sum(c.kind == "reeb" for c in cuts)
    stats["seconds"] = clock.totals
    return CellDecomposition(part_of, cuts, concavity, stats)


def _central_cells(piece: CellGraph, s: SlabStructure) -> np.ndarray:
    """For each node, its cell nearest the node's mean position (a representative well
    inside the branch, not on its rim)."""
    k = len(s.node_slab)
    count = np.bincount(s.cell_node, minlength=k)
    mean = np.column_stack([np.bincount(s.cell_node, weights=x, minlength=k) / count
                            for x in piece.points.T])
    dist = np.linalg.norm(piece.points - mean[s.cell_node], axis=1)
    nearest = np.full(k, np.inf)
    np.minimum.at(nearest, s.cell_node, dist)  # O(N): no sort per direction
    ties = np.nonzero(dist == nearest[s.cell_node])[0]
    central = np.full(k, len(dist))
    np.minimum.at(central, s.cell_node[ties], ties)  # lowest cell among equals
    return central


def merge_parts(graph: CellGraph, part_of: np.ndarray, concavity: np.ndarray,
                eps_abs: float, max_parts: int | None = None,
                field: SolidField | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Join touching parts while their union stays within `eps_abs`, widest contact
    first; then, if `max_parts` is given, keep joining the touching pair whose union has
    the least concavity until at most `max_parts` remain.

    The cover picks cuts per round, and cuts of neighbouring rounds or directions can
    leave two parts whose union is within epsilon after all: joining them removes a
    cut and a hull at no cost to the guarantee.

    Returns the new part of every cell (numbered by lowest cell) and each part's
    concavity (to `field`'s solid when given: the collision-aware fit).

    Examples
    --------
    >>> graph = CellGraph.from_mask(np.ones((6, 2, 2), bool))
    >>> part_of = np.repeat([0, 1, 2], 8)  # a straight bar cut twice
    >>> merge_parts(graph, part_of, np.zeros(3), 0.5)[0].tolist() == [0] * 24
    True
    """
    concavity = dict(enumerate(np.asarray(concavity, dtype=float).tolist()))
    # Parts touching only along an edge or a corner (a surface cell at a mesh's sharp
    # corner) have no face in common with anything: they may join by those contacts.
    sizes = np.bincount(part_of)
    min_cells = smallest_piece(eps_abs, graph)
    edges = np.concatenate([graph.edges, _corner_edges(graph, sizes[part_of] < min_cells)])
    cells = dict(enumerate(groups(part_of, len(concavity))))
    a, b = part_of[edges[:, 0]], part_of[edges[:, 1]]
    touching = a != b
    keys, shared = np.unique(np.column_stack(
        [np.minimum(a, b)[touching], np.maximum(a, b)[touching]]), axis=0, return_counts=True)
    contact: dict[int, dict[int, int]] = {p: {} for p in concavity}
    for (p, q), n in zip(keys.tolist(), shared.tolist(), strict=True):
        contact[p][q] = contact[q][p] = n
    failed: set[tuple[int, int]] = set()
    known: dict[tuple[int, int], float] = {}
    next_id = int(part_of.max()) + 1

    def measure(key: tuple[int, int]) -> float:
        both = np.sort(np.concatenate([cells[key[0]], cells[key[1]]]))
        return cells_concavity(graph, both, field).depth

    def union_depth(p: int, q: int) -> float:
        key = (min(p, q), max(p, q))
        if key not in known:
            known[key] = measure(key)
        return known[key]

    while len(concavity) > 1:
        pairs = sorted(((n, p, q) for p, row in contact.items() for q, n in row.items()
                        if p < q), key=lambda t: (-t[0], t[1], t[2]))
        if not pairs:
            break
        join = None
        for at, (_, p, q) in enumerate(pairs):  # widest contact first
            if (p, q) in failed:
                continue
            if (p, q) not in known:  # this pair and the next unknown ones, on the threads
                ahead = [(a, b) for _, a, b in pairs[at:] if (a, b) not in failed
                         and (a, b) not in known][:threads.THREADS]
                known.update(zip(ahead, thread_map(measure, ahead), strict=True))
            if union_depth(p, q) <= eps_abs:
                join = (p, q)
                break
            failed.add((p, q))
        if join is None and max_parts is not None and len(concavity) > max_parts:
            join = min(((p, q) for _, p, q in pairs), key=lambda k: (union_depth(*k), k))
        if join is None:
            break
        p, q = join
        r = next_id
        next_id += 1
        cells[r] = np.concatenate([cells.pop(p), cells.pop(q)])
        concavity[r] = known[(p, q)]
        del concavity[p], concavity[q]
        row: dict[int, int] = {}
        for old in (p, q):
            for other, n in contact.pop(old).items():
                if other in (p, q):
                    continue
                del contact[other][old]
                row[other] = row.get(other, 0) + n
        contact[r] = row
        for other, n in row.items():
            contact[other][r] = n
    part_of = part_of.copy()
    ids = sorted(concavity)
    for i, p in enumerate(ids):
        part_of[cells[p]] = i
    return _number_parts(graph, part_of, np.array([concavity[p] for p in ids]))


def _corner_edges(graph: CellGraph, selected: np.ndarray) -> np.ndarray:
    """(K, 2) pairs of a selected grid cell and a cell touching it only along an edge
    or at a corner."""
    if not selected.any():
        return np.empty((0, 2), dtype=np.int64)
    ids = np.full(np.asarray(graph.grid_shape) + 2, -1, dtype=np.int64)
    ids[tuple((graph.grid_index + 1).T)] = np.arange(len(graph.points))
    mine = np.nonzero(selected)[0]
    pairs = []
    for offset in np.ndindex(*([3] * graph.dim)):
        step = np.asarray(offset) - 1
        if np.abs(step).sum() < 2:  # itself, or a face neighbour (already an edge)
            continue
        other = ids[tuple((graph.grid_index[mine] + 1 + step).T)]
        found = other >= 0
        pairs.append(np.column_stack([mine[found], other[found]]))
    return np.concatenate(pairs)


def _split_by_pairs(piece, eps_abs, directions, min_cells, method, node_limit, stats):
    """One round: mutex pairs of every direction, their rows, the cover, the split."""
    structures = [slab_structure(piece, d) for d in directions]
    cell_a, cell_b, weight = [], [], []
    for s in structures:
        central = _central_cells(piece, s)
        size = np.bincount(s.cell_node, minlength=len(s.node_slab))

        def representative(nodes, heights, central=central):
            return central[nodes][:, None].astype(float)

        a, b, _ = mutex_node_pairs(s, eps_abs, representative)
        a, b = a[:, 0].astype(np.int64), b[:, 0].astype(np.int64)
        cell_a.append(a)
        cell_b.append(b)
        weight.append(np.minimum(size[s.cell_node[a]], size[s.cell_node[b]]))
    cell_a, cell_b = np.concatenate(cell_a), np.concatenate(cell_b)
    if not len(cell_a):
        return [np.arange(len(piece.points))], []
    pairs, first = np.unique(np.sort(np.column_stack([cell_a, cell_b]), axis=1), axis=0,
                             return_index=True)
    # Thin shells and noisy surfaces give thousands of pairs; the ones between the
    # biggest branches are kept (the loop comes back for the rest if they still matter).
    keep = np.argsort(-np.concatenate(weight)[first], kind="stable")[:MAX_PAIRS]
    pairs = pairs[np.sort(keep)]
    cell_a, cell_b = pairs[:, 0], pairs[:, 1]
    stats["pairs"] += len(pairs)

    # Rows of the tree test, and the columns it activates (per direction and pair, the
    # cheapest separating cut on each branch).
    blocks, active = [], []
    for s in structures:
        if not len(s.adjacency):  # the whole piece is one slab component
            blocks.append(np.zeros((len(pairs), 0), dtype=bool))
            active.append(np.zeros(0, dtype=bool))
            continue
        pos, size, far, bridge = tree_sides(len(s.node_slab), s.adjacency[:, 0],
                                            s.adjacency[:, 1])
        lo, hi = pos[far], pos[far] + size[far]
        at_a, at_b = pos[s.cell_node[cell_a]][:, None], pos[s.cell_node[cell_b]][:, None]
        beyond_a = (at_a >= lo) & (at_a < hi)
        beyond_b = (at_b >= lo) & (at_b < hi)
        sep = (beyond_a != beyond_b) & (bridge & (s.cut_cost > 0))[None]
        use = np.zeros(len(s.adjacency), dtype=bool)
        for branch in (beyond_a, beyond_b):
            cost = np.where(sep & branch, s.cut_cost[None], np.inf)
            best = cost.argmin(axis=1)
            found = np.isfinite(cost[np.arange(len(best)), best])
            use[best[found]] = True
        blocks.append(sep)
        active.append(use)

    # Pairs no single cut separates (across a hole): a path row each.
    lonely = ~np.logical_or.reduce([(b & u[None]).any(axis=1)
                                    for b, u in zip(blocks, active, strict=True)])
    path_hits = []
    if lonely.any():
        adjacency_graph = _edge_graph(len(piece.points), piece.edges)
        for i in np.nonzero(lonely)[0][:MAX_PATH_ROWS]:
            path = _shortest_path(adjacency_graph, cell_a[i], cell_b[i])
            hits = [_crossed(s, path) for s in structures]
            for use, hit in zip(active, hits, strict=True):
                use |= hit
            path_hits.append((i, hits))
        stats["path_rows"] += len(path_hits)
    matrix = np.concatenate([b[:, u] for b, u in zip(blocks, active, strict=True)], axis=1)
    for i, hits in path_hits:
        matrix[i] = np.concatenate([h[u] for h, u in zip(hits, active, strict=True)])
    costs = np.concatenate([s.cut_cost[u] for s, u in zip(structures, active, strict=True)])
    owner = np.concatenate([np.full(u.sum(), k) for k, u in enumerate(active)])
    index = np.concatenate([np.nonzero(u)[0] for u in active])
    keep = matrix.any(axis=1)  # a path inside one node of every direction: nothing to cut
    if not keep.any():
        return [np.arange(len(piece.points))], []
    solution = solve_cover(matrix[keep], costs, method=method, node_limit=node_limit)
    stats["milp_calls"] += solution.stats["milp_calls"]
    stats["optimal"] &= solution.optimal
    stats["gap"] = max(stats["gap"], solution.gap)

    removed = np.zeros(len(piece.edges), dtype=bool)
    cuts = []
    a, b = piece.edges[:, 0], piece.edges[:, 1]
    for k in np.unique(owner[solution.chosen]):
        s = structures[k]
        na, nb = s.cell_node[a], s.cell_node[b]
        for column in solution.chosen[owner[solution.chosen] == k]:
            lower, upper = s.adjacency[index[column]]
            here = ((na == lower) & (nb == upper)) | ((na == upper) & (nb == lower))
            removed |= here
            cuts.append(CellCut(s.direction, float(s.chord_height[index[column]]),
                                piece.edges[here], float(s.cut_cost[index[column]]), "reeb"))
    return _pieces(piece, removed, min_cells), cuts


def _split_by_plane(piece, anchors, normals, min_cells, depth: float, field=None,
                    tries: int = PLANE_TRIES, pockets: int = 2):
    """Split by a plane through one of `anchors`: the first `pockets` of them the piece's
    points where a cut should start (:class:`~convexdecomp.cells.concavity.Concavity`),
    then the deepest point of its hull.

    The planes normal to the first n of `normals` (the lattice axes) through those
    points are always tried: they cut the cells without a staircase, and an L's or a
    box's best cut is one of them. Of the others, the `tries` of least cut area per
    (smaller side's volume)^((n-1)/n) (sparsest cuts: through a neck, not shaving a rim)
    are tried. A try must leave two pieces of at least `min_cells` cells; the one whose
    worst piece is least concave wins, ties broken as the comments below say (then the
    earlier). `depth` is the piece's own concavity, `field` the solid the pieces' hulls
    are measured to (:func:`~convexdecomp.cells.concavity.part_concavity`). Returns the
    pieces, the cut and each piece's :class:`~convexdecomp.cells.concavity.Concavity`
    (measured to choose the plane); ([all cells], [], None) if none splits.
    """
    dim = piece.dim
    unit = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    anchors = np.atleast_2d(anchors)
    planes = anchors @ unit.T  # (anchors, normals): plane k is anchor k // t, normal k % t
    offsets = planes.ravel()
    normals = np.tile(unit, (len(anchors), 1))
    a, b = piece.edges[:, 0], piece.edges[:, 1]
    # The planes are ranked on every k-th cell and edge (a ranking, not a measure: a
    # million cells by a hundred planes would take most of the time here), the heights
    # taken once per normal, not per plane.
    step_cells = max(1, len(piece.points) // RANK_SAMPLE)
    step_edges = max(1, len(a) // RANK_SAMPLE)

    def above(cells: np.ndarray) -> np.ndarray:  # (cells, planes): above each plane
        return ((piece.points[cells] @ unit.T)[:, None, :] > planes).reshape(len(cells), -1)

    count = above(np.arange(0, len(piece.points), step_cells)).sum(axis=0) * step_cells
    straddle = (above(a[::step_edges]) != above(b[::step_edges])).sum(axis=0) * step_edges
    smaller = np.minimum(count, len(piece.points) - count)
    area = straddle * piece.cell_size ** (dim - 1) / np.abs(normals).sum(axis=1)
    score = area / np.maximum(smaller, 1) ** ((dim - 1) / dim)
    score = np.where(smaller >= min_cells, score, np.inf)
    t = len(normals) // len(anchors)
    always = np.zeros(len(score), dtype=bool)
    always[(np.arange(pockets)[:, None] * t + np.arange(dim)).ravel()] = True
    order = [k for k in np.concatenate([np.nonzero(always)[0],
                                        np.nonzero(~always)[0][np.argsort(score[~always],
                                                                         kind="stable")]])
             if np.isfinite(score[k])]

    sides: dict[int, tuple[np.ndarray, bytes]] = {}

    def side_of(k: int) -> tuple[np.ndarray, bytes]:  # each cell's side, and the split's key
        if k not in sides:
            side = piece.points @ normals[k] > offsets[k]
            sides[k] = side, np.packbits(side ^ side[0]).tobytes()
        return sides[k]

    def largest_first(parts: list[np.ndarray]) -> list[int]:  # the likely worst first
        return sorted(range(len(parts)), key=lambda i: -len(parts[i]))

    def split(side: np.ndarray):  # a try's pieces, and its largest piece's measure
        parts = _pieces(piece, None, min_cells, side)
        if len(parts) < 2:
            return parts, None
        return parts, cells_concavity(piece, parts[largest_first(parts)[0]], field)

    # The tries the loop below is likely to make (the axis planes through the pockets,
    # the first ranked planes and two to spare) are split, and their largest pieces
    # measured, on the worker threads first. Each try depends on the piece alone, so
    # the loop's choice is the same; only its work is done ahead.
    ahead = {}
    if threads.THREADS > 1:
        first = [k for k in order if always[k]] + [k for k in order if not always[k]][
            :tries + 2]
        keys = set()
        for k in first:
            side, key = side_of(k)
            if key not in keys:
                keys.add(key)
                ahead[k] = threads.workers().submit(split, side)
    best = None
    # Planes that part the cells alike (the axis planes through the pocket and the
    # witness often share a coordinate) are measured once: whether each split.
    seen: dict[bytes, bool] = {}
    for k in order:
        if not always[k] and tries == 0:
            break
        side, key = side_of(k)
        if key in seen:  # it gives the same pieces: it cannot win (the earlier one does)
            tries -= seen[key] and not always[k]
            continue
        parts, measured = ahead[k].result() if k in ahead else split(side)
        seen[key] = len(parts) >= 2
        if len(parts) < 2:  # a plane that only grazes thin walls into slivers
            continue
        tries -= not always[k]
        found = {}
        for n, i in enumerate(largest_first(parts)):
            found[i] = measured if n == 0 else cells_concavity(piece, parts[i], field)
            if best is not None and found[i].depth > best[0][0]:
                break
        worst = max(f.depth for f in found.values())
        if best is not None and worst > best[0][0]:
            continue  # it cannot win: its other pieces were not measured
        # Least concave worst piece; among equals, least air in the hulls (a torus cut
        # through its hole, not across its ring) or, where no plane makes the worst
        # piece any less concave than the piece (a ring must be opened first), the most
        # even split (not shaving a slab off a wall with a window, one at a time).
        key = (worst, max(map(len, parts)) if worst >= depth else
               sum(f.excess for f in found.values()))
        if best is None or key < best[0]:
            removed = side[a] != side[b]
            exact = removed.sum() * piece.cell_size ** (dim - 1) / np.abs(normals[k]).sum()
            cut = CellCut(normals[k], float(offsets[k]), piece.edges[removed],
                          float(exact), "plane")
            best = (key, parts, cut, [found[i] for i in range(len(parts))])
    for future in ahead.values():  # tries the loop did not need
        future.cancel()
    if best is None:
        return [np.arange(len(piece.points))], [], None
    return best[1], [best[2]], best[3]


def _pieces(piece: CellGraph, removed: np.ndarray | None, min_cells: int,
            side: np.ndarray | None = None) -> list[np.ndarray]:
    """Connected pieces once `removed` edges are gone; slivers under `min_cells` cells are
    merged into the neighbour they share most removed faces with. When the removed edges
    are those between the two sides of a plane (`side`: each cell's; `removed` may then
    be None, found only if there are slivers), the pieces are labelled on the grid."""
    if side is not None and piece.grid_index is not None:
        count, label = _side_components(piece, side)
    else:
        kept = piece.edges[~removed]
        count, label = connected_components(_edge_graph(len(piece.points), kept),
                                            directed=False)
    if count > 1 and np.bincount(label, minlength=count).min() < min_cells:
        if removed is None:
            removed = side[piece.edges[:, 0]] != side[piece.edges[:, 1]]
        count, label = _merge_slivers(piece.edges[removed], label, count, min_cells)
    return groups(label, count)


def _merge_slivers(cut: np.ndarray, label: np.ndarray, count: int, min_cells: int
                   ) -> tuple[int, np.ndarray]:
    """Each piece under `min_cells` cells goes to the neighbour it shares most `cut`
    faces with (the removed edges), all at once and again until none can; only toward a
    larger (size, id), so no two slivers swap. Returns the new count and labels."""
    while count > 1:
        sizes = np.bincount(label, minlength=count)
        la, lb = label[cut[:, 0]], label[cut[:, 1]]
        src, dst = np.concatenate([la, lb]), np.concatenate([lb, la])
        pick = (sizes[src] < min_cells) & (src != dst)
        pick &= (sizes[dst] > sizes[src]) | ((sizes[dst] == sizes[src]) & (dst > src))
        if not pick.any():
            break
        pairs, shared = np.unique(np.column_stack([src[pick], dst[pick]]), axis=0,
                                  return_counts=True)
        order = np.lexsort((-shared, pairs[:, 0]))
        pairs = pairs[order]
        first = np.concatenate([[True], pairs[1:, 0] != pairs[:-1, 0]])
        target = np.arange(count)
        target[pairs[first, 0]] = pairs[first, 1]
        for _ in range(count):  # follow chains of slivers to their final piece
            nxt = target[target]
            if np.array_equal(nxt, target):
                break
            target = nxt
        _, label = np.unique(target[label], return_inverse=True)
        count = int(label.max()) + 1
    return count, label


def _side_components(piece: CellGraph, side: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the cells on each side (face neighbours on the grid, as
    the cell graph's edges are), numbered by their lowest cell as scipy's graph
    components are (compiled: ``_core.side_components``, one pass over the cells).

    Examples
    --------
    >>> bar = CellGraph.from_mask(np.ones((4, 1, 1), bool))
    >>> _side_components(bar, np.array([True, False, False, True]))[1].tolist()
    [0, 1, 1, 2]
    """
    count, label = _core.side_components(np.ascontiguousarray(piece.grid_index),
                                         np.asarray(piece.grid_shape, dtype=np.int64),
                                         side.view(np.uint8))
    return int(count), label


def _edge_graph(n: int, edges: np.ndarray):
    """Sparse matrix of `n` cells joined by `edges` (for scipy's graph routines)."""
    return coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n)).tocsr()


def _shortest_path(graph, start: int, end: int) -> np.ndarray:
    """Cells of a shortest (fewest edges) path from `start` to `end`."""
    _, parent = breadth_first_order(graph, start, directed=False, return_predecessors=True)
    path = [end]
    while path[-1] != start:
        path.append(parent[path[-1]])
    return np.asarray(path[::-1], dtype=np.int64)


def _crossed(s: SlabStructure, path: np.ndarray) -> np.ndarray:
    """(M,) bool: the adjacencies of `s` that the cell path steps across."""
    nodes = s.cell_node[path]
    step = nodes[:-1] != nodes[1:]
    lo = np.minimum(nodes[:-1], nodes[1:])[step]
    hi = np.maximum(nodes[:-1], nodes[1:])[step]
    k = len(s.node_slab)
    adjacency_key = np.minimum(*s.adjacency.T) * k + np.maximum(*s.adjacency.T)
    return np.isin(adjacency_key, lo * k + hi)


def _number_parts(graph, part_of, concavity):
    """Number parts by their lowest cell, so the numbering does not depend on the order
    in which the loop finished them."""
    first = np.full(part_of.max() + 1, len(part_of))
    np.minimum.at(first, part_of, np.arange(len(part_of)))
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[part_of], concavity[order]


def recut_parts(graph: CellGraph, part_of: np.ndarray, concavity: np.ndarray,
                cuts: list[CellCut], which, slack, eps_abs: float, directions: np.ndarray,
                **options) -> tuple[np.ndarray, np.ndarray, list[CellCut]]:
    """Cut the parts `which` again, each held to ``eps_abs - slack[i]``: for parts that the
    lattice measured within the bound but whose hull, measured on the input's geometry,
    strays further (the lattice's error was larger than the slack it was given).

    `options` go to :func:`decompose_cells`. Returns the new part of every cell
    (numbered by lowest cell), each part's concavity, and the cuts with the new ones.

    Examples
    --------
    >>> block = np.zeros((12, 4, 12), bool)
    >>> block[:, :, :4] = True; block[:4, :, 4:] = True  # an L, taken as one part
    >>> graph = CellGraph.from_mask(block)
    >>> from convexdecomp.directions import half_sphere_directions
    >>> part_of, concavity, cuts = recut_parts(
    ...     graph, np.zeros(len(graph.points), int), np.array([2.0]), [], [0], [1.0], 3.0,
    ...     half_sphere_directions(3, 9))
    >>> int(part_of.max()) + 1, bool(concavity.max() <= 2.0), cuts[0].kind
    (2, True, 'plane')
    """
    part_of = part_of.copy()
    concavity = list(np.asarray(concavity, dtype=float))
    cuts = list(cuts)
    next_id = int(part_of.max()) + 1
    for part, extra in zip(np.asarray(which).tolist(), np.asarray(slack).tolist(),
                           strict=True):
        cells = np.nonzero(part_of == part)[0]
        again = decompose_cells(graph.subgraph(cells), eps_abs, directions, slack=extra,
                                **options)
        pieces = int(again.part_of.max()) + 1
        if pieces < 2:
            continue
        part_of[cells] = np.where(again.part_of == 0, part, next_id + again.part_of - 1)
        concavity[part] = float(again.concavity[0])
        concavity.extend(again.concavity[1:].tolist())
        next_id += pieces - 1
        cuts.extend(CellCut(c.normal, c.offset, cells[c.edges], c.area, c.kind)
                    for c in again.cuts)
    part_of, concavity = _number_parts(graph, part_of, np.asarray(concavity))
    return part_of, concavity, cuts


def moved_cuts(graph: CellGraph, part_of: np.ndarray, cuts: list[CellCut]
               ) -> list[CellCut]:
    """The faces between two parts that no cut in `cuts` holds (a dissolved part's cells
    went to two neighbours): one ``"moved"`` cut per pair of parts, on the plane fitted to
    the faces' centres (least squares).

    Examples
    --------
    >>> graph = CellGraph.from_mask(np.ones((4, 2, 2), bool))
    >>> [cut] = moved_cuts(graph, np.repeat([0, 1], 8), [])
    >>> (cut.normal.round(6) + 0.0).tolist(), round(cut.offset, 6), len(cut.edges)
    ([1.0, 0.0, 0.0], 2.0, 4)
    """
    n = len(graph.points)
    a, b = graph.edges[:, 0], graph.edges[:, 1]
    loose = part_of[a] != part_of[b]
    if cuts:
        held = np.concatenate([c.edges for c in cuts])
        loose &= ~np.isin(a * n + b, held[:, 0] * n + held[:, 1])
    if not loose.any():
        return []
    edges = graph.edges[loose]
    sides = np.sort(part_of[edges], axis=1)
    _, pair = np.unique(sides, axis=0, return_inverse=True)
    found = []
    for faces in groups(pair.ravel(), int(pair.max()) + 1):
        centres = 0.5 * (graph.points[edges[faces, 0]] + graph.points[edges[faces, 1]])
        middle = centres.mean(axis=0)
        normal = np.linalg.svd(centres - middle, full_matrices=False)[2][-1]
        normal *= np.sign(normal[np.argmax(np.abs(normal))])  # one sign, deterministic
        area = len(faces) * graph.cell_size ** (graph.dim - 1) / np.abs(normal).sum()
        found.append(CellCut(normal, float(middle @ normal), edges[faces], float(area),
                             "moved"))
    return found


def live_cuts(cuts: list[CellCut], part_of: np.ndarray) -> list[CellCut]:
    """Each cut keeps the faces that still lie between two parts (a sliver merged back
    across a cut undoes those faces); cuts with none left are dropped."""
    live = []
    for cut in cuts:
        apart = part_of[cut.edges[:, 0]] != part_of[cut.edges[:, 1]]
        if apart.any():
            share = apart.mean()
            live.append(CellCut(cut.normal, cut.offset, cut.edges[apart], cut.area * share,
                                cut.kind))
    return live
