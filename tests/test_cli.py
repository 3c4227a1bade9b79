import json
import subprocess
import sys
from importlib.resources import files

import numpy as np
import pytest
from PIL import Image

from convexdecomp.cli import build_parser, main

EXAMPLE = str(files("convexdecomp") / "examples" / "fork-1.gif")


def test_help_lists_the_documented_flags():
    text = build_parser()._subparsers._group_actions[0].choices["decompose"].format_help()
    for flag in ("--epsilon", "--epsilon-abs", "--directions", "--method", "-o", "--labels",
                 "--invert"):
        assert flag in text


def test_decompose_writes_every_format(tmp_path):
    outs = [tmp_path / f"fork.{s}" for s in ("json", "geojson", "svg", "png")]
    labels = tmp_path / "labels.png"
    args = ["decompose", EXAMPLE, "--labels", str(labels)]
    for o in outs:
        args += ["-o", str(o)]
    assert main(args) == 0
    data = json.loads(outs[0].read_text())
    for key in ("epsilon", "epsilon_abs", "R", "seconds", "parts", "cuts", "graph", "solver"):
        assert key in data
    assert len(data["cuts"]) == 4 and len(data["parts"]) == 5
    part = data["parts"][0]
    assert set(part) == {"id", "polygon", "area", "hull_area", "concavity",
                         "directional_concavity"}
    assert all(p["directional_concavity"] <= data["epsilon"] * 1.02 for p in data["parts"])
    assert part["polygon"]["type"] in ("Polygon", "MultiPolygon")
    assert all(len(e) == 3 for e in data["graph"]["edges"])
    svg = outs[2].read_text()
    assert svg.count('class="part"') == 5 and svg.count('class="cut"') == 4
    with Image.open(labels) as image:
        label_array = np.asarray(image)
    assert label_array.dtype == np.uint16 or label_array.max() <= 5
    assert set(np.unique(label_array)) == set(range(6))
    with Image.open(EXAMPLE) as image:
        mask = np.asarray(image.convert("L")) > 127
    assert ((label_array > 0) == mask).mean() > 0.99


def test_errors_are_one_line_and_exit_2(tmp_path):
    cmd = [sys.executable, "-m", "convexdecomp.cli", "decompose"]
    run = subprocess.run(cmd + [str(tmp_path / "missing.png"), "-o", str(tmp_path / "x.svg")],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0 and "does not exist" in run.stderr
    run = subprocess.run(cmd + [EXAMPLE, "--epsilon", "0", "-o", str(tmp_path / "x.svg")],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "positive" in run.stderr


def test_existing_output_is_not_overwritten(tmp_path):
    out = tmp_path / "mine.json"
    out.write_text("precious")
    assert main(["decompose", EXAMPLE, "-o", str(out)]) == 2
    assert out.read_text() == "precious"
    assert main(["decompose", EXAMPLE, "-o", str(out), "--force"]) == 0


def test_unknown_output_suffix(capsys):
    assert main(["decompose", EXAMPLE, "-o", "x.docx"]) == 2
    assert "unknown suffix" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [["--directions", "1"]])
def test_bad_directions(bad, tmp_path):
    assert main(["decompose", EXAMPLE, *bad, "-o", str(tmp_path / "a.json")]) == 2


def test_bundled_example_names(tmp_path):
    out = tmp_path / "b.svg"
    assert main(["decompose", "example:fork-1.gif", "-o", str(out)]) == 0
    assert out.read_text().startswith("<svg")
    assert main(["decompose", "example:nothing.gif", "-o", str(out), "--force"]) == 2
