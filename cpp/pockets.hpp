// Mutex pairs along the pockets of a polygon without holes (pockets.cpp; the method is
// src/convexdecomp/planar/pockets.py's docstring).
#pragma once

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

}  // namespace cd
