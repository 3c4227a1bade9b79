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
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely

from ..errors import ParameterError
from ..result import Decomposition

__all__ = [
    "write_output", "write_labels", "OUTPUT_SUFFIXES", "part_colors", "label_image",
    "drawing_of", "to_svg", "to_png", "render", "atomic_write_bytes", "PARTIAL_MARK",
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


@dataclass
class Drawing:
    """Filled rings (with holes) and stroked segments, ready for SVG or raster output."""

    width: int
    height: int
    transform: tuple[float, float, float, float]  # scale, x0, y0, flip (1 or -1)
    polygons: list[tuple[list[np.ndarray], str, str]]  # rings, fill, stroke
    lines: list[tuple[np.ndarray, str, float]]  # (2, 2) segment, colour, width

    def map(self, xy: np.ndarray) -> np.ndarray:
        scale, x0, y0, flip = self.transform
        out = np.empty_like(np.asarray(xy, dtype=float))
        out[..., 0] = (xy[..., 0] - x0) * scale
        out[..., 1] = (xy[..., 1] - y0) * scale if flip > 0 else self.height - (
            xy[..., 1] - y0) * scale
        return out


def drawing_of(result: Decomposition, *, size: int = 480, margin: int = 10) -> Drawing:
    """The picture of a decomposition: parts in distinct colours, cuts in red."""
    minx, miny, maxx, maxy = result.shape.bounds
    span = max(maxx - minx, maxy - miny, 1e-12)
    scale = (size - 2 * margin) / span
    width = int(np.ceil((maxx - minx) * scale)) + 2 * margin
    height = int(np.ceil((maxy - miny) * scale)) + 2 * margin
    flip = 1.0 if result.metadata.get("kind") == "image" else -1.0
    x0, y0 = minx - margin / scale, miny - margin / scale
    polygons = []
    for part, color in zip(result.parts, part_colors(len(result.parts)), strict=True):
        rings = [np.asarray(part.exterior.coords)] + [np.asarray(r.coords)
                                                        for r in part.interiors]
        polygons.append((rings, color, "#333333"))
    lines = [(np.asarray(c.segment), "#e00000", 2.0) for c in result.cuts]
    return Drawing(width, height, (scale, x0, y0, flip), polygons, lines)


def to_svg(drawing: Drawing) -> str:
    """SVG text of a drawing (parts as evenodd paths, cuts as lines)."""
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{drawing.width}" '
           f'height="{drawing.height}" viewBox="0 0 {drawing.width} {drawing.height}">',
           f'<rect width="{drawing.width}" height="{drawing.height}" fill="white"/>',
           '<g id="parts">']
    for i, (rings, fill, stroke) in enumerate(drawing.polygons):
        d = " ".join(
            "M " + " L ".join(f"{x:.2f},{y:.2f}" for x, y in drawing.map(r)) + " Z"
            for r in rings
        )
        out.append(f'<path class="part" data-id="{i}" d="{d}" fill="{fill}" '
                   f'fill-rule="evenodd" stroke="{stroke}" stroke-width="0.8"/>')
    out.append('</g><g id="cuts">')
    for i, (segment, color, width) in enumerate(drawing.lines):
        (x1, y1), (x2, y2) = drawing.map(segment)
        out.append(f'<line class="cut" data-id="{i}" x1="{x1:.2f}" y1="{y1:.2f}" '
                   f'x2="{x2:.2f}" y2="{y2:.2f}" stroke="{color}" stroke-width="{width}" '
                   'stroke-linecap="round"/>')
    out.append("</g></svg>")
    return "\n".join(out)


def to_png(drawing: Drawing, path) -> None:
    """Rasterise the same drawing with Pillow (4x supersampled, then reduced)."""
    from PIL import Image, ImageDraw

    k = 4
    image = Image.new("RGB", (drawing.width * k, drawing.height * k), "white")
    mask_draw = ImageDraw.Draw(image)
    for rings, fill, stroke in drawing.polygons:
        layer = Image.new("L", image.size, 0)
        draw = ImageDraw.Draw(layer)
        draw.polygon([tuple(p) for p in drawing.map(rings[0]) * k], fill=255)
        for hole in rings[1:]:
            draw.polygon([tuple(p) for p in drawing.map(hole) * k], fill=0)
        image.paste(fill, mask=layer)
        for ring in rings:
            mask_draw.line([tuple(p) for p in drawing.map(ring) * k], fill=stroke, width=k)
    for segment, color, width in drawing.lines:
        mask_draw.line([tuple(p) for p in drawing.map(segment) * k], fill=color,
                       width=int(width * k))
    image.resize((drawing.width, drawing.height), Image.LANCZOS).save(path, format="PNG")


def label_image(result: Decomposition) -> np.ndarray:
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


#: Temporary files are named ``.NAME.partial-XXXX``: whatever a killed run leaves is
#: recognisable (and removed by ``batch`` on its next start).
PARTIAL_MARK = ".partial-"


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write `data` to a temporary file beside `path`, then rename it into place.

    A reader never sees a half-written file at `path`: it holds the old content or the new.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}{PARTIAL_MARK}")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def render(result: Decomposition, fmt: str) -> bytes:
    """The bytes of `result` in format `fmt` (an entry of OUTPUT_SUFFIXES, or "labels").

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> render(decompose([[0, 0], [1, 0], [1, 1], [0, 1]]), ".svg")[:4]
    b'<svg'
    """
    fmt = fmt.lower()
    if fmt == ".json":
        return json.dumps(result.to_dict()).encode()
    if fmt == ".geojson":
        return json.dumps(result.to_geojson()).encode()
    if fmt == ".svg":
        return to_svg(drawing_of(result)).encode()
    if fmt == ".png":
        buffer = io.BytesIO()
        to_png(drawing_of(result), buffer)
        return buffer.getvalue()
    if fmt == "labels":
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(label_image(result)).save(buffer, format="PNG")
        return buffer.getvalue()
    raise ParameterError(
        f"format {fmt!r} is not known, must be one of {', '.join(OUTPUT_SUFFIXES)} or labels")


def write_output(result: Decomposition, path: str | Path) -> None:
    """Write `result` in the format named by `path`'s suffix (see OUTPUT_SUFFIXES)."""
    path = Path(path)
    if path.suffix.lower() not in OUTPUT_SUFFIXES:
        raise ParameterError(
            f"output {str(path)!r}: suffix {path.suffix.lower()!r} is not a known format, "
            f"must be one of {', '.join(OUTPUT_SUFFIXES)}"
        )
    atomic_write_bytes(path, render(result, path.suffix))


def write_labels(result: Decomposition, path: str | Path) -> None:
    """Write the 16-bit label image of an image input as PNG."""
    atomic_write_bytes(path, render(result, "labels"))
