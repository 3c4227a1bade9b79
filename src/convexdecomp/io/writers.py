"""Writers: JSON (the contract), GeoJSON, SVG and PNG pictures, 16-bit label images.

SVG and PNG come from one drawing: a list of filled polygons and stroked lines in input
coordinates, mapped to the canvas by one transform, so both show the same thing. Image
inputs keep y pointing down (as the image); polygon inputs are drawn with y up.
"""

from __future__ import annotations

import colorsys
import io
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from ..errors import ParameterError
from .files import atomic_write_bytes, plain

if TYPE_CHECKING:  # annotations only: the writers take a result, it knows none of them
    from ..planar.result import PlanarResult

__all__ = [
    "write_output", "write_labels", "OUTPUT_SUFFIXES", "part_colors", "label_image",
    "drawing_of", "to_svg", "to_png", "to_image", "render", "LAYERS", "DEFAULT_LAYERS",
    "Drawing", "check_layers", "json_contract", "geojson_features", "polygons_geojson",
    "Splice",
]

OUTPUT_SUFFIXES = (".json", ".geojson", ".svg", ".png")


def part_colors(count: int) -> list[str]:
    """`count` distinct colours (golden-angle hues), as #rrggbb.

    Examples
    --------
    >>> part_colors(2)
    ['#e4a26b', '#6be4c5']
    """
    colors = []
    for i in range(count):
        r, g, b = colorsys.hls_to_rgb((0.075 + i * 0.381966) % 1.0, 0.66, 0.7)
        colors.append(f"#{int(r * 255):02x}{int(g * 255):02x}{int(b * 255):02x}")
    return colors


#: Layers a picture can show, in drawing order; parts and cuts by default.
LAYERS = ("parts", "navmesh", "hulls", "reeb", "skeleton", "graph", "cuts")
DEFAULT_LAYERS = ("parts", "cuts")


@dataclass
class Poly:
    """A filled and/or stroked polygon (first ring outer, the rest holes)."""

    rings: list[np.ndarray]
    fill: str | None
    stroke: str | None
    width: float
    cls: str
    dashed: bool = False


@dataclass
class Line:
    """A stroked polyline, (k, 2) points."""

    points: np.ndarray
    stroke: str
    width: float
    cls: str
    dashed: bool = False


@dataclass
class Dot:
    """A filled circle of `radius` canvas pixels."""

    center: np.ndarray
    radius: float
    fill: str
    cls: str


@dataclass
class Drawing:
    """Layers of polygons, polylines and dots in input coordinates, and the one transform
    to the canvas, so that SVG and PNG show the same thing."""

    width: int
    height: int
    transform: tuple[float, float, float, float]  # scale, x0, y0, flip (1 or -1)
    layers: list[tuple[str, list]]

    def map(self, xy: np.ndarray) -> np.ndarray:
        scale, x0, y0, flip = self.transform
        xy = np.asarray(xy, dtype=float)
        out = np.empty_like(xy)
        out[..., 0] = (xy[..., 0] - x0) * scale
        out[..., 1] = (xy[..., 1] - y0) * scale if flip > 0 else self.height - (
            xy[..., 1] - y0) * scale
        return out

    def items(self, cls: str) -> list:
        """Every primitive of class `cls` (for tests and figures)."""
        return [item for _, items in self.layers for item in items if item.cls == cls]


def check_layers(layers) -> tuple[str, ...]:
    """`layers` as a tuple, or ParameterError naming the first one not in LAYERS.

    Examples
    --------
    >>> check_layers(["parts", "graph"])
    ('parts', 'graph')
    """
    unknown = [name for name in layers if name not in LAYERS]
    if unknown:
        raise ParameterError(f"layer {unknown[0]!r} is not known, must be among "
                             f"{', '.join(LAYERS)}")
    return tuple(layers)


def drawing_of(result: PlanarResult, *, layers=DEFAULT_LAYERS, reeb_direction=None,
               size: int = 480, margin: int = 10) -> Drawing:
    """The picture of a decomposition, with the chosen `layers` (see LAYERS).

    Parameters
    ----------
    result : PlanarResult
    layers : sequence of str
        Among ``LAYERS``: parts in distinct colours, cuts in red, the navigation mesh's
        convex polygons (thin grey), each part's convex hull (dashed), the convex graph
        (nodes at part anchors, edges through cut midpoints), the skeleton, and the Reeb
        graph of `reeb_direction`.
    reeb_direction : (2,) float or angle in degrees, optional
        Height-function direction for the "reeb" layer (default: 90 degrees, the y axis,
        which is down the rows of an image).
    size : int
        Longest side of the canvas, in pixels.

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> u = decompose([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])
    >>> drawing = drawing_of(u, layers=("parts", "cuts", "graph"))
    >>> len(drawing.items("part")), len(drawing.items("cut")), len(drawing.items("graph-node"))
    (3, 2, 3)
    """
    check_layers(layers)
    minx, miny, maxx, maxy = result.shape.bounds
    span = max(maxx - minx, maxy - miny, 1e-12)
    scale = (size - 2 * margin) / span
    width = int(np.ceil((maxx - minx) * scale)) + 2 * margin
    height = int(np.ceil((maxy - miny) * scale)) + 2 * margin
    flip = 1.0 if result.metadata.get("kind") == "image" else -1.0
    x0, y0 = minx - margin / scale, miny - margin / scale
    build = {
        "parts": lambda: [
            Poly(_rings(part), color, "#333333", 0.8, "part")
            for part, color in zip(result.parts, part_colors(len(result.parts)), strict=True)],
        "navmesh": lambda: [Poly(_rings(polygon), None, "#555555", 0.5, "navmesh")
                            for polygon in result.navmesh.polygons],
        "hulls": lambda: [Poly(_rings(hull), None, "#1f3fbf", 1.2, "hull", dashed=True)
                          for hull in result.hulls],
        "reeb": lambda: _reeb_items(result, reeb_direction),
        "skeleton": lambda: [Line(np.asarray(line.coords), "#0a7d32", 2.5, "skeleton")
                             for line in result.skeleton.geoms],
        "graph": lambda: [Line(np.asarray(line.coords), "#111111", 1.2, "graph-edge")
                          for line in result.skeleton.geoms]
        + [Dot(point, 4.0, "#111111", "graph-node") for point in result.part_anchors],
        "cuts": lambda: [Line(np.asarray(c.segment), "#e00000", 2.0, "cut")
                         for c in result.cuts],
    }
    chosen = [(name, build[name]()) for name in LAYERS if name in layers]
    return Drawing(width, height, (scale, x0, y0, flip), chosen)


def _rings(polygon) -> list[np.ndarray]:
    return [np.asarray(polygon.exterior.coords)] + [np.asarray(r.coords)
                                                    for r in polygon.interiors]


def _reeb_items(result: PlanarResult, direction) -> list:
    graphs = result.reeb_graphs(direction)
    arcs = [Line(arc, "#7b2cbf", 1.6, "reeb-arc") for g in graphs for arc in g.arcs]
    nodes = [Dot(p, 3.0, "#7b2cbf", "reeb-node") for g in graphs for p in g.critical_points]
    return arcs + nodes


def to_svg(drawing: Drawing, position: tuple[int, int] | None = None) -> str:
    """SVG text of a drawing: one ``<g>`` per layer, elements classed by kind.

    With `position` (x, y) the ``<svg>`` element is placed there, to be nested in a
    larger picture (:func:`convexdecomp.figures.compose`).
    """
    at = f'x="{position[0]}" y="{position[1]}" ' if position is not None else ""
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" {at}width="{drawing.width}" '
           f'height="{drawing.height}" viewBox="0 0 {drawing.width} {drawing.height}">',
           f'<rect width="{drawing.width}" height="{drawing.height}" fill="white"/>']
    for name, items in drawing.layers:
        out.append(f'<g id="{name}">')
        counters: dict[str, int] = {}
        for item in items:
            index = counters[item.cls] = counters.get(item.cls, -1) + 1
            out.append(_svg_element(drawing, item, index))
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out)


def _svg_element(drawing: Drawing, item, index: int) -> str:
    head = f'class="{item.cls}" data-id="{index}"'
    if isinstance(item, Dot):
        x, y = drawing.map(item.center)
        return f'<circle {head} cx="{x:.2f}" cy="{y:.2f}" r="{item.radius}" fill="{item.fill}"/>'
    dash = ' stroke-dasharray="5,3"' if item.dashed else ""
    if isinstance(item, Poly):
        d = " ".join("M " + _svg_points(drawing.map(r), " L ") + " Z" for r in item.rings)
        return (f'<path {head} d="{d}" fill="{item.fill or "none"}" fill-rule="evenodd" '
                f'stroke="{item.stroke or "none"}" stroke-width="{item.width}"{dash}/>')
    points = _svg_points(drawing.map(item.points), " ")
    return (f'<polyline {head} points="{points}" fill="none" stroke="{item.stroke}" '
            f'stroke-width="{item.width}" stroke-linecap="round" stroke-linejoin="round"{dash}/>')


def _svg_points(xy: np.ndarray, separator: str) -> str:
    """"x,y" of each (k, 2) point to 2 decimals, joined by `separator`: one %-format of
    all the numbers (a loop over the rows of a 250,000-vertex ring takes 5 times as long).

    >>> _svg_points(np.array([[0.125, -1.0], [2.0, 3.456]]), " L ")
    '0.12,-1.00 L 2.00,3.46'
    """
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return separator.join(["%.2f,%.2f"] * len(xy)) % tuple(xy.ravel().tolist())


def to_image(drawing: Drawing):
    """Rasterise the drawing with Pillow (4x supersampled, then reduced): a PIL Image.

    Dashed strokes are drawn solid (Pillow has no dash pattern).
    """
    from PIL import Image, ImageDraw

    k = 4
    image = Image.new("RGB", (drawing.width * k, drawing.height * k), "white")
    draw = ImageDraw.Draw(image)
    for _, items in drawing.layers:
        for item in items:
            if isinstance(item, Dot):
                x, y = drawing.map(item.center) * k
                r = item.radius * k
                draw.ellipse([x - r, y - r, x + r, y + r], fill=item.fill)
            elif isinstance(item, Poly):
                if item.fill:
                    layer = Image.new("L", image.size, 0)
                    mask = ImageDraw.Draw(layer)
                    mask.polygon(_flat(drawing.map(item.rings[0]) * k), fill=255)
                    for hole in item.rings[1:]:
                        mask.polygon(_flat(drawing.map(hole) * k), fill=0)
                    image.paste(item.fill, mask=layer)
                if item.stroke:
                    for ring in item.rings:
                        draw.line(_flat(drawing.map(ring) * k), fill=item.stroke,
                                  width=max(1, int(item.width * k)))
            else:
                draw.line(_flat(drawing.map(item.points) * k), fill=item.stroke,
                          width=max(1, int(item.width * k)), joint="curve")
    return image.resize((drawing.width, drawing.height), Image.LANCZOS)


def _flat(xy: np.ndarray) -> list[float]:
    """[x0, y0, x1, y1, ...]: the points as Pillow's drawing takes them, without a tuple
    per point."""
    return np.asarray(xy, dtype=float).ravel().tolist()


def to_png(drawing: Drawing, path) -> None:
    """Write the drawing as PNG to a path or binary file object."""
    to_image(drawing).save(path, format="PNG")


def label_image(result: PlanarResult) -> np.ndarray:
    """(H, W) uint16 labels for an image input: 0 background, 1..k the parts.

    Each foreground pixel takes the part that contains its centre; pixels whose centre
    falls just outside every part (the boundary was traced at sub-pixel precision and
    simplified) take the nearest part.
    """
    shape = result.metadata.get("image_shape")
    if not shape:
        raise ParameterError("--labels needs an image input (the shape has no pixel grid)")
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]]
    x, y = cols.ravel() + 0.5, rows.ravel() + 0.5
    labels = np.zeros(len(x), dtype=np.uint16)
    inside = shapely.contains_xy(result.shape, x, y)
    points = shapely.points(x[inside], y[inside])
    tree = shapely.STRtree(list(result.parts))
    nearest = tree.query_nearest(points, return_distance=False, all_matches=False)
    labels[np.nonzero(inside)[0][nearest[0]]] = (nearest[1] + 1).astype(np.uint16)
    return labels.reshape(shape)


def render(result: PlanarResult, fmt: str, **drawing) -> bytes:
    """The bytes of `result` in format `fmt` (an entry of OUTPUT_SUFFIXES, or "labels").

    `drawing` options (layers, reeb_direction, size) go to :func:`drawing_of` for SVG/PNG.

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> render(decompose([[0, 0], [1, 0], [1, 1], [0, 1]]), ".svg")[:4]
    b'<svg'
    """
    fmt = fmt.lower()
    if fmt in (".json", ".geojson"):
        # The contract of json_contract() / geojson_features(), the parts' coordinates
    # written by GEOS.
        splice = Splice()
        polygons = [splice(text) for text in polygons_geojson(result.parts)]
        document = (json_contract(result, polygons) if fmt == ".json"
                    else geojson_features(result, polygons))
        return splice.dumps(document).encode()
    if fmt == ".svg":
        return to_svg(drawing_of(result, **drawing)).encode()
    if fmt == ".png":
        buffer = io.BytesIO()
        to_png(drawing_of(result, **drawing), buffer)
        return buffer.getvalue()
    if fmt == "labels":
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(label_image(result)).save(buffer, format="PNG")
        return buffer.getvalue()
    raise ParameterError(
        f"format {fmt!r} is not known, must be one of {', '.join(OUTPUT_SUFFIXES)} or labels")


def write_output(result: PlanarResult, path: str | Path, **drawing) -> None:
    """Write `result` in the format named by `path`'s suffix (see OUTPUT_SUFFIXES).

    `drawing` options (layers, reeb_direction, size) apply to SVG and PNG.
    """
    path = Path(path)
    if path.suffix.lower() not in OUTPUT_SUFFIXES:
        raise ParameterError(
            f"output {str(path)!r}: suffix {path.suffix.lower()!r} is not a known format, "
            f"must be one of {', '.join(OUTPUT_SUFFIXES)}"
        )
    atomic_write_bytes(path, render(result, path.suffix, **drawing))


def write_labels(result: PlanarResult, path: str | Path) -> None:
    """Write the 16-bit label image of an image input as PNG."""
    atomic_write_bytes(path, render(result, "labels"))


def json_contract(result: PlanarResult, polygons: list | None = None) -> dict[str, Any]:
    """The JSON contract of a result (docs/usage.md): plain Python types only.

    `polygons` are the parts' "polygon" values, GeoJSON dicts by default (:func:`render`
    puts stand-ins for GEOS's GeoJSON text there).

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> document = json_contract(decompose([[0, 0], [1, 0], [1, 1], [0, 1]]))
    >>> len(document["parts"]), document["parts"][0]["polygon"]["type"]
    (1, 'Polygon')
    """
    if polygons is None:
        polygons = [part_geojson(p) for p in result.parts]
    return {
        "epsilon": result.epsilon,
        "epsilon_abs": result.epsilon_abs,
        "R": result.R,
        "seconds": result.seconds,
        "parts": [
            {
                "id": i,
                "polygon": polygon,
                "area": part.area,
                "hull_area": hull.area,
                "concavity": float(depth),
                "directional_concavity": float(directional),
            }
            for i, (polygon, part, hull, depth, directional) in enumerate(
                zip(polygons, result.parts, result.hulls, result.part_depth,
                    result.part_directional, strict=True))
        ],
        "cuts": [
            {
                "id": i,
                "segment": np.asarray(c.segment).tolist(),
                "length": c.length,
                "direction": np.asarray(c.direction).tolist(),
            }
            for i, c in enumerate(result.cuts)
        ],
        "graph": {"edges": [list(e) for e in result.graph_edges]},
        "solver": plain(dict(result.solver)),
        **({"metadata": plain(dict(result.metadata))} if result.metadata else {}),
    }


def geojson_features(result: PlanarResult, polygons: list | None = None) -> dict[str, Any]:
    """A GeoJSON FeatureCollection of a result: one Feature per part and per cut
    (`polygons`: the parts' geometries, as in :func:`json_contract`).

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> features = geojson_features(decompose([[0, 0], [1, 0], [1, 1], [0, 1]]))["features"]
    >>> [f["properties"]["kind"] for f in features]
    ['part']
    """
    if polygons is None:
        polygons = [part_geojson(p) for p in result.parts]
    features = [
        {"type": "Feature", "geometry": polygon,
         "properties": {"kind": "part", "id": i, "concavity": float(d)}}
        for i, (polygon, d) in enumerate(zip(polygons, result.part_depth, strict=True))
    ]
    features += [
        {"type": "Feature",
         "geometry": {"type": "LineString", "coordinates": np.asarray(c.segment).tolist()},
         "properties": {"kind": "cut", "id": i, "length": c.length}}
        for i, c in enumerate(result.cuts)
    ]
    return {"type": "FeatureCollection", "features": features}


def part_geojson(polygon) -> dict:
    """GeoJSON of a polygon (rings as coordinate lists, built by numpy: the parts of an
    exact detailed input hold all its vertices, too many to walk one by one)."""
    polygon = shapely.orient_polygons(polygon)
    rings = [polygon.exterior, *polygon.interiors]
    return {"type": "Polygon",
            "coordinates": [shapely.get_coordinates(r).tolist() for r in rings]}


def polygons_geojson(polygons) -> list[str]:
    """GeoJSON text of each polygon, its exterior counter-clockwise and its holes clockwise,
    written by GEOS (``shapely.to_geojson``): each coordinate in a form that reads back to
    the same double (at most 17 significant digits, mostly Python's own ``repr``), a
    250,000-vertex polygon in a fifth of the time of ``json.dumps`` of its lists.

    Examples
    --------
    >>> from shapely.geometry import Polygon
    >>> polygons_geojson([Polygon([(0, 0), (0, 1), (0.1, 0)])])
    ['{"type":"Polygon","coordinates":[[[0.0,0.0],[0.1,0.0],[0.0,1.0],[0.0,0.0]]]}']
    """
    array = np.empty(len(polygons), dtype=object)
    array[:] = list(polygons)
    return shapely.to_geojson(shapely.orient_polygons(array)).tolist()


class Splice:
    """JSON texts spliced into a document as it is dumped: ``splice(text)`` gives a
    stand-in string to put in the document where the text's value goes, and
    ``splice.dumps(document)`` is ``json.dumps(document)`` with each stand-in replaced by
    its text (the stand-ins carry a random token, so no other string is taken for one).

    Examples
    --------
    >>> splice = Splice()
    >>> splice.dumps({"a": splice('{"b":[1.5]}'), "c": 2})
    '{"a": {"b":[1.5]}, "c": 2}'
    """

    def __init__(self) -> None:
        self._token = os.urandom(8).hex()
        self._texts: list[str] = []

    def __call__(self, text: str) -> str:
        self._texts.append(text)
        return f"\0{self._token}:{len(self._texts) - 1}"

    def dumps(self, document) -> str:
        # json.dumps writes the stand-in's NUL as \u0000.
        pieces = re.split(rf'"\\u0000{self._token}:(\d+)"', json.dumps(document))
        pieces[1::2] = [self._texts[int(i)] for i in pieces[1::2]]
        return "".join(pieces)
