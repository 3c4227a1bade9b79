"""Figures like the paper's, and the static HTML pages that show them.

:func:`make_figures` reproduces the paper's experiments from the MPEG-7 images (fig. 7:
parts against epsilon; fig. 8: shapes with holes; fig. 10: vertical Reeb graph,
decomposition and convex graph; fig. 12: a gallery of classes; a table of parts and cut
length per epsilon). :func:`make_view` writes the same kind of page for one input. Every
figure is a grid of panels, each panel one :class:`~convexdecomp.io.writers.Drawing`, saved
as SVG and PNG from the same drawings.
"""

from __future__ import annotations

import html
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path

from .api import decompose
from .errors import ConvexDecompError, InputError
from .io.files import atomic_write_bytes
from .io.readers import geojson_polygonal
from .io.writers import Drawing, drawing_of, to_image, to_svg
from .planar.decomposition import Decomposition

__all__ = ["Panel", "Figure", "compose", "make_figures", "make_view", "write_page",
           "mpeg7_classes",
           "FIG7", "FIG10", "TABLE_EPSILONS"]

#: Fig. 7 of the paper: parts of a camel and a beetle as epsilon grows (the
#: lowest-numbered instance of each class in the data folder).
FIG7 = {"camel": (0.03, 0.06, 0.10, 0.14), "beetle": (0.03, 0.06, 0.12)}
#: Fig. 10: classes shown with their vertical Reeb graph, decomposition and convex graph.
FIG10 = ("fork", "hammer", "bird", "horseshoe", "camel")
#: Fig. 8: shapes with holes (MPEG-7 as shipped here has none, so polygons are used).
FIG8 = (("dejavusans_glyphs.geojson", "char", ("B", "8", "A", "@", "&")),
        ("earcut_dude.geojson", None, None),
        ("naturalearth_110m_countries.geojson", "name", ("South Africa",)))
TABLE_EPSILONS = (0.03, 0.06, 0.10, 0.14)
PANEL_SIZE = 240
CAPTION_HEIGHT = 34


@dataclass
class Panel:
    """One picture in a figure, with a caption of up to two short lines."""

    drawing: Drawing
    caption: list[str]


@dataclass
class Figure:
    """A titled grid of panels, written as NAME.svg and NAME.png."""

    name: str
    title: str
    caption: str
    panels: list[Panel]
    columns: int
    numbers: list[dict] = field(default_factory=list)  # rows shown beside the picture
    notes: list[str] = field(default_factory=list)  # what could not be drawn, and why


def compose(panels: list[Panel], columns: int) -> tuple[str, object]:
    """Lay `panels` out in a grid: the SVG text and the PIL image of the same layout.

    Examples
    --------
    >>> from convexdecomp import decompose
    >>> from convexdecomp.io.writers import drawing_of
    >>> square = decompose([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> svg, image = compose([Panel(drawing_of(square, size=100), ["a square"])] * 3, 2)
    >>> svg.count('class="part"'), image.size
    (3, (200, 268))
    """
    from PIL import Image, ImageDraw, ImageFont

    columns = max(1, min(columns, len(panels)))
    cell_w = max(p.drawing.width for p in panels)
    cell_h = max(p.drawing.height for p in panels) + CAPTION_HEIGHT
    rows = -(-len(panels) // columns)
    width, height = cell_w * columns, cell_h * rows
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    image = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=13)
    for k, panel in enumerate(panels):
        x = (k % columns) * cell_w + (cell_w - panel.drawing.width) // 2
        y = (k // columns) * cell_h
        svg.append(to_svg(panel.drawing, position=(x, y)))
        image.paste(to_image(panel.drawing), (x, y))
        centre = (k % columns) * cell_w + cell_w / 2
        for line_no, line in enumerate(panel.caption[:2]):
            ty = y + panel.drawing.height + 4 + 15 * line_no
            svg.append(f'<text x="{centre:.1f}" y="{ty + 11}" font-family="sans-serif" '
                       f'font-size="12" text-anchor="middle">{html.escape(line)}</text>')
            draw.text((centre, ty), line, fill="black", font=font, anchor="ma")
    svg.append("</svg>")
    return "\n".join(svg), image


def write_figure(figure: Figure, out: Path) -> None:
    """Write NAME.svg and NAME.png of a figure into `out` (atomic writes)."""
    import io

    if not figure.panels:
        return
    svg, image = compose(figure.panels, figure.columns)
    atomic_write_bytes(out / f"{figure.name}.svg", svg.encode())
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    atomic_write_bytes(out / f"{figure.name}.png", buffer.getvalue())


def write_page(figures: list[Figure], out: Path, title: str, intro: str = "",
               top: str = "") -> Path:
    """One static HTML page showing every figure with its caption and numbers (`top`:
    HTML put before the figures, such as the view's epsilon slider)."""
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}"
        "figure{margin:2em 0;display:flex;gap:2em;align-items:flex-start;flex-wrap:wrap}"
        "img{max-width:900px;border:1px solid #ddd}"
        "table{border-collapse:collapse;font-size:13px}"
        "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}"
        "figcaption{max-width:900px}.note{color:#a33}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>" if intro else "",
        top,
    ]
    for figure in figures:
        parts.append(f'<section id="{figure.name}"><h2>{html.escape(figure.title)}</h2>')
        parts.append("<figure><div>")
        if figure.panels:
            parts.append(f'<a href="{figure.name}.svg"><img src="{figure.name}.png" '
                         f'alt="{html.escape(figure.title)}"></a>')
        parts.append(f"<figcaption>{html.escape(figure.caption)}</figcaption>")
        for note in figure.notes:
            parts.append(f'<p class="note">{html.escape(note)}</p>')
        parts.append("</div>")
        if figure.numbers:
            keys = list(figure.numbers[0])
            parts.append("<table><tr>" + "".join(f"<th>{html.escape(k)}</th>" for k in keys)
                         + "</tr>")
            for row in figure.numbers:
                parts.append("<tr>" + "".join(f"<td>{html.escape(_cell(row[k]))}</td>"
                                              for k in keys) + "</tr>")
            parts.append("</table>")
        parts.append("</figure></section>")
    parts.append("</body></html>")
    page = out / "index.html"
    atomic_write_bytes(page, "\n".join(parts).encode())
    return page


def _cell(value) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


class _Runs:
    """Decompositions computed once per (input, epsilon), with a per-run timeout."""

    def __init__(self, timeout: float | None, log: Callable[[str], None]):
        self.timeout, self.log = timeout, log
        self._cache: dict[tuple[str, float], Decomposition | str] = {}

    def get(self, name: str, source, epsilon: float) -> Decomposition | str:
        """The result, or the one-line reason there is none."""
        key = (name, epsilon)
        if key not in self._cache:
            start = time.perf_counter()
            try:
                # The paper's figures show the paper's method: its cuts, not refined ones.
                self._cache[key] = decompose(source, epsilon=epsilon, timeout=self.timeout,
                                             refine=False)
                self.log(f"{name} at epsilon {epsilon:g}: {len(self._cache[key].parts)} "
                         f"parts, {time.perf_counter() - start:.1f} s")
            except ConvexDecompError as exc:
                self._cache[key] = f"{name} at epsilon {epsilon:g}: {exc}"
                self.log(self._cache[key])
        return self._cache[key]

    def for_figure(self, figure: Figure, name: str, source, epsilon: float):
        """The result, or None with the reason noted on `figure` (shown on the page)."""
        result = self.get(name, source, epsilon)
        if isinstance(result, str):
            figure.notes.append(result)
            return None
        return result


def _numbers(name: str, result: Decomposition) -> dict:
    return {"shape": name, "epsilon": result.epsilon, "parts": len(result.parts),
            "cuts": len(result.cuts), "cut length / R": result.total_cut_length / result.R,
            "max depth / R": result.max_depth, "seconds": result.seconds}


def _panel(result: Decomposition, layers, caption: list[str], **options) -> Panel:
    return Panel(drawing_of(result, layers=layers, size=PANEL_SIZE, **options), caption)


def mpeg7_classes(folder: Path) -> dict[str, Path]:
    """The lowest-numbered image of every class in `folder`: MPEG-7 names its images
    ``CLASS-N.gif`` (``camel-1.gif`` ... ``camel-20.gif``); any other image is a class
    of its own.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> for name in ("camel-19.gif", "camel-7.gif", "fork-20.gif", "star.png", "a.txt"):
    ...     _ = (folder / name).write_bytes(b"")
    >>> {k: v.name for k, v in mpeg7_classes(folder).items()}
    {'camel': 'camel-7.gif', 'fork': 'fork-20.gif', 'star': 'star.png'}
    """
    best: dict[str, tuple[int, Path]] = {}
    for path in sorted(folder.iterdir()):
        if path.suffix.lower() not in (".gif", ".png", ".bmp"):
            continue
        stem, _, number = path.stem.rpartition("-")
        key, rank = (stem, int(number)) if stem and number.isdigit() else (path.stem, 0)
        if key not in best or rank < best[key][0]:
            best[key] = (rank, path)
    return {key: path for key, (_, path) in sorted(best.items())}


def make_figures(data: str | Path | None, out: str | Path, *,
                 polygons: str | Path | None = None,
                 gallery: int | None = None, timeout: float | None = 120.0,
                 log: Callable[[str], None] = lambda message: None) -> list[Figure]:
    """Regenerate the paper's experiments from the MPEG-7 images in `data` into `out`.

    Parameters
    ----------
    data : path, optional
        Folder of MPEG-7 images (``camel-1.gif``, ..., any instances); each figure takes
        the lowest-numbered image of the classes it shows. Figures whose classes are
        missing are still written with what is there, and the page says what was left
        out. None: the fetched MPEG-7 set (``convexdecomp data fetch mpeg7``, see
        :mod:`convexdecomp.data`), else the examples bundled with the package (a camel
        and a fork).
    out : path
        Output folder: fig7, fig8, fig10, fig12 as SVG and PNG, ``table.json``,
        ``index.html``.
    polygons : path, optional
        Folder of the polygons-with-holes data for fig. 8 (default: ``data/../polygons``
        if there is one, else the polygons shipped in the package; the bundled glyph when
        neither `data` is given nor the MPEG-7 set fetched).
    gallery : int, optional
        Fig. 12 shows the first image of this many classes (default: every class).
    timeout : float
        Seconds allowed to each decomposition; a shape past it is noted, not drawn.
    log : callable
        Receives a line per decomposition (progress).

    Returns
    -------
    list of Figure
    """
    from . import data as datasets

    bundled = Path(str(files("convexdecomp") / "examples"))
    if data is None:
        data = datasets.path("mpeg7") if datasets.is_fetched("mpeg7") else bundled
    data, out = Path(data), Path(out)
    if not data.is_dir():
        raise InputError(f"--data {str(data)!r} is not a folder of MPEG-7 images")
    if not polygons:
        polygons = (bundled if data == bundled else data.parent / "polygons"
                    if (data.parent / "polygons").is_dir() else datasets.path("polygons"))
    polygons = Path(polygons)
    runs = _Runs(timeout, log)
    images = mpeg7_classes(data)
    if not images:
        raise InputError(f"--data {str(data)!r} holds no GIF, PNG or BMP image; give the "
                         "folder of the MPEG-7 CE-Shape-1 images (CLASS-N.gif)")
    out.mkdir(parents=True, exist_ok=True)
    figures = [
        _fig7(images, runs), _fig8(polygons, runs), _fig10(images, runs),
        _fig12(images, runs, gallery), _table(images, runs),
    ]
    for figure in figures:
        write_figure(figure, out)
    table = next(f for f in figures if f.name == "table")
    atomic_write_bytes(out / "table.json", json.dumps(table.numbers, indent=1).encode())
    write_page(figures, out, "Convex shape decomposition: the paper's experiments",
               f"Made by convexdecomp figures from {data.name}. Parts in colour, cuts in "
               "red; epsilon is a fraction of R, the largest distance from the area "
               "centroid to the boundary.")
    return figures


def _fig7(images, runs) -> Figure:
    figure = Figure("fig7", "Fig. 7: parts as epsilon grows",
                    "Camel at epsilon = 0.03, 0.06, 0.10, 0.14 R and beetle at 0.03, 0.06, "
                    "0.12 R. The number of parts must not grow with epsilon.", [], 4)
    for group, epsilons in FIG7.items():
        if group not in images:
            figure.notes.append(f"no {group} image (CLASS-N.gif) is in the data folder")
            continue
        name = images[group].stem
        for eps in epsilons:
            result = runs.for_figure(figure, name, images[group], eps)
            if result is None:
                continue
            figure.panels.append(_panel(result, ("parts", "cuts"),
                                        [f"{name}, eps = {eps:g} R", f"{len(result.parts)} parts"]))
            figure.numbers.append(_numbers(name, result))
    return figure


def _fig8(folder: Path, runs) -> Figure:
    figure = Figure("fig8", "Fig. 8: objects with holes",
                    "Shapes with holes at epsilon = 0.06 R (glyphs of DejaVu Sans, earcut's "
                    "'dude', South Africa around Lesotho). The MPEG-7 images shipped here "
                    "have no holes, so polygons stand in for the paper's examples.", [], 4)
    sources = [(filename, key, wanted) for filename, key, wanted in FIG8
               if (folder / filename).exists()]
    if not sources:  # not the shared polygons: every polygon file of the folder
        sources = [(p.name, None, None) for p in sorted(folder.glob("*.geojson"))]
    if not sources:
        figure.notes.append(f"no polygon file (GeoJSON) is in {folder.name}/")
    for filename, key, wanted in sources:
        features = json.loads((folder / filename).read_text())
        features = features.get("features", [features])
        for feature in features[:8]:
            label = feature.get("properties", {}).get(key) if key else Path(filename).stem
            if wanted is not None and label not in wanted:
                continue
            shape = geojson_polygonal(feature, source=f"{filename}:{label}")
            result = runs.for_figure(figure, f"{filename}:{label}", shape, 0.06)
            if result is None:
                continue
            holes = sum(len(p.interiors) for p in getattr(result.shape, "geoms",
                                                            [result.shape]))
            figure.panels.append(_panel(result, ("parts", "cuts"),
                                        [f"{label} ({holes} hole{'s' * (holes != 1)})",
                                         f"{len(result.parts)} parts"]))
            figure.numbers.append(_numbers(str(label), result))
    return figure


def _fig10(images, runs) -> Figure:
    figure = Figure("fig10", "Fig. 10: Reeb graph, decomposition, convex graph",
                    "Each row: the Reeb graph of the vertical height function (y down the "
                    "image; bumps lower than epsilon pruned), the decomposition at epsilon "
                    "= 0.06 R, and the convex graph over the parts' hulls (nodes at the part "
                    "centroids, edges through the cut midpoints).", [], 3)
    for group in FIG10:
        if group not in images:
            figure.notes.append(f"no {group} image (CLASS-N.gif) is in the data folder")
            continue
        name = images[group].stem
        result = runs.for_figure(figure, name, images[group], 0.06)
        if result is None:
            continue
        arcs = sum(len(g.arcs) for g in result.reeb_graphs(90.0))
        figure.panels += [
            _panel(result, ("reeb",), [f"{name}: vertical Reeb graph", f"{arcs} arcs"],
                   reeb_direction=90.0),
            _panel(result, ("parts", "cuts"), [f"{len(result.parts)} parts",
                                               f"{len(result.cuts)} cuts"]),
            _panel(result, ("parts", "hulls", "graph"), ["convex graph",
                                                        f"{result.graph.number_of_edges()} edges"]),
        ]
        figure.numbers.append(_numbers(name, result))
    return figure


def _fig12(images, runs, gallery: int | None) -> Figure:
    figure = Figure("fig12", "Fig. 12: a gallery of classes",
                    "The lowest-numbered image of each class at epsilon = 0.06 R.", [], 8)
    for path in list(images.values())[:gallery]:
        name = path.stem
        result = runs.for_figure(figure, name, path, 0.06)
        if result is None:
            continue
        figure.panels.append(Panel(drawing_of(result, size=150), [name, f"{len(result.parts)}"
                                                                  " parts"]))
        figure.numbers.append(_numbers(name, result))
    return figure


def _table(images, runs) -> Figure:
    figure = Figure("table", "Parts and cut length per epsilon",
                    "For the shapes of figs. 7 and 10: parts, cuts and total cut length / R "
                    f"at epsilon = {', '.join(f'{e:g}' for e in TABLE_EPSILONS)} R.", [], 1)
    groups = list(dict.fromkeys(list(FIG7) + list(FIG10)))
    for group in groups:
        if group not in images:
            continue
        name = images[group].stem
        for eps in TABLE_EPSILONS:
            result = runs.for_figure(figure, name, images[group], eps)
            if result is None:
                continue
            figure.numbers.append(_numbers(name, result))
    return figure


def make_view(source, out: str | Path, *, epsilons=(0.03, 0.06, 0.10),
              timeout: float | None = None, name: str | None = None) -> Path:
    """An HTML page for one shape at several epsilon values; returns the page's path.

    Each epsilon gets a row: the decomposition, the part hulls, and the convex graph.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> page = make_view([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]],
    ...                  pathlib.Path(tempfile.mkdtemp()), epsilons=(0.05,), name="L")
    >>> page.name, (page.parent / "view.png").is_file()
    ('index.html', True)
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name = name or (Path(source).name if isinstance(source, str | Path) else "shape")
    figure = Figure("view", f"{name}: decomposition at several epsilon values",
                    "Each row: parts and cuts, part hulls (dashed), convex graph.", [], 3)
    steps = []
    for eps in epsilons:
        try:
            result = decompose(source, epsilon=eps, timeout=timeout)
        except ConvexDecompError as exc:
            if not figure.panels and eps == epsilons[-1]:
                raise
            figure.notes.append(f"epsilon {eps:g}: {exc}")
            continue
        steps.append(result)
        parts = f"{len(result.parts)} parts"
        figure.panels += [
            _panel(result, ("parts", "cuts"), [f"eps = {eps:g} R", parts]),
            _panel(result, ("parts", "hulls", "cuts"), ["hulls", parts]),
            _panel(result, ("parts", "graph"), ["convex graph",
                                                f"{result.graph.number_of_edges()} edges"]),
        ]
        figure.numbers.append(_numbers(name, result))
    write_figure(figure, out)
    return write_page([figure], out, f"convexdecomp view: {name}", top=_slider(steps))


def _slider(steps: list[Decomposition]) -> str:
    """An epsilon slider over precomputed results: one inline picture per step, the one
    the slider points at shown, with its parts and cut length."""
    if not steps:
        return ""
    start = min(range(len(steps)), key=lambda k: abs(steps[k].epsilon - 0.06))
    pictures = []
    for k, result in enumerate(steps):
        label = (f"epsilon {result.epsilon:.2f} R: {len(result.parts)} parts, cut length "
                 f"{result.total_cut_length / result.R:.3f} R")
        svg = result.to_svg(layers=("parts", "cuts", "hulls"), size=480)
        pictures.append(f'<div class="step" data-label="{html.escape(label)}"'
                        f'{"" if k == start else " hidden"}>{svg}</div>')
    return (
        '<section id="slider"><h2>Epsilon</h2>'
        f'<input type="range" id="epsilon" min="0" max="{len(steps) - 1}" step="1" '
        f'value="{start}" style="width:480px"> <span id="epsilon-label"></span>'
        + "".join(pictures)
        + "<script>(function () {"
        "var slider = document.getElementById('epsilon');"
        "var steps = document.querySelectorAll('.step');"
        "var label = document.getElementById('epsilon-label');"
        "function show() { steps.forEach(function (s, k) { s.hidden = k != slider.value; });"
        " label.textContent = steps[slider.value].dataset.label; }"
        "slider.addEventListener('input', show); show(); })();</script></section>")
