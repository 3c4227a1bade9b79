"""convexdecomp.data: sets fetched by name, tested offline against a mirror on 127.0.0.1
(and, for a set taken out of a PyPI wheel, a small wheel written by the test)."""

import functools
import hashlib
import http.server
import shutil
import socket
import subprocess
import threading
from importlib.resources import files
from pathlib import Path

import pytest

from convexdecomp import data, decompose
from convexdecomp.cli import EXAMPLES as CLI_EXAMPLES
from convexdecomp.cli import main
from convexdecomp.data.registry import digest
from convexdecomp.errors import InputError

EXAMPLES = Path(str(files("convexdecomp") / "examples"))
MESHES = Path(__file__).parent / "data" / "meshes"
REPO = "owner/repo/0123456789abcdef0123456789abcdef01234567/"


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def upstream(tmp_path):
    """A folder laid out like the upstream file host: two good files, one whose bytes
    differ from the registry's hash, and one registered but absent."""
    root = tmp_path / "upstream"
    good = root / REPO / "models"
    good.mkdir(parents=True)
    shutil.copy(EXAMPLES / "fork-1.gif", good / "fork-1.gif")
    shutil.copy(EXAMPLES / "fuze.obj", good / "fuze obj.obj")  # a space: quoted in the URL
    (good / "bad.gif").write_bytes(b"not what the registry hashed")
    return root


def registry(good_only: bool):
    entries = [data._File("a/fork-1.gif", REPO + "models/fork-1.gif",
                          sha256(EXAMPLES / "fork-1.gif")),
               data._File("a/fuze obj.obj", REPO + "models/fuze obj.obj",
                          sha256(EXAMPLES / "fuze.obj"))]
    if not good_only:
        entries += [data._File("bad.gif", REPO + "models/bad.gif", sha256(EXAMPLES /
                                                                          "camel-1.gif")),
                    data._File("gone.gif", REPO + "models/gone.gif", "0" * 64)]
    return {name: tuple(entries) if name == "meshes" else () for name in data.SETS}


@pytest.fixture
def server(upstream):
    """python's http.server on 127.0.0.1 over `upstream`, counting the files it sends."""
    sent = []

    class Handler(http.server.SimpleHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 (the standard library's name)
            sent.append(self.path)
            super().do_GET()

        def log_message(self, *args):  # keep the test output clean
            pass

    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Handler, directory=str(upstream)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}", sent
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(data.CACHE_VARIABLE, str(tmp_path / "cache"))
    monkeypatch.setattr(data, "RETRIES", 0)  # a retry only waits in a test
    return tmp_path / "cache"


def test_fetch_checks_hashes_and_reuses_the_cache(server, cache, monkeypatch):
    url, sent = server
    monkeypatch.setenv(data.MIRROR_VARIABLE, url)
    monkeypatch.setattr(data, "_registry", lambda: registry(good_only=True))
    folder = data.fetch("meshes", progress=False)
    assert folder == cache / "meshes"
    assert sha256(folder / "a" / "fork-1.gif") == sha256(EXAMPLES / "fork-1.gif")
    assert sha256(folder / "a" / "fuze obj.obj") == sha256(EXAMPLES / "fuze.obj")
    assert sorted(sent) == [f"/{REPO}models/fork-1.gif", f"/{REPO}models/fuze%20obj.obj"]
    assert data.fetch("meshes", progress=False) == folder
    assert len(sent) == 2, "the second fetch downloaded again"
    assert data.is_fetched("meshes")
    (folder / "a" / "fork-1.gif").write_bytes(b"changed in the cache")
    data.fetch("meshes", progress=False)  # a changed copy is fetched again
    assert len(sent) == 3 and sha256(folder / "a" / "fork-1.gif") == sha256(
        EXAMPLES / "fork-1.gif")


def test_a_corrupted_file_is_one_error_naming_it(server, cache, monkeypatch):
    url, _ = server
    monkeypatch.setenv(data.MIRROR_VARIABLE, url)
    entries = registry(good_only=False)
    entries["meshes"] = entries["meshes"][2:3]  # bad.gif alone
    monkeypatch.setattr(data, "_registry", lambda: entries)
    with pytest.raises(data.DataError, match=r"^bad\.gif: SHA-256 of the file from http"):
        data.fetch("meshes", progress=False)
    assert not (cache / "meshes" / "bad.gif").exists()  # never kept


def test_a_missing_file_or_host_names_the_url_and_the_mirror_variable(server, cache,
                                                                      monkeypatch):
    url, _ = server
    monkeypatch.setenv(data.MIRROR_VARIABLE, url)
    entries = registry(good_only=False)
    entries["meshes"] = entries["meshes"][3:]  # gone.gif alone
    monkeypatch.setattr(data, "_registry", lambda: entries)
    with pytest.raises(data.DataError) as info:
        data.fetch("meshes", progress=False)
    message = str(info.value)
    assert message.startswith(f"cannot download {url}/{REPO}models/gone.gif (HTTP 404")
    assert data.MIRROR_VARIABLE in message and "\n" not in message
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        closed = f"http://127.0.0.1:{s.getsockname()[1]}"
    monkeypatch.setenv(data.MIRROR_VARIABLE, closed)
    with pytest.raises(data.DataError, match=r"^cannot download http://127\.0\.0\.1:\d+/"
                       r"owner/.*gone\.gif \(host unreachable\); set CONVEXDECOMP_DATA_MIRROR"):
        data.fetch("meshes", progress=False)


def test_a_local_folder_is_a_mirror_too(upstream, cache, monkeypatch):
    monkeypatch.setenv(data.MIRROR_VARIABLE, str(upstream))
    monkeypatch.setattr(data, "_registry", lambda: registry(good_only=True))
    folder = data.fetch("meshes", progress=False)
    assert sha256(folder / "a" / "fuze obj.obj") == sha256(EXAMPLES / "fuze.obj")


def test_the_command_fetches_and_reports_in_one_line(server, cache, monkeypatch, capsys):
    url, _ = server
    monkeypatch.setenv(data.MIRROR_VARIABLE, url)
    monkeypatch.setattr(data, "_registry", lambda: registry(good_only=True))
    assert main(["data", "fetch", "meshes"]) == 0
    assert f"meshes: 2 files, 0.1 MB in {cache / 'meshes'}" in capsys.readouterr().out
    assert main(["data", "path", "meshes"]) == 0
    assert capsys.readouterr().out.strip() == str(cache / "meshes")
    monkeypatch.setattr(data, "_registry", lambda: registry(good_only=False))
    assert main(["data", "fetch", "meshes"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("convexdecomp: error: ") and len(err.splitlines()) == 1
    assert main(["data", "path", "nothing"]) == 2
    assert "choose one of mpeg7" in capsys.readouterr().err


def test_registry_hashes_are_those_of_the_copies_in_the_repository():
    # The bundled examples and the test meshes are byte-identical upstream files.
    known = {(f.local.rsplit("/", 1)[-1]): f.sha256 for name in ("mpeg7", "meshes")
             for f in data._registry()[name]}
    copies = [EXAMPLES / "camel-1.gif", EXAMPLES / "fork-1.gif", EXAMPLES / "fuze.obj",
              *sorted(p for p in MESHES.iterdir() if not p.name.startswith("LICENSE"))]
    assert len(copies) >= 6
    for copy in copies:
        assert known[copy.name] == sha256(copy), copy.name
    sizes = {name: len(data._registry()[name]) for name in data.SETS}
    assert sizes == {"mpeg7": 1260, "shape-structure": 3402, "meshes": 20, "robosuite": 37,
                     "polygons": 12}


def test_the_shipped_polygons_are_checked_and_found_by_name():
    folder = data.fetch("polygons", progress=False)
    assert folder == data.path("polygons") and data.is_fetched("polygons")
    assert digest(folder / "earcut_dude.geojson") == digest(
        Path(data.resolve("polygons:earcut_dude.geojson")))


def test_names_work_in_decompose_and_on_the_command_line(upstream, cache, monkeypatch,
                                                        capsys):
    assert data.EXAMPLES == CLI_EXAMPLES
    assert len(decompose("example:fork-1.gif").parts) == 5  # the paper's fig. 10
    with pytest.raises(InputError, match="no bundled example 'spoon.gif'; choose one of"):
        decompose("example:spoon.gif")
    # mpeg7:camel-1.gif from a mirror holding the bundled camel at its upstream path.
    camel = next(f for f in data._registry()["mpeg7"] if f.local == "camel-1.gif")
    (upstream / camel.remote).parent.mkdir(parents=True)
    shutil.copy(EXAMPLES / "camel-1.gif", upstream / camel.remote)
    monkeypatch.setenv(data.MIRROR_VARIABLE, str(upstream))
    fetched = decompose("mpeg7:camel-1.gif", epsilon=0.1)
    assert fetched.metadata["source"] == "camel-1.gif"
    assert len(fetched.parts) == len(decompose(EXAMPLES / "camel-1.gif", epsilon=0.1).parts)
    assert (cache / "mpeg7" / "camel-1.gif").is_file()
    assert not (cache / "mpeg7" / "camel-2.gif").exists()  # one file, not the set
    with pytest.raises(InputError, match="no file 'camel-99.gif' in data set 'mpeg7'"):
        decompose("mpeg7:camel-99.gif")
    assert main(["decompose", "mpeg7:camel-1.gif", "--epsilon", "0.1"]) == 0
    assert capsys.readouterr().out.startswith("camel-1.gif: ")
    assert main(["data", "path", "mpeg7:camel-1.gif"]) == 0
    assert capsys.readouterr().out.strip() == str(cache / "mpeg7" / "camel-1.gif")


# The robosuite set: files taken out of a pinned wheel. A fake wheel stands in for it.
WHEEL = "fakebot-1.0-py3-none-any.whl"
MEMBERS = {"fakebot/assets/fork.gif": (EXAMPLES / "fork-1.gif").read_bytes(),
           "fakebot/assets/parts/fuze.obj": (EXAMPLES / "fuze.obj").read_bytes(),
           "fakebot/assets/other.txt": b"not registered: never taken out"}


@pytest.fixture
def wheel(tmp_path):
    """A folder holding a small wheel of the fake project fakebot 1.0 (enough of one for
    pip to take it from a local folder)."""
    import zipfile

    folder = tmp_path / "wheels"
    folder.mkdir()
    with zipfile.ZipFile(folder / WHEEL, "w") as archive:
        for member, raw in MEMBERS.items():
            archive.writestr(member, raw)
        archive.writestr("fakebot-1.0.dist-info/METADATA",
                         "Metadata-Version: 2.1\nName: fakebot\nVersion: 1.0\n")
        archive.writestr("fakebot-1.0.dist-info/WHEEL", "Wheel-Version: 1.0\nGenerator: "
                         "test\nRoot-Is-Purelib: true\nTag: py3-none-any\n")
        archive.writestr("fakebot-1.0.dist-info/RECORD", "")
    return folder


def files_in(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def wheel_registry(monkeypatch, wheel_sha: str, fuze_sha: str | None = None):
    """The robosuite set as two files of fakebot 1.0's wheel (hash `wheel_sha`)."""
    def sha(raw: bytes) -> str:
        return hashlib.sha256(raw).hexdigest()

    remote = "pypi:fakebot==1.0/fakebot/assets/"
    entries = (data._File("objects/fork.gif", remote + "fork.gif",
                          sha(MEMBERS["fakebot/assets/fork.gif"])),
               data._File("robots/arm/fuze.obj", remote + "parts/fuze.obj",
                          fuze_sha or sha(MEMBERS["fakebot/assets/parts/fuze.obj"])))
    sets = {name: entries if name == "robosuite" else () for name in data.SETS}
    monkeypatch.setattr(data, "_registry", lambda: sets)
    monkeypatch.setattr(data, "_wheels", lambda: {"fakebot==1.0": data._Wheel(WHEEL,
                                                                              wheel_sha)})


def test_a_wheel_set_takes_its_files_out_of_the_mirrors_wheel(wheel, cache, monkeypatch,
                                                              capfd):
    monkeypatch.setenv(data.MIRROR_VARIABLE, str(wheel))
    wheel_registry(monkeypatch, sha256(wheel / WHEEL))
    folder = cache / "robosuite"
    (folder / "objects").mkdir(parents=True)
    (folder / "objects" / "mine.txt").write_text("the user's")  # not the set's: kept
    assert data.fetch("robosuite", progress=False) == folder
    assert (folder / "objects" / "fork.gif").read_bytes() == MEMBERS["fakebot/assets/fork.gif"]
    assert (folder / "robots" / "arm" / "fuze.obj").read_bytes() == MEMBERS[
        "fakebot/assets/parts/fuze.obj"]
    assert files_in(folder) == ["objects/fork.gif", "objects/mine.txt",
                                "robots/arm/fuze.obj"]  # nothing else
    assert (folder / "objects" / "mine.txt").read_text() == "the user's"
    assert data.is_fetched("robosuite")
    assert capfd.readouterr() == ("", "")
    # Kept files with the right hash are not written again, and the wheel is not needed.
    stamp = (folder / "objects" / "fork.gif").stat().st_mtime_ns
    (wheel / WHEEL).rename(wheel / "elsewhere.whl")
    data.fetch("robosuite", progress=False)
    assert (folder / "objects" / "fork.gif").stat().st_mtime_ns == stamp
    # A missing file needs the wheel: with none in the mirror folder, one line says so.
    (folder / "robots" / "arm" / "fuze.obj").unlink()
    with pytest.raises(data.DataError, match=rf"^no {WHEEL} in the mirror folder "
                       rf".*wheels; put the wheel there \(pip download fakebot==1\.0"):
        data.fetch("robosuite", progress=False)
    (wheel / "elsewhere.whl").rename(wheel / WHEEL)
    assert data.resolve("robosuite:robots/arm/fuze.obj") == str(folder / "robots" / "arm" /
                                                                "fuze.obj")
    assert sha256(folder / "robots" / "arm" / "fuze.obj") == sha256(EXAMPLES / "fuze.obj")


def test_a_wrong_wheel_or_member_is_one_error_and_nothing_is_kept(wheel, cache,
                                                                  monkeypatch):
    monkeypatch.setenv(data.MIRROR_VARIABLE, str(wheel))
    before = sha256(wheel / WHEEL)
    wheel_registry(monkeypatch, "0" * 64)
    with pytest.raises(data.DataError) as info:
        data.fetch("robosuite", progress=False)
    message = str(info.value)
    assert message.startswith(f"{WHEEL}: SHA-256 of the wheel {wheel / WHEEL} is not the "
                              "registry's 000000000000...; replace it with the published")
    assert "\n" not in message
    assert files_in(cache / "robosuite") == []
    # The wheel is right, but one file in it is not what the registry hashed.
    wheel_registry(monkeypatch, before, fuze_sha="1" * 64)
    with pytest.raises(data.DataError, match=r"^robots/arm/fuze\.obj: SHA-256 of fakebot/"
                       rf"assets/parts/fuze\.obj in {WHEEL} is not the registry's 111111111111"
                       r"\.\.\.; the registry and the wheel disagree"):
        data.fetch("robosuite", progress=False)
    assert files_in(cache / "robosuite") == ["objects/fork.gif"]  # no part of fuze.obj
    assert sha256(wheel / WHEEL) == before  # the user's wheel is only read


def test_a_wheel_comes_from_pip_with_its_output_kept_quiet(wheel, cache, monkeypatch,
                                                          capfd, tmp_path):
    # The real pip, offline: no index, the fake wheel's folder as its only source.
    monkeypatch.delenv(data.MIRROR_VARIABLE, raising=False)
    monkeypatch.setenv("PIP_NO_INDEX", "1")
    monkeypatch.setenv("PIP_FIND_LINKS", str(wheel))
    monkeypatch.chdir(tmp_path)
    wheel_registry(monkeypatch, sha256(wheel / WHEEL))
    folder = data.fetch("robosuite", progress=False)
    assert sha256(folder / "robots" / "arm" / "fuze.obj") == sha256(EXAMPLES / "fuze.obj")
    assert capfd.readouterr() == ("", "")  # pip said nothing on our terminal
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "wheels"]  # no stray wheel
    # pip finding nothing: one line with pip's reason and the way round it.
    monkeypatch.setenv("PIP_FIND_LINKS", str(tmp_path / "cache"))
    (folder / "objects" / "fork.gif").unlink()
    with pytest.raises(data.DataError) as info:
        data.fetch("robosuite", progress=False)
    message = str(info.value)
    assert message.startswith("pip download fakebot==1.0 failed (No matching distribution "
                              "found for fakebot==1.0); set CONVEXDECOMP_DATA_MIRROR to a "
                              f"folder holding {WHEEL}")
    assert "\n" not in message and capfd.readouterr() == ("", "")


def test_pip_missing_or_giving_another_file_is_one_error(cache, monkeypatch, tmp_path):
    monkeypatch.delenv(data.MIRROR_VARIABLE, raising=False)
    wheel_registry(monkeypatch, "0" * 64)
    calls = []

    def no_pip(command, **kwargs):
        calls.append(command)
        return subprocess.CompletedProcess(command, 1, "", "/usr/bin/python3: No module "
                                           "named pip\n")

    monkeypatch.setattr(data.subprocess, "run", no_pip)
    with pytest.raises(data.DataError, match=r"^pip download fakebot==1\.0 failed \(pip is "
                       r"not installed in .*\); set CONVEXDECOMP_DATA_MIRROR to a folder "
                       rf"holding {WHEEL}$"):
        data.fetch("robosuite", progress=False)
    command = calls[0]
    assert command[:5] == [data.sys.executable, "-m", "pip", "download", "fakebot==1.0"]
    assert {"--no-deps", "--no-input"} <= set(command)
    assert command[command.index("--only-binary") + 1] == ":all:"
    assert not Path(command[command.index("--dest") + 1]).exists()  # the scratch is gone

    def other_file(command, **kwargs):
        Path(command[command.index("--dest") + 1], "fakebot-1.0.tar.gz").write_bytes(b"")
        return subprocess.CompletedProcess(command, 0, "", "")

    monkeypatch.setattr(data.subprocess, "run", other_file)
    with pytest.raises(data.DataError, match=rf"^pip download fakebot==1\.0 gave "
                       rf"fakebot-1\.0\.tar\.gz, not {WHEEL}; set CONVEXDECOMP_DATA_MIRROR"):
        data.fetch("robosuite", progress=False)


def test_the_robosuite_entries_are_well_formed():
    entries = data._registry()["robosuite"]
    meshes = [e for e in entries if e.local != "LICENSE"]
    assert len(meshes) == 36 and len(entries) == 37
    locals_ = [e.local for e in entries]
    assert len(set(locals_)) == len(locals_)
    assert all(len(e.sha256) == 64 and int(e.sha256, 16) >= 0 for e in entries)
    assert len({e.sha256 for e in entries}) == len(entries)  # no two files with the same bytes
    assert all(e.remote.startswith("pypi:robosuite==1.5.2/robosuite") for e in entries)
    kinds = {e.local.split("/")[0] for e in meshes}
    assert kinds == {"objects", "grippers", "robots"}
    assert all(Path(e.local).suffix in (".stl", ".obj") for e in meshes)
    # benchmarks/meshes.py names a row PARENT/FILE: those must be unique too.
    rows = [f"{Path(e.local).parent.name}/{Path(e.local).name}" for e in meshes]
    assert len(set(rows)) == len(rows)
    pinned = data._wheels()["robosuite==1.5.2"]
    assert pinned.name == "robosuite-1.5.2-py3-none-any.whl" and len(pinned.sha256) == 64
    assert data.is_fetched("robosuite") in (True, False)
