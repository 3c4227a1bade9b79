"""The decomposition users get: the 2D result with the methods that write it.

:class:`~convexdecomp.planar.result.PlanarResult` holds the parts and knows no file
format; :mod:`convexdecomp.io.writers` takes a result and writes it. This class sits on
both, so the result and the writers never import each other.
"""

from __future__ import annotations

from typing import Any

from ..io.files import refuse_existing
from ..io.writers import drawing_of, geojson_features, json_contract, to_png, to_svg, write_output
from .result import PlanarResult

__all__ = ["Decomposition"]


class Decomposition(PlanarResult):
    """Parts of bounded concavity and the cuts that make them, with their file formats.

    The parts, cuts, convex graph and paths are those of
    :class:`~convexdecomp.planar.result.PlanarResult`; this class adds the methods that
    write them (:mod:`convexdecomp.io.writers` takes the result and does the work).

    Attributes
    ----------
    shape : shapely.Polygon or MultiPolygon
        The object that was decomposed (input coordinates, after repair/simplification).
    parts : tuple of shapely.Polygon
        The parts; together they cover `shape` and they do not overlap.
    cuts : tuple of Cut
    epsilon : float
        Concavity bound as a fraction of R.
    epsilon_abs : float
        The same bound in input units.
    R : float
        Largest distance from the area centroid of `shape` to its outer boundary.
    seconds : float
        Decomposition time (not reading or writing).
    solver : mapping
        Statistics: pairs, candidate cuts, rows after reduction, rounds, gap, time per stage.
    part_depth : (q,) float
        Depth concavity of each part, in units of R (DESIGN.md section 5).
    graph_edges : tuple of (int, int, int)
        (part_a, part_b, cut_id) for each cut between two parts.
    """

    def to_svg(self, *, layers=("parts", "cuts"), reeb_direction=None, size: int = 480) -> str:
        """An SVG picture; `layers` among parts, cuts, hulls, graph, skeleton, reeb.

        Examples
        --------
        >>> from convexdecomp import decompose
        >>> svg = decompose([[0, 0], [2, 0], [2, 1], [0, 1]]).to_svg(layers=("parts", "hulls"))
        >>> svg.count('class="part"'), svg.count('class="hull"')
        (1, 1)
        """
        return to_svg(drawing_of(self, layers=layers, reeb_direction=reeb_direction,
                                 size=size))

    def to_png(self, path, *, layers=("parts", "cuts"), reeb_direction=None,
               size: int = 480) -> None:
        """Write the same picture as :meth:`to_svg` as PNG (a path or a binary file)."""
        to_png(drawing_of(self, layers=layers, reeb_direction=reeb_direction, size=size), path)

    def save(self, path, *, force: bool = False, **drawing) -> None:
        """Write the result in the format its suffix names (.json, .geojson, .svg, .png);
        an existing file is kept unless `force`. `drawing`: layers, reeb_direction, size.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from convexdecomp import decompose
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.json"
        >>> decompose([[0, 0], [1, 0], [1, 1], [0, 1]]).save(path)
        >>> path.stat().st_size > 0
        True
        """
        refuse_existing(path, force)
        write_output(self, path, **drawing)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract (docs/usage.md): plain Python types only."""
        return json_contract(self)

    def to_geojson(self) -> dict[str, Any]:
        """A FeatureCollection: one Feature per part and per cut."""
        return geojson_features(self)
