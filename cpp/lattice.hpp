// The cell engine's per-piece measure on a lattice box (lattice.cpp): which cells can be
// vertices of the cells' hull, and the deepest lattice point of a hull's band.
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"

namespace cd {

// The bounding box of some cells (rows `cells` of `grid_index`, n-D indices): its low
// corner and shape, and the row-major mask of the cells in it.
struct CellBox {
    std::vector<index_t> low, shape;
    std::vector<std::uint8_t> mask;
};
CellBox cell_box(const index_t* grid_index, index_t dim, const index_t* cells, index_t n_cells);

// Flat (row-major) indices, ascending, of the set cells of an n-D mask that are the
// first or the last set cell of their line along every axis: the only cells whose
// centres can be vertices of the set cells' convex hull.
std::vector<index_t> column_ends(const std::uint8_t* mask, const std::vector<index_t>& shape);

// Connected components of cells (rows of `grid_index`, each an n-D index in a box of
// `shape`) joined by shared faces, two cells only when their `side` agrees, numbered in
// the order of their lowest cell. Returns (the component of each cell, their count).
std::vector<index_t> side_components(const index_t* grid_index, index_t n_cells,
                                     const std::vector<index_t>& shape,
                                     const std::uint8_t* side, index_t& count);

struct BandMax {
    double value = 0.0;  // the largest value found (0 if none)
    index_t flat = -1;   // its row-major index in the box, -1 if no point qualifies
};

// Over the lattice points of a box (coordinates `axes`: shape[k] values per axis, one
// after the other) that lie in the convex body {x : normals x + offsets <= tol_out}
// and, if `inner` is set, not in {x : normals x + offsets <= tol_in}: the largest
// positive value of `values` (a row-major array of shape `full_shape`, the box at
// `start` in it), first in row-major order among equals. Each line along the last axis
// meets a convex body in one interval, so the facets are evaluated per line, not per
// point.
template <typename T>
BandMax hull_band_max(const double* normals, const double* offsets, index_t n_facets,
                      const double* axes, const std::vector<index_t>& shape,
                      const T* values, const std::vector<index_t>& full_shape,
                      const std::vector<index_t>& start, double tol_out, bool inner,
                      double tol_in);

}  // namespace cd
