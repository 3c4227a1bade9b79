// Epsilon-mutex node pairs from band components (band.cpp).
#pragma once

#include "core.hpp"

namespace cd {

struct BandPairs {
    std::vector<index_t> level, a, b;  // pair p: nodes a[p], b[p] at levels[level[p]]
};

BandPairs band_pairs(const double* node_lo, const double* node_hi, index_t n_nodes,
                     const double* chord_h, const index_t* adjacency, index_t n_adj,
                     const double* levels, index_t n_levels, double eps);

// Largest directional concavity of a Reeb structure over its splits and merges.
double directional_concavity(const double* node_lo, const double* node_hi, index_t n_nodes,
                             const index_t* adjacency, index_t n_adj);

}  // namespace cd
