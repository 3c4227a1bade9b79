// Depth of boundary samples below a convex hull (depth.cpp).
#pragma once

#include "core.hpp"

namespace cd {

struct HullDepths {
    std::vector<double> depth;  // distance to the nearest hull edge line
    std::vector<index_t> edge;  // that edge
};

HullDepths hull_depths(const double* points, index_t n_points, const double* ring,
                       index_t n_ring);

struct ChainPairs {
    std::vector<index_t> start, partner, deepest;
};

// For each vertex s of an open polyline, the first later vertex t (at most max_span
// further on) such that some vertex between them lies more than eps from the segment
// (s, t), and the farthest such vertex. The cap bounds the work along straight walls.
ChainPairs chain_pairs(const double* chain, index_t n, double eps, index_t max_span);

}  // namespace cd
