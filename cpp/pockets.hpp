// Mutex pairs along the pockets of a polygon without holes (pockets.cpp; the method is
// src/convexdecomp/planar/pockets.py's docstring).
#pragma once

#include <vector>

#include "core.hpp"

namespace cd {

struct PocketSettings {
    double start_spacing;  // pair starts along a pocket, a fraction of eps
    double inset;          // the points are moved this fraction of eps into the polygon
    double slide;          // ... after this fraction of eps along the boundary
    index_t bisections;    // steps placing a pair's second point on its edge
    index_t max_span;      // samples between a pair's points, at most
};

struct PocketPairs {
    std::vector<double> a, b, bottom;  // (P, 2) each: the pair and its chain's deepest vertex
};

// The pairs of the pockets deeper than eps of the polygon whose outer ring is `ring`
// (n vertices, counter-clockwise, not closed), each pair (factor * eps)-mutex.
PocketPairs pocket_pairs(const double* ring, index_t n, double eps, double factor,
                         const PocketSettings& settings);

// Pairs over several directions: points (P, 2) each, the cut window (P, 2) and the
// index of the direction each belongs to.
struct DirectedPairs {
    std::vector<double> a, b, window;
    std::vector<index_t> direction;
};

// pocket_pairs, each pair given the one of `directions` (n_dirs, 2) most nearly along its
// own normal (the first of equals), and its window: the heights there of its two points
// and its chain's deepest vertex, widened by their span on each side (where its cheapest
// cuts lie).
DirectedPairs directed_pocket_pairs(const double* ring, index_t n, const double* directions,
                                    index_t n_dirs, double eps, double factor,
                                    const PocketSettings& settings);

}  // namespace cd
