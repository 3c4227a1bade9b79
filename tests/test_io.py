"""Reading and writing polygons without a Python step per vertex: GeoJSON read by GEOS
where it reads exactly what the json path reads, the JSON and GeoJSON outputs' part
coordinates written by GEOS, the SVG's by one %-format; every coordinate comes back the
same double."""

import json
from importlib.resources import files

import numpy as np
import pytest
import shapely
from conftest import U_SHAPE
from shapely.geometry import MultiPolygon, Polygon, box

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.errors import InputError
from convexdecomp.io.readers import _read_geojson_geos, geojson_polygonal, read_vector
from convexdecomp.io.writers import Splice, _svg_points, polygons_geojson, render


def awkward_star(n: int, seed: int = 0, scale: float = 1.0) -> Polygon:
    """A star whose coordinates use every bit of their doubles (noise far below the
    lobes), so a coordinate written with one digit too few would read back differently."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = (1 + 0.3 * np.cos(11 * t)) * (1 + 1e-9 * rng.standard_normal(n))
    return Polygon(scale * np.column_stack([r * np.cos(t), r * np.sin(t)]))


def geojson_text(geometry) -> str:
    """GeoJSON as Python's json writes it: coordinates in repr, with spaces."""
    return json.dumps(shapely.geometry.mapping(geometry))


def same_geometry(a, b) -> bool:
    """The same type, rings and coordinates, to the last bit."""
    return (a.geom_type == b.geom_type and shapely.equals_exact(a, b, tolerance=0)
            and np.array_equal(shapely.get_coordinates(a), shapely.get_coordinates(b)))


HOLED = box(0, 0, 10, 10).difference(box(2, 2, 4, 4)).difference(box(6, 6, 8.5, 7.25))
READ_BY_GEOS = {
    "polygon": geojson_text(awkward_star(3000, scale=1e5)),
    "holes": geojson_text(HOLED),
    "multipolygon": geojson_text(MultiPolygon([U_SHAPE, box(5, 0, 6, 1)])),
    "feature": json.dumps({"type": "Feature", "properties": {"name": "u"},
                           "geometry": shapely.geometry.mapping(U_SHAPE)}),
    # Overlapping features: the union, as the json path makes it.
    "collection": json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": shapely.geometry.mapping(g)}
        for g in (box(0, 0, 2, 1), box(1, 0, 3, 2.5), awkward_star(500, seed=1))]}),
    "bow-tie (repaired)": json.dumps({"type": "Polygon", "coordinates": [
        [[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]]}),
    "glyph_B": (files("convexdecomp") / "examples" / "glyph_B.geojson").read_text(),
}


@pytest.mark.parametrize("name", sorted(READ_BY_GEOS))
def test_geos_reads_what_the_json_path_reads(name, tmp_path):
    text = READ_BY_GEOS[name]
    assert _read_geojson_geos(text) is not None, "GEOS did not read it: the test is vacuous"
    path = tmp_path / "in.geojson"
    path.write_text(text)
    ours = read_vector(path)
    assert same_geometry(ours, geojson_polygonal(json.loads(text), source=str(path)))


# The json path reads these (or words their refusal); GEOS must not be given them or
# must give them back: z dropped, null geometries skipped, NaN named, rings closed, and
# nested GeometryCollections (GEOS reads them by recursion) never handed over.
SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]
JSON_PATH = {
    "z": ({"type": "Polygon", "coordinates": [[p + [5.0] for p in SQUARE]]}, 1.0),
    "null geometry": ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": None},
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [SQUARE]}}]}, 1.0),
    "unclosed": ({"type": "Polygon", "coordinates": [SQUARE[:-1]]}, 1.0),
    "escaped name": ({"type": "Feature", "properties": {"name": "Zürich"},
                      "geometry": {"type": "Polygon", "coordinates": [SQUARE]}}, 1.0),
    "collection": ({"type": "GeometryCollection", "geometries": [
        {"type": "Polygon", "coordinates": [SQUARE]}]}, 1.0),
    "nan": ({"type": "Polygon", "coordinates": [[[0, 0], [1, float("nan")], [1, 1], [0, 0]]]},
            "point 1 is (1.0, nan)"),
}


@pytest.mark.parametrize("name", sorted(JSON_PATH))
def test_the_json_path_reads_what_geos_would_not(name, tmp_path):
    document, expected = JSON_PATH[name]
    text = json.dumps(document)
    assert _read_geojson_geos(text) is None
    path = tmp_path / "in.geojson"
    path.write_text(text)
    if isinstance(expected, str):
        with pytest.raises(InputError, match=expected.replace("(", r"\(").replace(")", r"\)")):
            read_vector(path)
    else:
        shape = read_vector(path)
        assert shape.area == expected and not shapely.has_z(shape)


def test_deeply_nested_collections_are_refused_not_crashed(tmp_path, capsys):
    depth = 100_000  # GEOS's reader would overflow the stack (the process would die)
    square = json.dumps({"type": "Polygon", "coordinates": [SQUARE]})
    (tmp_path / "deep.geojson").write_text(
        '{"type": "GeometryCollection", "geometries": [' * depth + square + "]}" * depth)
    code = main(["decompose", str(tmp_path / "deep.geojson"), "-o", str(tmp_path / "a.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "recursion" in err[0], err


def test_geos_geojson_reads_back_every_double():
    # Random bit patterns: every exponent, subnormals, both zeros, 17-digit mantissas.
    rng = np.random.default_rng(3)
    values = np.frombuffer(rng.bytes(8 * 40_000), np.float64)
    values = np.concatenate([values[np.isfinite(values)],
                             [5e-324, -0.0, 0.1, 1 / 3, 1e16, 2.0**53 + 2, 1.7976931348623157e308]])
    xy = values[: len(values) // 2 * 2].reshape(-1, 2)
    ring = np.vstack([[0.0, 0.0], [1.0, 0.0], xy, [0.0, 0.0]])
    polygon = Polygon(ring)  # not valid, and need not be: only its coordinates are written
    text, = polygons_geojson([polygon])
    written = np.array(json.loads(text)["coordinates"][0])
    expected = shapely.get_coordinates(shapely.orient_polygons(polygon))
    assert np.array_equal(written, expected)
    assert np.array_equal(np.signbit(written), np.signbit(expected))


@pytest.fixture(scope="module")
def detailed():
    """A decomposition whose parts hold the input's 3,000 full-precision vertices (the
    engine works on a simplified copy; the parts are carried back onto the input)."""
    return decompose(awkward_star(3000, seed=2, scale=7.0))


def test_json_and_geojson_outputs_are_the_contract_to_the_last_bit(detailed):
    # json.loads compares floats exactly: every part coordinate, area, concavity.
    assert json.loads(render(detailed, ".json")) == detailed.to_dict()
    assert json.loads(render(detailed, ".geojson")) == detailed.to_geojson()
    assert detailed.to_dict()["parts"][0]["polygon"]["type"] == "Polygon"


def test_written_parts_read_back_as_the_same_polygons(detailed, tmp_path):
    detailed.save(tmp_path / "out.geojson")
    detailed.save(tmp_path / "out.json")
    features = json.loads((tmp_path / "out.geojson").read_text())["features"]
    parts = [f["geometry"] for f in features if f["properties"]["kind"] == "part"]
    document = json.loads((tmp_path / "out.json").read_text())
    assert len(parts) == len(detailed.parts) == len(document["parts"]) > 1
    for part, geometry, entry in zip(detailed.parts, parts, document["parts"], strict=True):
        oriented = shapely.orient_polygons(part)
        for written in (geometry, entry["polygon"]):
            back = shapely.geometry.shape(written)
            assert same_geometry(back, oriented)
            # ... and through the reader (GEOS) too.
            assert same_geometry(shapely.from_geojson(json.dumps(written)), oriented)
    # The parts' Features read back as input (by GEOS) make the decomposed shape again.
    (tmp_path / "parts.geojson").write_text(json.dumps({"type": "FeatureCollection",
                                                        "features": features[:len(parts)]}))
    assert _read_geojson_geos((tmp_path / "parts.geojson").read_text()) is not None
    shape = read_vector(tmp_path / "parts.geojson")
    assert shape.symmetric_difference(detailed.shape).area <= 1e-12 * shape.area


def test_splice_puts_each_text_where_its_stand_in_was():
    splice = Splice()
    document = {"a": [splice("[1,2]"), {"b": splice('{"c":null}')}],
                "text": "a \u0000 and a stand-in's look: \\u0000 0:0"}
    assert json.loads(splice.dumps(document)) == {
        "a": [[1, 2], {"b": {"c": None}}], "text": document["text"]}


def test_svg_points_are_the_per_point_format():
    rng = np.random.default_rng(4)
    xy = np.vstack([rng.uniform(-500, 500, (1000, 2)),
                    [[0.125, 0.375], [-0.001, -0.0], [1.005, 2.675], [479.995, 1e-9]]])
    expected = " L ".join(f"{x:.2f},{y:.2f}" for x, y in xy)
    assert _svg_points(xy, " L ") == expected
    assert _svg_points(np.empty((0, 2)), " ") == ""
