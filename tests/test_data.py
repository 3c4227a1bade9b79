"""convexdecomp.data: sets fetched by name, tested offline against a mirror on 127.0.0.1."""

import functools
import hashlib
import http.server
import shutil
import socket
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
    assert sizes == {"mpeg7": 1260, "shape-structure": 3402, "meshes": 20, "polygons": 12}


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
