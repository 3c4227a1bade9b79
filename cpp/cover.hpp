// The rows of the set cover (which chord alone separates which mutex pair), found by
// walking tree paths, and their reduction by dominance (cover.cpp).
#pragma once

#include "core.hpp"

namespace cd {

// A 0/1 matrix as the sorted column list of each row (CSR without values).
// Columns are 32-bit: the rows of a detailed shape hold tens of millions of entries.
struct SparseRows {
    std::vector<index_t> indptr{0};
    std::vector<std::int32_t> indices;
    index_t n_cols = 0;
    std::vector<index_t> row_of;  // the row of each pair (pairs may share one)
};

// Calls visit(chord, beyond_a) for every bridge on the tree path between nodes a and b
// of the sweep: exactly the chords that alone separate a from b. beyond_a is true for
// the chords on a's side (a lies in the subtree beyond them).
template <typename Visit>
void walk_separating(const Sweep& s, index_t a, index_t b, Visit&& visit) {
    if (a < 0 || b < 0) return;
    while (a != b) {
        const bool from_a = s.depth[a] >= s.depth[b];
        index_t& v = from_a ? a : b;
        const index_t m = s.parent_edge[v];
        if (s.chord_is_bridge[m]) visit(m, from_a);
        v = s.adjacency[2 * m] == v ? s.adjacency[2 * m + 1] : s.adjacency[2 * m];
    }
}

// Sets out[c] for every chord c of positive length with an end within `tolerance` of
// one of `corners` (n_corners, 2): the chords out of those vertices.
void mark_chords_at(const Sweep& s, const double* corners, index_t n_corners,
                    double tolerance, std::uint8_t* out);

// The cheapest separating chord on each branch of each pair within its height window
// (any separating chord of the direction when none is in the window) is made active.
// Returns which pairs some chord of positive length separates at all.
std::vector<std::uint8_t> activate_pairs(const Sweep& s, const double* cost,
                                         const index_t* nodes_a, const index_t* nodes_b,
                                         const double* windows, index_t n_pairs,
                                         double tolerance, std::uint8_t* active);

// Rows of the cover over several directions: pair p's nodes in direction k are
// nodes_a[k][p], nodes_b[k][p]; column_of[k][chord] is the chord's column, or -1. A pair
// in the same nodes as an earlier one everywhere gives no second (identical) row.
// Raised when the rows would hold more than max_entries entries (the memory budget).
struct CoverTooLarge : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Which pairs share a row: the first pair of each distinct row, in order, and each
// pair's row (row_of). A pair shares the row of an earlier one in the same nodes of every
// sweep (nodes_a[k][p], nodes_b[k][p]).
std::vector<index_t> first_of_row(const std::vector<const index_t*>& nodes_a,
                                  const std::vector<const index_t*>& nodes_b, index_t n_pairs,
                                  std::vector<index_t>& row_of);

// Per sweep, by preorder position: the nearest ancestor-or-self whose tree edge to its
// parent is a candidate bridge (a chord with a column), and the same for the parent
// (-1 if none). A pair's row climbs from each of its nodes through those alone.
struct Climb {
    std::vector<index_t> up, up_parent;  // (N,)
    // At each candidate's position x, what a row's climb reads there, side by side: the
    // next candidate above (up_parent[x]), the end of x's subtree in preorder and x's
    // column (the rows of a gear-like silhouette are 17 million such steps).
    struct Step {
        index_t next, subtree_end;
        std::int32_t column;
    };
    std::vector<Step> step;  // (N,)
};
std::vector<Climb> climbs(const std::vector<const Sweep*>& sweeps,
                          const std::vector<const index_t*>& column_of);

SparseRows cover_rows(const std::vector<const Sweep*>& sweeps,
                      const std::vector<Climb>& climbs,
                      const std::vector<const index_t*>& nodes_a,
                      const std::vector<const index_t*>& nodes_b,
                      const std::vector<const index_t*>& column_of, index_t n_pairs,
                      index_t n_cols, index_t max_entries);

// Rows and columns kept after removing empty columns, duplicate and dominated rows (a row
// containing another is implied by it) and dominated columns (a column whose rows are a
// subset of those of a no-more-expensive column), repeated until nothing changes.
struct Reduced {
    std::vector<index_t> rows, cols;
};
Reduced reduce_cover(const index_t* indptr, const std::int32_t* indices, index_t n_rows,
                     index_t n_cols, const double* cost);

}  // namespace cd
