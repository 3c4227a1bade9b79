"""Cell-graph backend (DESIGN.md section 2): voxel grids of any dimension and point sets.

Work in progress toward 3D solids and n-D (issue 3): the cell graph and its slab / Reeb
structure exist; mutex pairs, cuts as cross-sections and the verification loop do not yet.
"""
