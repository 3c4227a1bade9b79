// The planar hot path of convexdecomp: declarations shared by the sources in this folder.
// Every array is a flat, row-major std::vector; module.cpp turns them into numpy arrays.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace cd {

using index_t = std::int64_t;

// Raised when the sweep of a direction cannot be built consistently (floating-point ties
// that even the exact predicates cannot order, e.g. a polygon that touches itself).
struct SweepError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The trapezoid / Reeb structure of one polygon for one height function
// (src/convexdecomp/planar/sweep.py documents each field).
struct Sweep {
    double direction[2];
    std::vector<double> level;            // (L,)
    std::vector<index_t> vertex_rank;     // (V,)
    std::vector<double> edge_h0, edge_u0, edge_dh, edge_du;  // (E,)
    std::vector<index_t> edge_rank_lo, edge_rank_hi;        // (E,)
    std::vector<index_t> cross_start;     // (L,)
    std::vector<index_t> cross_edge;      // (C,)
    std::vector<index_t> node_slab, node_left, node_right;  // (N,)
    std::vector<index_t> node_start;      // (L,)
    std::vector<index_t> adjacency;       // (M, 2)
    std::vector<index_t> chord_level;     // (M,)
    std::vector<double> chord_segment;    // (M, 2, 2)
    std::vector<double> chord_length;     // (M,)
    std::vector<std::uint8_t> chord_is_bridge;  // (M,)
    std::vector<index_t> chord_far_node;  // (M,)
    std::vector<index_t> chord_end_edge;  // (M, 2)
    std::vector<index_t> preorder_pos, subtree_size;  // (N,)
    std::vector<index_t> parent_edge, depth;          // (N,) the depth-first tree
    // The same tree by preorder position (walks over it then read memory in order):
    // each position's parent position (-1 at the root), tree edge to it and subtree size.
    std::vector<index_t> pre_parent, pre_edge, pre_size;  // (N,)
};

// Euler intervals of a depth-first tree of an undirected graph and its bridges.
struct TreeSides {
    std::vector<index_t> preorder_pos, subtree_size, far_node;
    std::vector<std::uint8_t> is_bridge;
    std::vector<index_t> parent_edge, depth;  // per node: the tree edge to its parent (-1)
};

// Sweep of a connected polygon (vertices (V, 2), edges (E, 2)) along direction d.
Sweep build_sweep(const double* vertices, index_t n_vertices, const index_t* edges,
                  index_t n_edges, double dx, double dy);

// u of `edge` at `height` (level_pos: fractional level index, for edges of no height).
double edge_u_at(const Sweep& s, index_t edge, double height, double level_pos);

// Node of the sweep containing each point, or -1 outside.
std::vector<index_t> locate(const Sweep& s, const double* points, index_t n_points);

TreeSides tree_sides(index_t n_nodes, const index_t* lower, const index_t* upper,
                     index_t n_edges);

}  // namespace cd
