// The rows of the set cover (which chord alone separates which mutex pair) as packed bit
// rows, and their reduction by dominance (cover.cpp).
#pragma once

#include "core.hpp"

namespace cd {

// Bit j of row r is word r * words + j / 64, bit j % 64.
struct BitRows {
    index_t rows = 0, cols = 0, words = 0;
    std::uint64_t* data = nullptr;
    bool get(index_t r, index_t c) const { return (data[r * words + c / 64] >> (c % 64)) & 1u; }
    void set(index_t r, index_t c) const { data[r * words + c / 64] |= std::uint64_t(1) << (c % 64); }
};

// The tree-side arrays of one direction's sweep.
struct Sides {
    const index_t* preorder_pos;
    const index_t* subtree_size;
    const index_t* far_node;
    const std::uint8_t* is_bridge;
};

inline bool far_side(const Sides& s, index_t node, index_t chord) {
    const index_t pos = s.preorder_pos[node < 0 ? 0 : node];
    const index_t lo = s.preorder_pos[s.far_node[chord]];
    return pos >= lo && pos < lo + s.subtree_size[s.far_node[chord]];
}

inline bool separates(const Sides& s, index_t a, index_t b, index_t chord) {
    return a >= 0 && b >= 0 && s.is_bridge[chord] && (far_side(s, a, chord) != far_side(s, b, chord));
}

// Sets the bits of columns col_offset + j (chord chords[j]) for every pair (rows).
void fill_separation(const Sides& s, const index_t* nodes_a, const index_t* nodes_b,
                     const index_t* rows, index_t n_rows, const index_t* chords,
                     index_t n_chords, index_t col_offset, const BitRows& out);

// The cheapest separating chord on each branch of each pair within its height window
// (any separating chord of the direction when none is in the window) is made active.
// Returns which pairs some chord of positive length separates at all.
std::vector<std::uint8_t> activate_pairs(const Sides& s, const double* chord_h,
                                         const double* chord_length, const double* cost,
                                         index_t n_chords, const index_t* nodes_a,
                                         const index_t* nodes_b, const double* windows,
                                         index_t n_pairs, double tolerance,
                                         std::uint8_t* active);

// Rows and columns kept after removing empty columns, duplicate and dominated rows (a row
// containing another is implied by it) and dominated columns (a column whose rows are a
// subset of those of a no-more-expensive column), repeated until nothing changes.
struct Reduced {
    std::vector<index_t> rows, cols;
};
Reduced reduce_cover(const BitRows& m, const double* cost);

}  // namespace cd
