"""Pictures: SVG layers match the result; figures and view pages; the gallery in a browser."""

import json
import os
import shutil
import xml.etree.ElementTree as ET
from importlib.resources import files

import numpy as np
import pytest
from conftest import FRAME, L_SHAPE, U_SHAPE
from PIL import Image

from convexdecomp import decompose
from convexdecomp.cli import main
from convexdecomp.io.writers import drawing_of
from convexdecomp.planar.reeb import reeb_graph

EXAMPLES = files("convexdecomp") / "examples"
SVG = "{http://www.w3.org/2000/svg}"


def elements(svg_text, cls):
    root = ET.fromstring(svg_text)  # well-formed, or this raises
    return [e for e in root.iter() if e.get("class") == cls]


def points_of(element):
    return np.array([[float(v) for v in p.split(",")] for p in element.get("points").split()])


@pytest.fixture(scope="module")
def fork():
    return decompose(str(EXAMPLES / "fork-1.gif"))


def test_svg_layers_match_the_result(fork):
    layers = ("parts", "cuts", "hulls", "graph", "skeleton", "reeb")
    svg = fork.to_svg(layers=layers)
    drawing = drawing_of(fork, layers=layers)
    assert len(elements(svg, "part")) == len(fork.parts) == 5
    assert len(elements(svg, "hull")) == len(fork.hulls)
    cuts = elements(svg, "cut")
    assert len(cuts) == len(fork.cuts) == 4  # the paper's fig. 10 shows four cuts
    for element, cut in zip(cuts, fork.cuts, strict=True):
        np.testing.assert_allclose(points_of(element), drawing.map(np.asarray(cut.segment)),
                                   atol=0.01)
    nodes = elements(svg, "graph-node")
    assert len(nodes) == fork.graph.number_of_nodes() == len(fork.parts)
    for element, anchor in zip(nodes, fork.part_anchors, strict=True):
        np.testing.assert_allclose([float(element.get("cx")), float(element.get("cy"))],
                                   drawing.map(anchor), atol=0.01)
    edges = elements(svg, "graph-edge")
    assert len(edges) == fork.graph.number_of_edges() == len(elements(svg, "skeleton"))
    for element, (a, b, cut) in zip(edges, fork.graph_edges, strict=True):
        line = points_of(element)  # part anchor -> cut midpoint -> part anchor
        np.testing.assert_allclose(line[1], drawing.map(np.mean(fork.cuts[cut].segment, 0)),
                                   atol=0.01)
        np.testing.assert_allclose(line[[0, 2]], drawing.map(fork.part_anchors[[a, b]]),
                                   atol=0.01)
    assert len(elements(svg, "reeb-arc")) == sum(len(g.arcs) for g in fork.reeb_graphs(90))
    assert [g.get("id") for g in ET.fromstring(svg).iter(f"{SVG}g")] == [
        "parts", "hulls", "reeb", "skeleton", "graph", "cuts"]


def test_skeleton_and_anchors_lie_in_the_shape(fork):
    assert len(fork.skeleton.geoms) == len(fork.cuts)
    for anchor, part in zip(fork.part_anchors, fork.parts, strict=True):
        assert part.buffer(1e-9).contains(type(part.centroid)(anchor))
    # each skeleton polyline joins the two parts its cut separates
    for line, (a, b, _) in zip(fork.skeleton.geoms, fork.graph_edges, strict=True):
        assert fork.parts[a].distance(type(fork.parts[0].centroid)(line.coords[0])) < 1e-9
        assert fork.parts[b].distance(type(fork.parts[0].centroid)(line.coords[-1])) < 1e-9


@pytest.mark.parametrize("shape, direction, arcs, nodes", [
    (U_SHAPE, (0.0, 1.0), 3, 4),   # a Y: the base splits into two arms
    (U_SHAPE, (1.0, 0.0), 1, 2),   # sideways every level set is one interval
    (L_SHAPE, (0.0, 1.0), 1, 2),
    (FRAME, (0.0, 1.0), 4, 4),     # a cycle round the hole: split and merge
])
def test_reeb_graph_topology(shape, direction, arcs, nodes):
    turned = np.array([direction[0] - 1e-3 * direction[1], direction[1] + 1e-3 * direction[0]])
    graph = reeb_graph(shape, turned / np.linalg.norm(turned), prune=0.05)
    assert (len(graph.arcs), len(graph.critical_points)) == (arcs, nodes)
    for arc in graph.arcs:  # arcs climb monotonically
        heights = arc @ graph.direction
        assert np.all(np.diff(heights) >= -1e-9)


def test_cli_layers_and_bad_layer(tmp_path, capsys):
    out = tmp_path / "fork.svg"
    assert main(["decompose", "example:fork-1.gif", "-o", str(out),
                 "--layers", "parts,cuts,graph,reeb"]) == 0
    root = ET.fromstring(out.read_text())
    assert [g.get("id") for g in root.iter(f"{SVG}g")] == ["parts", "reeb", "graph", "cuts"]
    assert main(["decompose", "example:fork-1.gif", "-o", str(tmp_path / "x.svg"),
                 "--layers", "parts,skelton"]) == 2
    assert "skelton" in capsys.readouterr().err


@pytest.fixture(scope="module")
def gallery(tmp_path_factory):
    """The figures command on a small data folder of other instances than the paper's
    (the bundled camel and fork, renamed), whose lowest-numbered images are taken."""
    root = tmp_path_factory.mktemp("figures")
    data, polygons = root / "mpeg7", root / "polygons"
    data.mkdir()
    polygons.mkdir()
    for source, name in (("camel-1.gif", "camel-19.gif"), ("fork-1.gif", "fork-20.gif"),
                         ("camel-1.gif", "fork-33.gif")):
        shutil.copy(EXAMPLES / source, data / name)
    shutil.copy(EXAMPLES / "glyph_B.geojson", polygons / "dejavusans_glyphs.geojson")
    out = root / "out"
    assert main(["figures", "--data", str(data), "--out", str(out), "--gallery", "2"]) == 0
    return out


def test_figures_command_writes_every_figure(gallery):
    for name in ("fig7", "fig8", "fig10", "fig12"):
        assert (gallery / f"{name}.png").stat().st_size > 1000
        ET.fromstring((gallery / f"{name}.svg").read_text())
    page = (gallery / "index.html").read_text()
    assert "no beetle image (CLASS-N.gif) is in the data folder" in page  # said, not dropped
    fig7 = elements((gallery / "fig7.svg").read_text(), "part")

    table = json.loads((gallery / "table.json").read_text())
    assert {row["shape"] for row in table} == {"camel-19", "fork-20"}  # the lowest of each
    camel = [row for row in table if row["shape"] == "camel-19"]
    assert [round(r["epsilon"], 2) for r in camel] == [0.03, 0.06, 0.1, 0.14]
    parts = [r["parts"] for r in camel]
    assert parts == sorted(parts, reverse=True), "parts must not grow with epsilon"
    assert len(fig7) == sum(parts)  # fig. 7 draws the camel at the same four epsilons
    assert main(["figures", "--data", str(gallery), "--out", str(gallery)]) == 2  # no --force


def test_figures_without_data_draw_the_bundled_examples(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CONVEXDECOMP_DATA_DIR", str(tmp_path / "empty"))  # nothing fetched
    out = tmp_path / "out"
    assert main(["figures", "--out", str(out), "--gallery", "1"]) == 0
    assert "panels in 5 figures" in capsys.readouterr().out
    fig8 = (out / "fig8.svg").read_text()
    assert len(elements(fig8, "part")) == len(decompose(EXAMPLES / "glyph_B.geojson",
                                                        epsilon=0.06).parts)


def test_figures_that_cannot_be_drawn_say_why(tmp_path, capsys):
    blank = tmp_path / "blank"
    blank.mkdir()
    Image.new("L", (20, 20)).save(blank / "camel-2.png")  # no foreground: nothing to draw
    # The silhouette panels cannot be drawn; fig. 8 (the polygons shipped with the
    # package) still is, so the run succeeds and the page says what is missing and why.
    assert main(["figures", "--data", str(blank), "--out", str(tmp_path / "o")]) == 0
    page = (tmp_path / "o" / "index.html").read_text()
    assert "camel-2 at epsilon 0.06: the image has no foreground pixels" in page
    assert (tmp_path / "o" / "fig8.svg").exists()
    assert not (tmp_path / "o" / "fig10.svg").exists()
    capsys.readouterr()
    (blank / "camel-2.png").unlink()
    assert main(["figures", "--data", str(blank), "--out", str(tmp_path / "p")]) == 2
    assert "holds no GIF, PNG or BMP image" in capsys.readouterr().err


def test_view_writes_a_page(tmp_path):
    out = tmp_path / "view"
    assert main(["view", "example:fork-1.gif", "--epsilon", "0.06", "0.1", "--out", str(out),
                 "--no-open"]) == 0
    svg = (out / "view.svg").read_text()
    fork = files("convexdecomp") / "examples" / "fork-1.gif"
    expected = [len(decompose(fork, epsilon=e).parts) for e in (0.06, 0.1)]
    assert expected[0] == 5 and expected[1] <= expected[0]  # fig. 10: fork cut 4 times
    assert len(elements(svg, "graph-node")) == sum(expected)  # one node per part per panel
    assert "view.png" in (out / "index.html").read_text()


def browser():
    """Debian's chromium; CI installs it, elsewhere the browser test is skipped."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CONVEXDECOMP_REQUIRE_BROWSER"):
            pytest.fail("chromium is required here but not installed")
        pytest.skip("no chromium installed")
    return path


def test_gallery_renders_in_a_real_browser(gallery, tmp_path):
    executable = browser()
    sync_api = pytest.importorskip("playwright.sync_api")
    from PIL import Image

    problems = []
    with sync_api.sync_playwright() as playwright:
        chrome = playwright.chromium.launch(executable_path=executable,
                                            args=["--no-sandbox", "--disable-gpu"])
        page = chrome.new_page(viewport={"width": 1400, "height": 900})
        page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(str(e)))
        page.goto((gallery / "index.html").as_uri())
        page.wait_for_load_state("load")
        images = page.eval_on_selector_all(
            "img", "els => els.map(e => [e.complete, e.naturalWidth, e.getAttribute('src')])")
        shot = tmp_path / "page.png"
        page.screenshot(path=str(shot), full_page=True)
        boxes = [page.locator("img").nth(k).bounding_box() for k in range(len(images))]
        chrome.close()
    assert not problems, problems
    assert sorted(src for _, _, src in images) == ["fig10.png", "fig12.png", "fig7.png",
                                                    "fig8.png"]
    assert all(complete and width > 0 for complete, width, _ in images), images
    picture = np.asarray(Image.open(shot).convert("L"))
    for box in boxes:  # every image shows something: not all white in the screenshot
        x, y, w, h = (int(round(box[k])) for k in ("x", "y", "width", "height"))
        crop = picture[y : y + h, x : x + w]
        assert crop.size and (crop < 200).mean() > 0.02, box


def open_page(playwright, executable, path, problems):
    """A page of `path` in chromium (software WebGL), console errors collected."""
    chrome = playwright.chromium.launch(
        executable_path=executable,
        args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
    page = chrome.new_page(viewport={"width": 1300, "height": 800})
    page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_load_state("load")
    return chrome, page


def grey(png: bytes) -> np.ndarray:
    import io

    return np.asarray(Image.open(io.BytesIO(png)).convert("L")).astype(int)


def test_view_slider_changes_the_picture_in_a_real_browser(tmp_path):
    executable = browser()
    sync_api = pytest.importorskip("playwright.sync_api")
    out = tmp_path / "fork"
    assert main(["view", "example:fork-1.gif", "--epsilon", "0.04", "0.1", "--out", str(out),
                 "--no-open"]) == 0
    problems = []
    with sync_api.sync_playwright() as playwright:
        chrome, page = open_page(playwright, executable, out / "index.html", problems)
        first_label = page.inner_text("#epsilon-label")
        first = grey(page.locator(".step:not([hidden]) svg").screenshot())
        page.locator("#epsilon").fill("1")
        second_label = page.inner_text("#epsilon-label")
        second = grey(page.locator(".step:not([hidden]) svg").screenshot())
        chrome.close()
    assert not problems, problems
    fork = files("convexdecomp") / "examples" / "fork-1.gif"
    counts = [len(decompose(fork, epsilon=e).parts) for e in (0.04, 0.1)]
    assert first_label.startswith(f"epsilon 0.04 R: {counts[0]} parts")
    assert second_label.startswith(f"epsilon 0.10 R: {counts[1]} parts")
    assert first.shape == second.shape and (first != second).mean() > 0.01


def test_hull_viewer_draws_turns_and_lists_hulls_in_a_real_browser(tmp_path):
    executable = browser()
    sync_api = pytest.importorskip("playwright.sync_api")
    out = tmp_path / "fuze"
    # CoACD's 0.05, as docs/3d.md shows it: two hulls (at the default 0.06 of R, one).
    assert main(["view", "example:fuze.obj", "--epsilon-coacd", "0.05", "--out", str(out),
                 "--no-open"]) == 0
    assert (out / "hulls.glb").stat().st_size > 1000  # the hulls for other tools too
    problems = []
    with sync_api.sync_playwright() as playwright:
        chrome, page = open_page(playwright, executable, out / "index.html", problems)
        canvas = page.locator("#view")
        before = grey(canvas.screenshot())
        box = canvas.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + 150, y + 60, steps=6)
        page.mouse.up()
        turned = grey(canvas.screenshot())
        rows = page.locator(".hull").all_inner_texts()
        page.locator(".hull input").first.uncheck()
        page.locator("#show-mesh").uncheck()
        fewer = grey(canvas.screenshot())
        chrome.close()
    assert not problems, problems
    assert (before < 230).mean() > 0.03  # something is drawn, not a blank canvas
    assert (before != turned).mean() > 0.02  # dragging turns it
    assert (fewer < 230).mean() < (turned < 230).mean()  # hidden hull and mesh: less ink
    scene = json.loads((out / "scene.js").read_text().split("=", 1)[1].rstrip().rstrip(";"))
    assert len(rows) == len(scene["hulls"]) >= 2
    for row, hull in zip(rows, scene["hulls"], strict=True):
        assert f"concavity {hull['concavity']:.4f} R, {len(hull['vertices'])} vertices" in row


def test_figures_without_data_take_the_fetched_set(tmp_path, capsys, monkeypatch):
    from convexdecomp import data

    cache = tmp_path / "cache"
    monkeypatch.setenv(data.CACHE_VARIABLE, str(cache))
    (cache / "mpeg7").mkdir(parents=True)
    shutil.copy(EXAMPLES / "fork-1.gif", cache / "mpeg7" / "fork-7.gif")
    # A one-file MPEG-7 set, complete once fork-7.gif is in the cache.
    entries = {**data._registry(), "mpeg7": (data._File("fork-7.gif", "x", ""),)}
    monkeypatch.setattr(data, "_registry", lambda: entries)
    out = tmp_path / "out"
    assert main(["figures", "--out", str(out), "--gallery", "1"]) == 0
    table = json.loads((out / "table.json").read_text())
    assert {row["shape"] for row in table} == {"fork-7"}
    fig8 = (out / "fig8.svg").read_text()  # the shipped polygons: glyphs, dude, countries
    assert "South Africa" in fig8 and "earcut_dude" in fig8
