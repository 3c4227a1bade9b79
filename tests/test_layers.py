"""Layers: the package's import graph has no cycle, so each module depends only on modules
below it (docs/design.md, "Layers").

The graph is read from the source with :mod:`ast`, not by importing: every ``import`` and
``from ... import`` (module level, inside functions, under ``if TYPE_CHECKING:``; absolute
and relative) and every ``import_module`` call is an edge. A lazy import inside a function
is as much a dependency as one at the top of the file, so it counts the same.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import convexdecomp

ROOT = Path(convexdecomp.__file__).parent
#: The compiled modules (cpp/, built by CMakeLists.txt): leaves of the graph.
EXTENSIONS = tuple(f"convexdecomp.{name}" for name in re.findall(
    r"nanobind_add_module\(\s*(\w+)", (ROOT.parents[1] / "CMakeLists.txt").read_text()))


def modules_of(root: Path, package: str) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package's __init__) of every module under `root`."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


def _absolute(module: str | None, level: int, anchor: list[str]) -> str:
    """The dotted name a (possibly relative) import names, seen from package `anchor`."""
    if not level:
        return module or ""
    base = anchor[: len(anchor) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def imports_of(name: str, path: Path, is_package: bool, known: set[str]) -> set[str]:
    """The modules of `known` that module `name` (file `path`) imports, anywhere in it."""
    tree = ast.parse(path.read_text(), str(path))
    anchor = name.split(".") if is_package else name.split(".")[:-1]
    targets: set[str] = set()
    computed = False  # import_module with a name computed at run time
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            module = _absolute(node.module, node.level, anchor)
            for alias in node.names:  # `from pkg import sub` imports the module pkg.sub
                sub = f"{module}.{alias.name}"
                targets.add(sub if sub in known else module)
        elif isinstance(node, ast.Call) and getattr(
                node.func, "id", getattr(node.func, "attr", None)) == "import_module":
            first = node.args[0] if node.args else None
            if isinstance(first, ast.Constant) and isinstance(first.value, str):
                text = first.value
                level = len(text) - len(text.lstrip("."))
                targets.add(_absolute(text.lstrip(".") or None, level, anchor))
            else:
                computed = True
    if computed:  # then it may import any module its strings name (a table of lazy names)
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and re.fullmatch(r"\.+[\w.]+", node.value):
                text = node.value
                level = len(text) - len(text.lstrip("."))
                targets.add(_absolute(text.lstrip("."), level, anchor))
    return {t for t in targets if t in known and t != name}


def import_graph(root: Path, package: str, extensions=()) -> dict[str, set[str]]:
    """Module -> the package's modules it imports (`extensions`: compiled leaves)."""
    modules = modules_of(root, package)
    known = set(modules) | set(extensions)
    graph = {name: imports_of(name, path, is_package, known)
             for name, (path, is_package) in modules.items()}
    return graph | {name: set() for name in extensions}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle, as [a, b, ..., a], or None when the graph has none."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (cycle := visit(start)):
            return cycle
    return None


def below(graph: dict[str, set[str]], start: str) -> set[str]:
    """Every module `start` depends on, directly or not."""
    seen, todo = set(), [start]
    while todo:
        for nxt in graph[todo.pop()] - seen:
            seen.add(nxt)
            todo.append(nxt)
    return seen


GRAPH = import_graph(ROOT, "convexdecomp", EXTENSIONS)


def test_the_package_has_no_import_cycle():
    # The graph is the real one: the public classes sit on the result and the writers.
    assert {"convexdecomp.planar.result", "convexdecomp.io.writers"} <= GRAPH[
        "convexdecomp.planar.decomposition"]
    assert "convexdecomp._core" in GRAPH["convexdecomp.planar.paths"]
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_results_know_no_file_format():
    writers = {"convexdecomp.io.writers", "convexdecomp.solid.exports",
               "convexdecomp.solid.collider_exports", "convexdecomp.solid.gltf_physics",
               "convexdecomp.solid.text"}
    assert not below(GRAPH, "convexdecomp.planar.result") & writers
    assert not below(GRAPH, "convexdecomp.solid.result") & writers
    # and the writers take a result
    assert "convexdecomp.planar.result" in GRAPH["convexdecomp.io.writers"]
    assert "convexdecomp.solid.result" in GRAPH["convexdecomp.solid.exports"]


def test_robot_uses_only_the_public_solid_names():
    robot = [name for name in GRAPH if name.startswith("convexdecomp.robot")]
    assert len(robot) >= 6
    solid = {dep for name in robot for dep in GRAPH[name]
             if dep.startswith("convexdecomp.solid")}
    assert solid == {"convexdecomp.solid"}  # the package's names, none of its modules


def _package(root: Path, files: dict[str, str]) -> Path:
    for relative, text in files.items():
        (root / relative).parent.mkdir(parents=True, exist_ok=True)
        (root / relative).write_text(text)
    return root


def test_every_kind_of_import_is_an_edge_and_a_cycle_is_found(tmp_path):
    root = _package(tmp_path / "pkg", {
        "__init__.py": "from importlib import import_module\n"
                       "LAZY = {'f': '.top'}\n"
                       "def __getattr__(n):\n    return import_module(LAZY[n], __name__)\n",
        "low.py": "X = 1\n",
        "mid.py": "from typing import TYPE_CHECKING\nfrom . import low\n"
                  "if TYPE_CHECKING:\n    from .sub.deep import Y\n",
        "sub/__init__.py": "",
        "sub/deep.py": "import pkg.low\n"
                       "def later():\n    from ..mid import low\n",
        "top.py": "from importlib import import_module\n"
                  "def f():\n    return import_module('.low', 'pkg')\n",
    })
    graph = import_graph(root, "pkg")
    assert graph["pkg"] == {"pkg.top"}  # through the table of lazy names
    assert graph["pkg.mid"] == {"pkg.low", "pkg.sub.deep"}
    assert graph["pkg.sub.deep"] == {"pkg.low", "pkg.mid"}  # absolute, lazy and relative
    assert graph["pkg.top"] == {"pkg.low"}
    assert find_cycle(graph) == ["pkg.mid", "pkg.sub.deep", "pkg.mid"]
    (root / "sub" / "deep.py").write_text("import pkg.low\n")
    assert find_cycle(import_graph(root, "pkg")) is None
