"""convexdecomp: convex shape decomposition (Liu, Liu & Latecki, CVPR 2010) and beyond.

Cut a shape into parts whose concavity is at most epsilon while the total length (2D) or
area (3D, n-D) of the cuts is minimal, from many height functions, their Reeb graphs, the
mutex pairs and candidate cuts they reveal, and an exact set-cover integer program.
"""

from typing import TYPE_CHECKING

from .errors import (
    ConvexDecompError,
    DecompositionTimeout,
    InputError,
    ParameterError,
    RobotError,
)
from .lazy import lazy_names
from .version import __version__ as __version__  # re-exported

__all__ = [
    "decompose", "load_shape", "Decomposition", "Cut", "decompose_solid",
    "SolidDecomposition", "decompose_robot", "RobotReport",
    "ConvexDecompError", "InputError", "ParameterError", "DecompositionTimeout", "RobotError",
]

# Start-up budget: ``import convexdecomp`` loads only the errors; each name below is
# imported on first use (PEP 562), so a 2D user never loads the 3D engine and vice versa.
_LAZY = {
    "decompose": ".api", "load_shape": ".planar.api",
    "Decomposition": ".planar.decomposition", "Cut": ".planar.result",
    "decompose_solid": ".solid.api", "SolidDecomposition": ".solid.decomposition",
    "decompose_robot": ".robot.api", "RobotReport": ".robot.api",
}

if TYPE_CHECKING:
    from .api import decompose
    from .planar.api import load_shape
    from .planar.decomposition import Decomposition
    from .planar.result import Cut
    from .robot.api import RobotReport, decompose_robot
    from .solid.api import decompose_solid
    from .solid.decomposition import SolidDecomposition


__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
