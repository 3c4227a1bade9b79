"""Names a package imports on first use (PEP 562), for the start-up budget: ``import
convexdecomp`` loads no engine, and the command line reads constants of the solid, batch
and robot packages without loading their engines.

Examples
--------
A package whose ``sqrt`` comes from :mod:`math` on first use (a package's own table names
its submodules relatively, as ``{"run_batch": ".run"}``):

>>> import sys, types
>>> package = sys.modules["demo"] = types.ModuleType("demo")
>>> package.__getattr__, package.__dir__ = lazy_names("demo", {"sqrt": "math"}, ["sqrt"])
>>> "sqrt" in vars(package), package.sqrt(4.0), "sqrt" in vars(package)
(False, 2.0, True)
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import import_module

__all__ = ["lazy_names"]

#: What the packages import to be lazy, left out of their ``dir()``.
_HELPERS = {"TYPE_CHECKING", "lazy_names"}


def lazy_names(package: str, table: dict[str, str],
               public: list[str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of `package`, whose names in `table` (name ->
    relative submodule) are imported on first use and then kept in its namespace.
    `public` is its ``__all__``: ``dir()`` lists them as if imported eagerly."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str) -> object:
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(table[name], package), name)
        namespace[name] = value  # later look-ups do not come back here
        return value

    def __dir__() -> list[str]:
        return sorted((set(namespace) - _HELPERS) | set(public))

    return __getattr__, __dir__
