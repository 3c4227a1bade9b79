"""convexdecomp: convex shape decomposition (Liu, Liu & Latecki, CVPR 2010) and beyond.

Cut a shape into parts whose concavity is at most epsilon while the total length (2D) or
area (3D, n-D) of the cuts is minimal, from many height functions, their Reeb graphs, the
mutex pairs and candidate cuts they reveal, and an exact set-cover integer program.
"""

from .api import decompose, load_shape
from .errors import ConvexDecompError, DecompositionTimeout, InputError, ParameterError
from .planar.result import Cut, Decomposition
from .solid import SolidDecomposition, decompose_solid

__all__ = [
    "decompose", "load_shape", "Decomposition", "Cut", "decompose_solid",
    "SolidDecomposition",
    "ConvexDecompError", "InputError", "ParameterError", "DecompositionTimeout",
]
__version__ = "0.1.0"
