"""convexdecomp batch: outputs, manifest, resume after SIGKILL, bad inputs, Dask parity."""

import glob
import io
import json
import os
import re
import signal
import subprocess
import sys
import time
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import shapely
import shapely.affinity
from conftest import FRAME, L_SHAPE, U_SHAPE

from convexdecomp.batch import run_batch
from convexdecomp.batch.inputs import collect_inputs
from convexdecomp.batch.jobs import run_job
from convexdecomp.batch.manifest import Manifest
from convexdecomp.cli import main
from convexdecomp.errors import InputError, ParameterError


def write_inputs(folder, bad=True):
    """Three good polygons (one in a subfolder), and a corrupt image and an empty file."""
    (folder / "sub").mkdir(parents=True)
    (folder / "u.wkt").write_text(U_SHAPE.wkt)
    (folder / "l.wkt").write_text(L_SHAPE.wkt)
    (folder / "sub" / "frame.wkt").write_text(FRAME.wkt)
    if bad:
        (folder / "corrupt.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
        (folder / "empty.geojson").write_bytes(b"")
    return folder


def manifest_lines(out):
    return [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]


def parts_of(path):
    """Part polygons of a JSON result, in order (timings differ between runs; geometry not)."""
    data = json.loads(path.read_text())
    return [shapely.geometry.shape(p["polygon"]) for p in data["parts"]]


def test_pool_writes_outputs_and_records_failures(tmp_path):
    inputs = write_inputs(tmp_path / "in")
    out = tmp_path / "out"
    summary = run_batch([str(inputs)], out, formats=("json", "svg"), workers=2,
                        stream=io.StringIO())
    assert summary.counts == {"done": 3, "failed": 2, "timeout": 0}
    assert not summary.ok
    assert {os.path.basename(p) for p, _ in summary.failures} == {"corrupt.png",
                                                                  "empty.geojson"}
    for key, parts in (("u", 3), ("l", 2), ("sub/frame", 4)):
        assert len(parts_of(out / f"{key}.json")) == parts
        assert (out / f"{key}.svg").read_text().startswith("<svg")
    entries = {e["key"]: e for e in manifest_lines(out)}
    assert entries["sub/frame"]["outputs"] == ["sub/frame.json", "sub/frame.svg"]
    assert entries["corrupt"]["status"] == "failed" and entries["corrupt"]["error"]
    assert "\n" not in entries["empty"]["error"]


def test_rerun_skips_finished_work_and_redoes_changed_inputs(tmp_path):
    inputs = write_inputs(tmp_path / "in", bad=False)
    out = tmp_path / "out"
    run_batch([str(inputs)], out, workers=1, stream=io.StringIO())
    stamp = (out / "u.json").stat().st_mtime_ns
    again = run_batch([str(inputs)], out, workers=1, stream=io.StringIO())
    assert again.skipped == 3 and sum(again.counts.values()) == 0
    assert (out / "u.json").stat().st_mtime_ns == stamp
    (inputs / "l.wkt").write_text(U_SHAPE.wkt)  # content changed: redo that one only
    changed = run_batch([str(inputs)], out, workers=1, stream=io.StringIO())
    assert changed.skipped == 2 and changed.counts["done"] == 1
    assert len(parts_of(out / "l.json")) == 3
    other = run_batch([str(inputs)], out, workers=1, options={"epsilon": 0.2},
                      stream=io.StringIO())  # new parameters: everything again
    assert other.skipped == 0 and other.counts["done"] == 3


def test_never_overwrites_a_file_it_did_not_write(tmp_path):
    inputs = write_inputs(tmp_path / "in", bad=False)
    out = tmp_path / "out"
    out.mkdir()
    (out / "u.json").write_text("mine")
    with pytest.raises(ParameterError, match="--force"):
        run_batch([str(inputs)], out, workers=1, stream=io.StringIO())
    assert (out / "u.json").read_text() == "mine"
    run_batch([str(inputs)], out, workers=1, force=True, stream=io.StringIO())
    assert len(parts_of(out / "u.json")) == 3


def test_timeout_is_recorded_and_the_rest_finish(tmp_path):
    inputs = write_inputs(tmp_path / "in", bad=False)
    angles = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    radii = np.where(np.arange(30) % 2, 1.0, 0.4)
    star = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    (inputs / "star.wkt").write_text(star.wkt)
    out = tmp_path / "out"
    summary = run_batch([str(inputs)], out, workers=1, timeout=1e-4, stream=io.StringIO())
    assert summary.counts["timeout"] == 4 and summary.counts["done"] == 0
    assert all("timeout" in error for _, error in summary.failures)
    assert not list(out.glob("*.json"))


def test_cli_exit_status_and_summary(tmp_path, capsys):
    inputs = write_inputs(tmp_path / "in", bad=False)
    assert main(["batch", str(inputs), "--out", str(tmp_path / "ok"), "--workers", "1"]) == 0
    table = capsys.readouterr().out
    assert "skipped" in table
    peak = [line for line in table.splitlines() if line.startswith("peak memory of a worker")]
    assert len(peak) == 1 and float(peak[0].split()[-1]) > 10  # MB, measured in the worker
    entries = [json.loads(line) for line in
               (tmp_path / "ok" / "manifest.jsonl").read_text().splitlines()]
    assert all(e["peak_mb"] > 10 for e in entries if e["status"] == "done")
    (inputs / "bad.wkt").write_text("POLYGON ((0 0")
    assert main(["batch", str(inputs), "--out", str(tmp_path / "ok"), "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "bad.wkt" in err and "Traceback" not in err
    assert main(["batch", str(inputs), "--out", str(tmp_path / "x"), "--epsilon", "-1"]) == 2
    assert "epsilon" in capsys.readouterr().err


def test_scheduler_without_dask_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if absent
    inputs = write_inputs(tmp_path / "in", bad=False)
    code = main(["batch", str(inputs), "--out", str(tmp_path / "o"), "--scheduler", "local"])
    assert code == 2
    assert "pip install 'convexdecomp[dask]'" in capsys.readouterr().err


def test_inputs_by_glob_and_clashes(tmp_path, monkeypatch):
    write_inputs(tmp_path / "in", bad=False)
    monkeypatch.chdir(tmp_path)
    keys = [item.key for item in collect_inputs(["in/**/*.wkt"])]
    assert keys == ["in/l", "in/sub/frame", "in/u"]
    (tmp_path / "in" / "u.geojson").write_text("{}")
    with pytest.raises(InputError, match="same outputs"):
        collect_inputs(["in"])
    with pytest.raises(InputError, match="no such file"):
        collect_inputs(["nothing/*.png"])


def test_manifest_ignores_a_line_cut_short(tmp_path):
    path = tmp_path / "manifest.jsonl"
    with Manifest(path) as manifest:
        manifest.append({"key": "a", "sha256": "1", "params": {}, "status": "done",
                         "outputs": []})
    with open(path, "a") as handle:
        handle.write('{"key": "b", "sha2')  # the kill came mid-line
    manifest = Manifest(path)
    assert list(manifest.entries) == ["a"] and manifest.unreadable_lines == 1
    with manifest:
        manifest.append({"key": "c", "sha256": "2", "params": {}, "status": "done",
                         "outputs": []})
    assert list(Manifest(path).entries) == ["a", "c"]


def test_resume_after_sigkill_loses_and_redoes_nothing(tmp_path):
    """Kill a real batch process (and its workers) mid-way, then run it again."""
    inputs = tmp_path / "in"
    inputs.mkdir()
    for i in range(12):  # distinct files so each is real work (~0.2 s each)
        ring = shapely.affinity.rotate(FRAME, 7 * i, origin="centroid")
        (inputs / f"frame{i:02d}.wkt").write_text(ring.wkt)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "convexdecomp.cli", "batch", str(inputs), "--out",
               str(out), "--workers", "1", "-f", "json", "-f", "png"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        lines = (out / "manifest.jsonl").read_text().splitlines() if (
            out / "manifest.jsonl").exists() else []
        if len(lines) >= 3:
            break
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done_before = {e["key"]: e for e in manifest_lines(out) if e["status"] == "done"}
    assert 3 <= len(done_before) < 12, "the kill must land mid-way"
    for entry in done_before.values():  # every finished output is whole
        for name in entry["outputs"]:
            if name.endswith(".json"):
                assert parts_of(out / name)
    summary = run_batch([str(inputs)], out, formats=("json", "png"), workers=1,
                        stream=io.StringIO())
    assert summary.skipped == len(done_before)
    assert summary.counts["done"] == 12 - len(done_before)
    entries = manifest_lines(out)
    assert sorted(e["key"] for e in entries if e["status"] == "done") == sorted(
        f"frame{i:02d}" for i in range(12))  # each finished exactly once
    assert not [p for p in out.rglob("*") if ".partial-" in p.name]
    for i in range(12):
        assert len(parts_of(out / f"frame{i:02d}.json")) == 4


def test_dask_local_cluster_gives_the_same_outputs_as_the_pool(tmp_path):
    pytest.importorskip("distributed")
    inputs = write_inputs(tmp_path / "in")
    pool = run_batch([str(inputs)], tmp_path / "pool", formats=("json", "svg"), workers=2,
                     stream=io.StringIO())
    dask = run_batch([str(inputs)], tmp_path / "dask", formats=("json", "svg"), workers=2,
                     scheduler="local", stream=io.StringIO())
    assert pool.counts == dask.counts == {"done": 3, "failed": 2, "timeout": 0}
    for key in ("u", "l", "sub/frame"):
        a = parts_of(tmp_path / "pool" / f"{key}.json")
        b = parts_of(tmp_path / "dask" / f"{key}.json")
        assert len(a) == len(b) and all(p.equals_exact(q, 1e-9) for p, q in zip(a, b, strict=True))
        assert (tmp_path / "pool" / f"{key}.svg").read_bytes() == (
            tmp_path / "dask" / f"{key}.svg").read_bytes()
    errors = {e["key"]: e["error"] for e in manifest_lines(tmp_path / "dask")}
    assert errors["corrupt"] == {e["key"]: e["error"]
                                 for e in manifest_lines(tmp_path / "pool")}["corrupt"]


def dying_job(name, data, options, formats, timeout):
    """A job whose worker process dies on one input (as if killed or out of memory)."""
    if name == "die.wkt":
        os._exit(1)
    return run_job(name, data, options, formats, timeout)


def test_a_dead_worker_costs_only_its_own_input(tmp_path):
    from convexdecomp.batch.executors import ProcessPool
    from convexdecomp.batch.run import _Job, _run

    inputs = write_inputs(tmp_path / "in", bad=False)
    (inputs / "die.wkt").write_text(U_SHAPE.wkt)
    todo = [_Job(item, item.path.read_bytes(), "sha") for item in collect_inputs([str(inputs)])]
    pool = ProcessPool(2)
    try:
        finished = {item.key: (record, attempts) for item, record, attempts in _run(
            pool, todo, {}, ("json",), None, job=dying_job)}
    finally:
        pool.close()
    assert sorted(finished) == ["die", "l", "sub/frame", "u"]
    record, attempts = finished["die"]
    assert record["status"] == "failed" and "died" in record["error"] and attempts == 2
    assert all(finished[k][0]["status"] == "done" for k in ("l", "sub/frame", "u"))


def test_a_broken_pool_takes_new_work_before_its_lost_jobs_are_collected():
    import concurrent.futures as cf

    from convexdecomp.batch.executors import ProcessPool, WorkerLost

    pool = ProcessPool(1)
    try:
        lost = pool.submit(os._exit, 1)
        cf.wait([lost], timeout=30)  # the pool is broken now; a plain one refuses work
        fresh = pool.submit(abs, -2)  # ours sends it to a new pool instead
        assert pool.outcome(fresh) == 2
        with pytest.raises(WorkerLost):
            pool.outcome(lost)
    finally:
        pool.close()


def test_out_may_be_the_input_folder(tmp_path):
    inputs = write_inputs(tmp_path / "in", bad=False)
    first = run_batch([str(inputs)], inputs, workers=1, stream=io.StringIO())
    assert first.counts["done"] == 3 and (inputs / "u.json").is_file()
    again = run_batch([str(inputs)], inputs, workers=1, stream=io.StringIO())
    assert again.total == 3 and again.skipped == 3  # its own outputs are not new inputs


def test_progress_is_a_live_bar_on_a_terminal_and_lines_elsewhere():
    from convexdecomp.batch.progress import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    bar = Progress(total=3, stream=terminal)
    for _ in range(3):
        bar.finished("done", parts=2, seconds=0.1)
    bar.close()
    assert "\r" in terminal.getvalue() and "3/3" in terminal.getvalue()
    log = io.StringIO()
    lines = Progress(total=3, stream=log, interval=3600)
    for status in ("done", "failed", "done"):
        lines.finished(status, parts=None, seconds=0.1)
    assert "\r" not in log.getvalue()
    assert log.getvalue().count("\n") == 1  # only the final line: the interval is an hour
    assert "3/3 (100 %), 1 failed" in log.getvalue()
    summary = lines.summary()
    assert "failed" in summary and "done" in summary


def mixed_folder(folder):
    """An image, a mesh and a boolean grid (in a subfolder): 2D and 3D in one batch."""
    from conftest import u_grid

    (folder / "sub").mkdir(parents=True)
    examples = files("convexdecomp") / "examples"
    (folder / "fork-1.gif").write_bytes((examples / "fork-1.gif").read_bytes())
    (folder / "fuze.obj").write_bytes((examples / "fuze.obj").read_bytes())
    np.save(folder / "sub" / "u.npy", u_grid((24, 6, 18), base=6, arm=6))
    return folder


def test_a_folder_of_images_meshes_and_grids_in_one_batch(tmp_path, capsys):
    inputs = mixed_folder(tmp_path / "in")
    out = tmp_path / "out"
    argv = ["batch", str(inputs), "--out", str(out), "-f", "json", "-f", "obj", "-f", "urdf",
            "-f", "svg", "--epsilon", "0.1", "--workers", "2"]
    assert main(argv) == 0
    entries = {e["key"]: e for e in manifest_lines(out)}
    assert {k: e["status"] for k, e in entries.items()} == {
        "fork-1": "done", "fuze": "done", "sub/u": "done"}
    # Each input in the asked-for formats its kind has.
    assert sorted(entries["fork-1"]["outputs"]) == ["fork-1.json", "fork-1.svg"]
    for key in ("fuze", "sub/u"):
        names = set(entries[key]["outputs"])
        assert {f"{key}.json", f"{key}.hulls.obj", f"{key}.urdf"} <= names
        document = json.loads((out / f"{key}.json").read_text())
        assert len(document["hulls"]) == entries[key]["parts"] >= 1
        urdf = (out / f"{key}.urdf").read_text()
        stem = key.split("/")[-1]
        for i in range(entries[key]["parts"]):  # the URDF's meshes are beside it
            assert f'filename="{stem}_meshes/hull_{i}.obj"' in urdf
            assert (out / f"{key}_meshes" / f"hull_{i}.obj").is_file()
    grid = json.loads((out / "sub" / "u.json").read_text())
    assert grid["dimension"] == 3 and len(grid["hulls"]) == 3  # the U: base and two arms
    assert "peak memory of a worker" in capsys.readouterr().out
    assert main(argv) == 0  # run again: everything is done already
    assert re.search(r"skipped \(already done\)\s+3\n", capsys.readouterr().out)


def test_formats_a_kind_does_not_have_fail_that_input_only(tmp_path):
    inputs = mixed_folder(tmp_path / "in")
    summary = run_batch([str(inputs)], tmp_path / "out", formats=("svg",), workers=1,
                        stream=io.StringIO())
    assert summary.counts == {"done": 1, "failed": 2, "timeout": 0}
    errors = dict(summary.failures)
    assert "none of the formats svg is one a 3D input has" in errors[str(inputs / "fuze.obj")]


def children_of(pid: int) -> list[int]:
    found = []
    for stat in glob.glob("/proc/[0-9]*/stat"):
        try:
            fields = Path(stat).read_text().rsplit(")", 1)[1].split()
        except OSError:  # the process ended meanwhile
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.split("/")[2]))
    return found


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="finds the worker through /proc")
def test_a_worker_killed_mid_mesh_costs_a_retry_not_the_mesh(tmp_path):
    inputs = tmp_path / "in"
    inputs.mkdir()
    (inputs / "fuze.obj").write_bytes((files("convexdecomp") / "examples" /
                                       "fuze.obj").read_bytes())  # 4 s of work (the cover)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "convexdecomp.cli", "batch", str(inputs), "--out",
               str(out), "--workers", "1", "--epsilon-coacd", "0.05", "-f", "json",
               "--strategy", "reeb"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    workers = []
    while not workers and time.monotonic() < deadline:
        workers = children_of(process.pid)  # the pool starts its worker with the job
        time.sleep(0.05)
    assert workers, "no worker started"
    time.sleep(1.5)  # loading the mesh and voxelising it
    os.kill(workers[0], signal.SIGKILL)
    assert process.wait(timeout=120) == 0
    (entry,) = manifest_lines(out)
    assert entry["status"] == "done" and entry["attempts"] == 2  # retried alone, finished
    assert json.loads((out / "fuze.json").read_text())["hulls"]


def test_batch_refuses_a_bad_3d_option_before_any_work(tmp_path, capsys):
    inputs = mixed_folder(tmp_path / "in")
    assert main(["batch", str(inputs), "--out", str(tmp_path / "out"),
                 "--max-hull-vertices", "4"]) == 2
    assert "--max-hull-vertices must be at least 8" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
