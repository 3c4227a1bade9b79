// A cut tried in a new place between the two parts it separates (recut.cpp; the cut
// refinement of planar/refine.py).
#pragma once

#include <optional>

#include "arrangement.hpp"

namespace cd {

struct TwoPieces {
    Faces faces;                // the two faces, largest first
    std::vector<double> depth;  // (2,) each one's depth concavity
};

// The two pieces the chord a-b cuts a polygon (closed rings coords[offsets[r]:...]) into,
// and their depths sampled at `spacing`; nothing if the chord is shorter than `tol`,
// leaves the polygon by more than `tol`, runs within `tol` of its boundary at a quarter,
// half or three quarters of its length, or does not cut it in exactly two.
std::optional<TwoPieces> split_in_two(const double* coords, const index_t* offsets,
                                      index_t n_rings, const double* a, const double* b,
                                      double snap, double extend, double tol, double spacing,
                                      index_t exact_hull_vertices);

}  // namespace cd
