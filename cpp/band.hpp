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

// Heights at which to look for mutex pairs and the window of cut heights for each
// (src/convexdecomp/mutex.py, critical_levels): eps * (1 + margin) above each split and
// below each merge, and with cycles the middles of the split-merge spans longer than
// twice that (one per eps / 4 of height), sorted by (level, window).
struct CriticalLevels {
    std::vector<double> level;   // (L,)
    std::vector<double> window;  // (L, 2)
};
CriticalLevels critical_levels(const double* node_lo, const double* node_hi, index_t n_nodes,
                               const index_t* adjacency, index_t n_adj, double eps,
                               double margin);

// The epsilon-mutex point pairs of one planar sweep: critical levels, band pairs, one
// point per (node, level) at its interval's middle, and of the nodes crossing a level
// only those next to each other along it (mutex.py, mutex_node_pairs with `along`).
struct PointPairs {
    std::vector<double> a, b, window;  // (P, 2) each
};
PointPairs sweep_mutex_pairs(const Sweep& s, double eps, double margin);

// Largest directional concavity of a Reeb structure over its splits and merges.
double directional_concavity(const double* node_lo, const double* node_hi, index_t n_nodes,
                             const index_t* adjacency, index_t n_adj);

}  // namespace cd
