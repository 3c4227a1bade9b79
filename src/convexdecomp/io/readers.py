"""Readers: images, masks, GeoJSON, WKT -> one shapely (Multi)Polygon.

Image coordinates: x = column, y = row, origin at the top-left corner of the image, pixel
(r, c) covering [c, c+1] x [r, r+1]. Boundaries come from marching squares at level 0.5
(sub-pixel, no staircase), holes kept, then simplified by a fraction of a pixel.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, shape

from ..errors import InputError
from ..memory import check_memory

__all__ = [
    "IMAGE_SUFFIXES", "VECTOR_SUFFIXES", "MESH_SUFFIXES", "SOLID_SUFFIXES",
    "read_image_mask", "mask_to_polygons",
    "read_vector", "geojson_polygonal", "as_polygonal", "check_finite", "DEFAULT_MAX_PIXELS",
    "is_solid_input",
]

IMAGE_SUFFIXES = (".png", ".gif", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg", ".pbm", ".pgm")
VECTOR_SUFFIXES = (".geojson", ".json", ".wkt")
#: 3D and n-D inputs, read by convexdecomp.solid (meshes by trimesh; grids and point sets).
MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")
SOLID_SUFFIXES = MESH_SUFFIXES + (".xyz", ".npy")


#: Pillow's own guard against decompression bombs (about 89 million pixels): larger
#: images are refused unless the caller raises `max_pixels`.
DEFAULT_MAX_PIXELS = 89_478_485


def is_solid_input(source) -> bool:
    """True for what the cell engine (3D, n-D) takes rather than the planar one: a mesh,
    grid or point-set file, a trimesh object, a boolean array of 3 or more dimensions, or
    an (N, n >= 3) array of points.

    Examples
    --------
    >>> is_solid_input("part.stl"), is_solid_input("camel.gif")
    (True, False)
    >>> is_solid_input(np.ones((4, 4, 4), bool)), is_solid_input(np.ones((9, 3)))
    (True, True)
    """
    if isinstance(source, str | Path):
        return Path(str(source)).suffix.lower() in SOLID_SUFFIXES
    if isinstance(source, np.ndarray):
        return source.ndim >= 3 or (source.ndim == 2 and source.dtype != bool
                                    and source.shape[1] >= 3)
    return type(source).__name__ in ("Trimesh", "Scene", "PointCloud")


def read_image_mask(path: str | Path, *, invert: bool = False,
                    max_pixels: int | None = DEFAULT_MAX_PIXELS) -> np.ndarray:
    """Read a binary image as a boolean mask (foreground = non-zero, or zero with `invert`).

    Parameters
    ----------
    path : str or Path
    invert : bool
        The shape is the zero (dark) pixels.
    max_pixels : int or None
        Larger images are refused before their pixels are decoded (None: no limit).

    Examples
    --------
    >>> from importlib.resources import files
    >>> mask = read_image_mask(files("convexdecomp") / "examples" / "camel-1.gif")
    >>> mask.dtype, mask.ndim
    (dtype('bool'), 2)
    """
    import warnings

    from PIL import Image

    name = repr(str(path))
    if not Path(path).is_file():
        raise InputError(f"input file {name} does not exist")
    try:
        with warnings.catch_warnings():
            # The pixel limit is ours (`max_pixels`), checked on the header below.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            limit, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
            try:
                with Image.open(path) as image:
                    width, height = image.size
                    if max_pixels is not None and width * height > max_pixels:
                        raise InputError(
                            f"image {name} is {width} x {height} = {width * height:,} pixels, "
                            f"over the limit of {max_pixels:,}; pass --max-pixels "
                            f"{width * height} (max_pixels=) to read it (about "
                            f"{width * height * 3 / 1e9:.1f} GB while reading)")
                    # Reading (grey copy, mask, the padded float grid of the contour
                    # tracer) holds about 16 bytes per pixel at its peak.
                    check_memory(16.0 * width * height,
                                 f"reading image {name} ({width} x {height} pixels)",
                                 "downscale the image")
                    gray = np.asarray(image.convert("L"))
            finally:
                Image.MAX_IMAGE_PIXELS = limit
    except InputError:
        raise
    except Exception as exc:  # Pillow raises many kinds (OSError, SyntaxError, ...) on bad files
        raise InputError(
            f"cannot read {name} as an image ({type(exc).__name__}: {exc}); give a PNG, "
            "GIF, BMP or TIFF"
        ) from None
    if gray.size == 0:
        raise InputError(f"image {name} has no pixels")
    mask = gray > 127 if gray.max() > 1 else gray > 0
    return ~mask if invert else mask


def mask_to_polygons(mask: np.ndarray, *, simplify: float = 0.5) -> MultiPolygon:
    """Polygons (with holes) bounding the True pixels of a 2D mask, in pixel coordinates.

    Parameters
    ----------
    mask : (H, W) bool
    simplify : float
        Douglas-Peucker tolerance in pixels (topology preserved); 0 keeps every vertex.

    Examples
    --------
    >>> m = np.zeros((5, 5), bool); m[1:4, 1:4] = True
    >>> poly = mask_to_polygons(m, simplify=0)
    >>> round(poly.area, 2), poly.bounds
    (8.5, (1.0, 1.0, 4.0, 4.0))
    """
    from .. import _core

    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise InputError(f"a mask must be 2-dimensional, got shape {mask.shape}")
    mask = mask.astype(bool)
    if not mask.any():
        raise InputError("the image has no foreground pixels (use --invert if the shape is dark)")
    # The level lines of skimage.measure.find_contours(padded, 0.5,
    # positive_orientation="high"), point for point, traced by the core (skimage joins
    # the segments in Python: half the time of reading a silhouette).
    points, starts = _core.binary_contours(np.pad(mask, 1).astype(np.uint8))
    rings = []
    for contour in np.split(points, starts[1:-1]):
        xy = contour[:, ::-1] - 0.5  # (row, col) of the padded grid -> pixel-corner x, y
        if len(xy) >= 4:
            rings.append(xy)
    polygons = [Polygon(r) for r in rings]
    # Orientation in (row, col) is CCW around foreground; (x, y) swaps it, so the
    # foreground islands are the clockwise rings in x, y and holes the counter-clockwise.
    outer = [p for p in polygons if p.is_valid and not p.exterior.is_ccw and p.area > 0]
    holes = [p for p in polygons if p.is_valid and p.exterior.is_ccw and p.area > 0]
    outer.sort(key=lambda p: p.area)
    assigned: list[list] = [[] for _ in outer]
    for hole in holes:
        point = hole.representative_point()
        for i, o in enumerate(outer):
            if o.contains(point):
                assigned[i].append(hole.exterior.coords)
                break
    result = [Polygon(o.exterior.coords, h) for o, h in zip(outer, assigned, strict=True)]
    merged = shapely.make_valid(MultiPolygon(result)) if result else MultiPolygon()
    if simplify > 0:
        merged = merged.simplify(simplify, preserve_topology=True)
    return as_polygonal(merged, source="the mask")


def read_vector(path: str | Path) -> Polygon | MultiPolygon:
    """Read a GeoJSON (geometry, Feature or FeatureCollection) or WKT file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(f"input file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {str(path)!r} as text: {exc}") from None
    if path.suffix.lower() == ".wkt":
        try:
            geometry = shapely.from_wkt(text.strip())
        except Exception as exc:  # GEOS parse errors, and ValueError on odd tokens
            raise InputError(f"{str(path)!r} is not valid WKT: {exc}") from None
        return as_polygonal(geometry, source=str(path))
    geometries = _read_geojson_geos(text)
    if geometries is not None:
        return _polygonal_union(geometries, str(path))
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise InputError(
            f"{str(path)!r} is not a GeoJSON geometry, Feature or FeatureCollection ({exc})"
        ) from None
    return geojson_polygonal(data, source=str(path))


def geojson_polygonal(data: dict, *, source: str = "the input") -> Polygon | MultiPolygon:
    """The (repaired) region of a parsed GeoJSON geometry, Feature or FeatureCollection.

    Examples
    --------
    >>> square = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}
    >>> geojson_polygonal({"type": "Feature", "geometry": square}).area
    1.0
    """
    try:
        # NaN coordinates are refused below, by check_finite, with their place named.
        with np.errstate(invalid="ignore"):
            if data.get("type") == "FeatureCollection":
                geometries = [_geometry(f["geometry"]) for f in data["features"]
                              if f.get("geometry")]
            elif data.get("type") == "Feature":
                geometries = [_geometry(data["geometry"])]
            else:
                geometries = [_geometry(data)]
    except Exception as exc:  # shapely raises many kinds on malformed coordinates
        if isinstance(exc, InputError):
            raise
        raise InputError(
            f"{source!r} is not a GeoJSON geometry, Feature or FeatureCollection ({exc})"
        ) from None
    return _polygonal_union(geometries, source)


def _polygonal_union(geometries: list, source: str) -> Polygon | MultiPolygon:
    pieces = [as_polygonal(g, source=source) for g in geometries]
    return as_polygonal(shapely.union_all(pieces), source=source)


def _read_geojson_geos(text: str) -> list | None:
    """The geometries of a GeoJSON text as :func:`geojson_polygonal` takes them, read by
    GEOS (``shapely.from_geojson``: a 250,000-vertex polygon in about half the time of
    ``json.loads`` and the arrays, and no Python object per vertex), or None where that
    reading might differ from the json one, which then reads the text and words any
    refusal.

    GEOS reads only what it can read exactly as the json path does: a (Multi)Polygon, or
    a Feature of one, comes back as itself, and a FeatureCollection of non-null
    geometries as a GeometryCollection of them. Anything GEOS refuses (NaN, null
    geometries, unclosed rings, ...) and any coordinate with z or m (the json path drops
    z) goes the json way. GEOS reads nested GeometryCollections by recursion, and a file
    nesting 100,000 of them crashes the process, so a text that has the name, or any
    ``\\u`` escape that could spell it, is never given to it; then a GeometryCollection
    that comes back can only be a FeatureCollection's.
    """
    if "GeometryCollection" in text or "\\u" in text:
        return None
    try:
        geometry = shapely.from_geojson(text)
    except Exception:  # GEOSException on anything it does not read; the json path words it
        return None
    parts = (shapely.get_parts(geometry) if geometry.geom_type == "GeometryCollection"
             else np.array([geometry]))
    polygonal = np.isin(shapely.get_type_id(parts), (3, 6))  # Polygon, MultiPolygon
    if not polygonal.all() or shapely.has_z(parts).any() or shapely.has_m(parts).any():
        return None
    return list(parts)


def _geometry(data: dict):
    """A shapely geometry from a GeoJSON geometry object. Polygons are built from numpy
    arrays of their rings (shapely's ``shape`` reads lists a coordinate at a time: a
    detailed boundary of 200,000 vertices takes it a third of a second)."""
    kind = data.get("type")
    if kind == "Polygon":
        return _polygon(data["coordinates"])
    if kind == "MultiPolygon":
        return MultiPolygon([_polygon(p) for p in data["coordinates"]]) if data[
            "coordinates"] else MultiPolygon()
    return shape(data)


def _polygon(rings: list) -> Polygon:
    if not rings:
        return Polygon()
    arrays = [np.asarray(r, dtype=float).reshape(len(r), -1)[:, :2] for r in rings]
    return Polygon(arrays[0], arrays[1:])


def as_polygonal(geometry, *, source: str = "the input") -> Polygon | MultiPolygon:
    """Check or repair a geometry into a valid non-empty (Multi)Polygon.

    Invalid polygons are repaired with :func:`shapely.make_valid`, keeping only their
    polygonal pieces; anything else (points, lines, empty) raises :class:`InputError`.

    Examples
    --------
    >>> bowtie = Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    >>> as_polygonal(bowtie).geom_type, as_polygonal(bowtie).area
    ('MultiPolygon', 2.0)
    """
    if geometry is None or geometry.is_empty:
        raise InputError(f"{source} is empty: it has no polygon area")
    check_finite(shapely.get_coordinates(geometry), source)
    if not geometry.is_valid:
        geometry = shapely.make_valid(geometry)
    # make_valid may return a collection with lines and points beside the polygons.
    polygons = [p for g in shapely.get_parts(geometry) for p in shapely.get_parts(g)
                if p.geom_type == "Polygon" and p.area > 0]
    if not polygons:
        raise InputError(
            f"{source} has no polygon area (got {geometry.geom_type}); give Polygon or "
            "MultiPolygon geometry"
        )
    merged = shapely.union_all(polygons) if len(polygons) > 1 else polygons[0]
    merged = shapely.normalize(merged) if not merged.is_valid else merged
    if not merged.is_valid or merged.is_empty:
        raise InputError(f"{source} is an invalid polygon that make_valid cannot repair")
    return merged


def check_finite(coordinates: np.ndarray, source: str = "the input") -> None:
    """Refuse NaN or infinite coordinates, naming the first bad one and where it is.

    Examples
    --------
    >>> try:
    ...     check_finite(np.array([[0.0, 0.0], [np.nan, 1.0]]), "the ring")
    ... except InputError as error:
    ...     print(error)
    the ring has a NaN or infinite coordinate: point 1 is (nan, 1.0); remove or fix it
    """
    coordinates = np.asarray(coordinates, dtype=float)
    bad = ~np.isfinite(coordinates).reshape(len(coordinates), -1).all(axis=1)
    if bad.any():
        first = int(np.argmax(bad))
        where = ", ".join(repr(float(v)) for v in coordinates[first])
        more = f" ({int(bad.sum())} such points)" if bad.sum() > 1 else ""
        raise InputError(f"{source} has a NaN or infinite coordinate: point {first} is "
                         f"({where}){more}; remove or fix it")
