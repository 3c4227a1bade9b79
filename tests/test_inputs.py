import json
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import POLYGONS, assert_decomposition_valid
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import shape as geojson_shape

from convexdecomp import InputError, decompose, load_shape
from convexdecomp.io.readers import mask_to_polygons

EXAMPLES = files("convexdecomp") / "examples"


def test_mask_keeps_holes_and_pixel_coordinates():
    mask = np.zeros((12, 12), dtype=bool)
    mask[2:10, 2:10] = True
    mask[5:7, 5:7] = False
    poly = mask_to_polygons(mask, simplify=0)
    assert poly.geom_type == "Polygon" and len(poly.interiors) == 1
    # pixel (r, c) covers [c, c+1] x [r, r+1]: the boundary passes through pixel edges'
    # midpoints, so the 8x8 block spans x, y in [2, 10] at its widest.
    assert poly.bounds == (2.0, 2.0, 10.0, 10.0)
    assert poly.area == pytest.approx(64 - 0.5 - (4 - 0.5), abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 0.8), st.integers(2, 40), st.integers(2, 40))
def test_core_contours_are_skimages_point_for_point(seed, fill, rows, cols):
    # The core traces the level lines of a 0/1 image as skimage.measure.find_contours
    # does (the independent judge): the same contours, in the same order, with the same
    # points, also on noise full of saddles (squares 6 and 9) and touching pixels.
    from skimage.measure import find_contours

    from convexdecomp import _core

    image = np.random.default_rng(seed).random((rows, cols)) < fill
    expected = find_contours(image.astype(float), 0.5, positive_orientation="high")
    points, starts = _core.binary_contours(image.astype(np.uint8))
    got = np.split(points, starts[1:-1]) if len(starts) > 1 else []
    assert len(got) == len(expected)
    for ours, theirs in zip(got, expected, strict=True):
        np.testing.assert_array_equal(ours, theirs)


def test_invert_and_image_file():
    mask = np.ones((10, 10), dtype=bool)
    mask[3:7, 3:7] = False
    shape, meta = load_shape(mask, invert=True)
    assert meta["kind"] == "image" and shape.bounds == (3.0, 3.0, 7.0, 7.0)
    result = decompose(EXAMPLES / "fork-1.gif")
    assert result.metadata["kind"] == "image"
    assert len(result.cuts) == 4  # the paper's fig. 10 shows four cuts on the fork
    assert_decomposition_valid(result)


def test_geojson_with_holes_example():
    result = decompose(EXAMPLES / "glyph_B.geojson", epsilon=0.2)
    assert len(result.shape.interiors) == 2
    assert len(result.parts) >= 3  # two holes: at least one cut each side of each
    assert_decomposition_valid(result, depth_slack=1.5)


def test_wkt_file(tmp_path):
    path = tmp_path / "u.wkt"
    path.write_text("POLYGON ((0 0, 3 0, 3 3, 2 3, 2 1, 1 1, 1 3, 0 3, 0 0))")
    assert len(decompose(path).parts) == 3
    (tmp_path / "bad.wkt").write_text("POLYGON ((0 0, 1")
    with pytest.raises(InputError, match="not valid WKT"):
        decompose(tmp_path / "bad.wkt")


def test_not_an_image(tmp_path):
    path = tmp_path / "broken.png"
    path.write_bytes(b"not a png at all")
    with pytest.raises(InputError, match="cannot read"):
        decompose(path)


@pytest.mark.parametrize("name", ["earcut_water4.geojson", "earcut_touching-holes.geojson",
                                  "earcut_simplified-us-border.geojson"])
def test_invalid_earcut_polygons_are_repaired_or_refused(name):
    path = POLYGONS / name
    data = json.loads(path.read_text())
    raw = shapely.union_all([geojson_shape(f["geometry"]) for f in data["features"]])
    assert not raw.is_valid
    try:
        result = decompose(path, epsilon=0.3)
    except InputError as exc:
        assert "invalid" in str(exc) or "no polygon" in str(exc)
        return
    repaired = shapely.make_valid(raw)
    # The boundary is simplified by 1 % of epsilon: within the reported deviation of the
    # repaired input, and no further.
    exact = decompose(path, epsilon=0.3, simplify=0)
    assert exact.shape.symmetric_difference(repaired).area <= 1e-6 * repaired.area
    deviation = result.metadata["simplify_deviation"]
    assert 0 <= deviation <= result.metadata["simplify_tolerance"]
    measured = shapely.hausdorff_distance(result.shape.boundary, exact.shape.boundary,
                                          densify=0.1)  # a lower bound of the true distance
    assert measured <= deviation * 1.001
    union = shapely.union_all(list(result.parts))  # pinches are opened by ~1e-7 R
    assert abs(union.area - result.shape.area) <= 1e-4 * result.shape.area
