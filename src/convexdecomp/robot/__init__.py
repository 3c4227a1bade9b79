"""Robots in, robots out: a URDF or MJCF robot whose meshes become convex colliders.

Layers, each on top of the one before: :mod:`.paths` resolves mesh references as ROS and
MuJoCo users do, :mod:`.model` reads the robot file into its XML tree and a list of mesh
references, :mod:`.jobs` decomposes one mesh with the public
:func:`convexdecomp.decompose_solid`, :mod:`.cache` keeps the outcomes by content hash,
:mod:`.writer` plans the output robot, and :mod:`.api` runs them in that order. The 3D
engine knows nothing of robots.
"""

from typing import TYPE_CHECKING

from ..lazy import lazy_names

__all__ = ["decompose_robot", "RobotReport", "LinkReport"]

# Start-up budget: the command line reads the cache's constants (``robot.cache``) for its
# help text; the robot reader, writer and XML parser are imported on first use.
_LAZY = {name: ".api" for name in __all__}

if TYPE_CHECKING:
    from .api import LinkReport, RobotReport, decompose_robot

__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
