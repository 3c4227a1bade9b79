"""3D solids, point sets and n-D grids through the cell-graph engine (DESIGN.md section 2).

:func:`decompose_solid` reads the input, voxelises meshes, runs
:func:`convexdecomp.cells.engine.decompose_cells` and builds the hulls from the input's own
geometry; :mod:`.exports` writes them for simulators; :mod:`.measure` scores any set of
hulls against a mesh the same way (collision-aware two-sided Hausdorff distance).
"""

from typing import TYPE_CHECKING

from ..lazy import lazy_names

__all__ = ["decompose_solid", "is_solid_input", "SolidDecomposition", "SolidCut",
           "SolidProgress", "simplify_hull"]

# Start-up budget: importing a submodule (the CLI's ``solid.exports``) must not load the
# cell engine, scipy.ndimage and the hull code; these names are imported on first use.
_LAZY = {"decompose_solid": ".api", "is_solid_input": ".api", "SolidProgress": ".api",
         "SolidDecomposition": ".decomposition", "SolidCut": ".result",
         "simplify_hull": ".hull_simplify"}

if TYPE_CHECKING:
    from .api import SolidProgress, decompose_solid, is_solid_input
    from .decomposition import SolidDecomposition
    from .hull_simplify import simplify_hull
    from .result import SolidCut


__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
