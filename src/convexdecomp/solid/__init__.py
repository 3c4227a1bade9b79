"""3D solids, point sets and n-D grids through the cell-graph engine (DESIGN.md section 2).

:func:`decompose_solid` reads the input, voxelises meshes, runs
:func:`convexdecomp.cells.engine.decompose_cells` and builds the hulls from the input's own
geometry; :mod:`.exports` writes them for simulators; :mod:`.measure` scores any set of
hulls against a mesh the same way (collision-aware two-sided Hausdorff distance).
"""

from .api import decompose_solid, is_solid_input
from .result import SolidCut, SolidDecomposition

__all__ = ["decompose_solid", "is_solid_input", "SolidDecomposition", "SolidCut"]
