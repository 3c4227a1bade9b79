"""Cell-graph backend (DESIGN.md section 2): voxel grids of any dimension and point sets.

:mod:`.graph` holds the cells and the slab (Reeb) structure of a direction; :mod:`.engine`
runs the mutex-pair / set-cover / verification loop on them. Meshes reach it through
:func:`convexdecomp.decompose_solid`.
"""
