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

}  // namespace cd
