"""Robots in, robots out: a URDF or MJCF robot whose meshes become convex colliders.

Layers, each on top of the one before: :mod:`.paths` resolves mesh references as ROS and
MuJoCo users do, :mod:`.model` reads the robot file into its XML tree and a list of mesh
references, :mod:`.jobs` decomposes one mesh with the public
:func:`convexdecomp.decompose_solid`, :mod:`.cache` keeps the outcomes by content hash,
:mod:`.writer` plans the output robot, and :mod:`.api` runs them in that order. The 3D
engine knows nothing of robots.
"""

from .api import LinkReport, RobotReport, decompose_robot

__all__ = ["decompose_robot", "RobotReport", "LinkReport"]
