// The exact trapezoid / Reeb structure of a polygon for one height function, point
// location in it, and the Euler intervals and bridges of its adjacency graph.
//
// For a direction d, h = <p, d> is the height and u = <p, d_perp> the position along the
// level line. Vertices are sorted by (h, u) (a symbolic tilt breaks exact height ties);
// between two consecutive vertex heights (a slab) the crossing edges are fixed, and each
// pair of consecutive crossings bounds a trapezoid (a node). Nodes of adjacent slabs that
// share a bounding edge touch; each such adjacency is one chord (a candidate cut).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core.hpp"
#include "predicates.hpp"

namespace cd {

double edge_u_at(const Sweep& s, index_t e, double height, double level_pos) {
    const double dh = s.edge_dh[e];
    double t;
    if (dh <= 0.0) {  // no height extent: interpolate by rank between its two vertices
        const double lo = static_cast<double>(s.edge_rank_lo[e]);
        const double span = std::max<double>(static_cast<double>(s.edge_rank_hi[e]) - lo, 1.0);
        t = (level_pos - lo) / span;
    } else {
        t = (height - s.edge_h0[e]) / dh;
    }
    t = std::min(1.0, std::max(0.0, t));
    return s.edge_u0[e] + t * s.edge_du[e];
}

namespace {

// Exact order of two edges that both cross slab k: +1 if a lies right of b (larger u),
// -1 left, 0 undecided. Used only where the floating-point u of the two are too close.
int exact_order(const double* xy, const index_t* low, const index_t* high,
                const std::vector<index_t>& rank, index_t a, index_t b) {
    auto side = [&](index_t of_edge, index_t vertex) {
        // +1 when `vertex` is on the +u side of `of_edge` directed upwards.
        const double* p = xy + 2 * low[of_edge];
        const double* q = xy + 2 * high[of_edge];
        const double* r = xy + 2 * vertex;
        return orient2d(p[0], p[1], q[0], q[1], r[0], r[1]);
    };
    if (low[a] == low[b]) {  // a fan from one vertex: compare the upper ends
        const int o = side(b, high[a]);
        if (o) return o;
    } else if (high[a] == high[b]) {
        const int o = side(b, low[a]);
        if (o) return o;
    }
    // The higher of the two lower ends lies within the other edge's height span.
    if (rank[low[a]] >= rank[low[b]]) {
        const int o = side(b, low[a]);
        if (o) return o;
        const int p = side(b, high[a]);
        if (p && rank[high[a]] <= rank[high[b]]) return p;
    } else {
        const int o = side(a, low[b]);
        if (o) return -o;
        const int p = side(a, high[b]);
        if (p && rank[high[b]] <= rank[high[a]]) return -p;
    }
    return 0;
}

}  // namespace

Sweep build_sweep(const double* xy, index_t n_vertices, const index_t* edges,
                  index_t n_edges, double dx, double dy) {
    Sweep s;
    s.direction[0] = dx;
    s.direction[1] = dy;
    const double px = -dy, py = dx;
    std::vector<double> h(n_vertices), u(n_vertices);
    for (index_t v = 0; v < n_vertices; ++v) {
        h[v] = xy[2 * v] * dx + xy[2 * v + 1] * dy;
        u[v] = xy[2 * v] * px + xy[2 * v + 1] * py;
    }
    std::vector<index_t> order(n_vertices);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](index_t a, index_t b) {
        return h[a] < h[b] || (h[a] == h[b] && u[a] < u[b]);
    });
    s.vertex_rank.assign(n_vertices, 0);
    s.level.resize(n_vertices);
    for (index_t k = 0; k < n_vertices; ++k) {
        s.vertex_rank[order[k]] = k;
        s.level[k] = h[order[k]];
    }
    const auto& rank = s.vertex_rank;
    const index_t n_levels = n_vertices;
    const index_t n_slabs = n_levels - 1;
    if (n_slabs < 1) throw SweepError("a polygon needs at least three vertices");

    std::vector<index_t> low(n_edges), high(n_edges);
    s.edge_h0.resize(n_edges);
    s.edge_u0.resize(n_edges);
    s.edge_dh.resize(n_edges);
    s.edge_du.resize(n_edges);
    s.edge_rank_lo.resize(n_edges);
    s.edge_rank_hi.resize(n_edges);
    std::vector<index_t> per_slab(n_slabs + 1, 0), crossing_change(n_levels, 0);
    for (index_t e = 0; e < n_edges; ++e) {
        const index_t a = edges[2 * e], b = edges[2 * e + 1];
        const bool forward = rank[a] < rank[b];
        low[e] = forward ? a : b;
        high[e] = forward ? b : a;
        s.edge_rank_lo[e] = rank[low[e]];
        s.edge_rank_hi[e] = rank[high[e]];
        s.edge_h0[e] = h[low[e]];
        s.edge_u0[e] = u[low[e]];
        s.edge_dh[e] = h[high[e]] - h[low[e]];
        s.edge_du[e] = u[high[e]] - u[low[e]];
        ++crossing_change[s.edge_rank_lo[e]];  // the edge crosses slabs lo .. hi - 1
        --crossing_change[s.edge_rank_hi[e]];
    }
    for (index_t k = 0, crossing = 0; k < n_slabs; ++k) {
        crossing += crossing_change[k];
        if (crossing % 2) {
            throw SweepError("odd number of boundary crossings in a slab (degenerate ties)");
        }
        per_slab[k + 1] = per_slab[k] + crossing;
    }
    s.cross_start = per_slab;  // (L,) = slabs + 1
    const index_t n_cross = s.cross_start[n_slabs];
    s.cross_edge.assign(n_cross, 0);
    {
        std::vector<index_t> fill(s.cross_start.begin(), s.cross_start.end() - 1);
        for (index_t e = 0; e < n_edges; ++e) {  // edge order: ties keep it (stable)
            for (index_t k = s.edge_rank_lo[e]; k < s.edge_rank_hi[e]; ++k) {
                s.cross_edge[fill[k]++] = e;
            }
        }
    }
    // Within each slab, crossings by u at mid-slab; where two are too close to order in
    // floating point, the exact orientation of their end points decides.
    double extent = 0.0;
    for (index_t v = 0; v < n_vertices; ++v) {
        extent = std::max(extent, std::max(std::fabs(h[v]), std::fabs(u[v])));
    }
    const double close = 64.0 * std::numeric_limits<double>::epsilon() * extent;
    std::vector<std::pair<double, index_t>> slab_items;
    for (index_t k = 0; k < n_slabs; ++k) {
        const index_t b = s.cross_start[k], e = s.cross_start[k + 1];
        const double mid = 0.5 * (s.level[k] + s.level[k + 1]);
        slab_items.clear();
        for (index_t i = b; i < e; ++i) {
            slab_items.emplace_back(edge_u_at(s, s.cross_edge[i], mid, k + 0.5), s.cross_edge[i]);
        }
        std::stable_sort(slab_items.begin(), slab_items.end(),
                         [](const auto& x, const auto& y) { return x.first < y.first; });
        // Insertion pass over near ties only (a transitive order is not guaranteed there,
        // so no std::sort with that comparator).
        for (std::size_t i = 1; i < slab_items.size(); ++i) {
            std::size_t j = i;
            while (j > 0 && slab_items[j].first - slab_items[j - 1].first <= close &&
                   exact_order(xy, low.data(), high.data(), rank, slab_items[j - 1].second,
                               slab_items[j].second) > 0) {
                std::swap(slab_items[j], slab_items[j - 1]);
                --j;
            }
        }
        for (index_t i = b; i < e; ++i) {
            s.cross_edge[i] = slab_items[i - b].second;
        }
    }

    // Nodes: consecutive pairs of crossings in each slab.
    const index_t n_nodes = n_cross / 2;
    s.node_slab.resize(n_nodes);
    s.node_left.resize(n_nodes);
    s.node_right.resize(n_nodes);
    s.node_start.resize(n_levels);
    s.node_start[0] = 0;
    for (index_t k = 0; k < n_slabs; ++k) {
        s.node_start[k + 1] = s.cross_start[k + 1] / 2;
        for (index_t i = s.cross_start[k]; i < s.cross_start[k + 1]; i += 2) {
            const index_t node = i / 2;
            s.node_slab[node] = k;
            s.node_left[node] = s.cross_edge[i];
            s.node_right[node] = s.cross_edge[i + 1];
        }
    }

    // Nodes of slabs k and k+1 touch where they share their left or their right edge (an
    // edge passing a vertex level keeps its parity, so it bounds the same side).
    std::vector<index_t> edge_offset(n_edges + 1, 0);
    for (index_t e = 0; e < n_edges; ++e) {
        edge_offset[e + 1] = edge_offset[e] + (s.edge_rank_hi[e] - s.edge_rank_lo[e]);
    }
    std::vector<index_t> node_of(edge_offset[n_edges], -1);
    std::vector<std::int8_t> side_of(edge_offset[n_edges], 0);
    for (index_t i = 0; i < n_cross; ++i) {
        const index_t e = s.cross_edge[i];
        const index_t node = i / 2;
        const index_t slot = edge_offset[e] + (s.node_slab[node] - s.edge_rank_lo[e]);
        node_of[slot] = node;
        side_of[slot] = static_cast<std::int8_t>(i % 2);
    }
    // Each node of slab k touches, in slab k + 1, the node its left edge bounds there and
    // the node its right edge bounds (when the edge goes on): read node by node, these
    // come sorted by lower node, and of one lower node the left one first (edges do not
    // cross), so no sort is needed; a node whose two edges both go on into the same node
    // touches it once.
    std::vector<std::pair<index_t, index_t>> adjacency;
    adjacency.reserve(n_nodes + 1);
    for (index_t node = 0; node < n_nodes; ++node) {
        const index_t k = s.node_slab[node];
        index_t found[2] = {-1, -1};
        for (int side = 0; side < 2; ++side) {
            const index_t e = side ? s.node_right[node] : s.node_left[node];
            if (s.edge_rank_hi[e] <= k + 1) continue;  // the edge ends at the level
            const index_t slot = edge_offset[e] + (k + 1 - s.edge_rank_lo[e]);
            if (side_of[slot] != side) {
                throw SweepError("an edge changes sides between slabs (degenerate ties)");
            }
            found[side] = node_of[slot];
        }
        // (Should a tie the exact predicates leave undecided order them the other way,
        // the pair is still listed in order.)
        if (found[0] >= 0 && found[1] >= 0 && found[1] < found[0]) std::swap(found[0], found[1]);
        if (found[0] >= 0) adjacency.emplace_back(node, found[0]);
        if (found[1] >= 0 && found[1] != found[0]) adjacency.emplace_back(node, found[1]);
    }
    const index_t n_adj = static_cast<index_t>(adjacency.size());
    s.adjacency.resize(2 * n_adj);
    s.chord_level.resize(n_adj);
    s.chord_segment.resize(4 * n_adj);
    s.chord_length.resize(n_adj);
    s.chord_end_edge.resize(2 * n_adj);
    std::vector<index_t> lower(n_adj), upper(n_adj);
    for (index_t m = 0; m < n_adj; ++m) {
        const index_t lo = adjacency[m].first, up = adjacency[m].second;
        lower[m] = lo;
        upper[m] = up;
        s.adjacency[2 * m] = lo;
        s.adjacency[2 * m + 1] = up;
        const index_t lev = s.node_slab[up];
        s.chord_level[m] = lev;
        const double ch = s.level[lev];
        const double pos = static_cast<double>(lev);
        // A chord ends where the inner of the two nodes' bounding edges meets its level.
        const double left_lo = edge_u_at(s, s.node_left[lo], ch, pos);
        const double left_up = edge_u_at(s, s.node_left[up], ch, pos);
        const double right_lo = edge_u_at(s, s.node_right[lo], ch, pos);
        const double right_up = edge_u_at(s, s.node_right[up], ch, pos);
        const double ul = std::max(left_lo, left_up);
        const double ur = std::max(std::min(right_lo, right_up), ul);
        s.chord_end_edge[2 * m] = left_lo >= left_up ? s.node_left[lo] : s.node_left[up];
        s.chord_end_edge[2 * m + 1] = right_lo <= right_up ? s.node_right[lo] : s.node_right[up];
        s.chord_segment[4 * m + 0] = ch * dx + ul * px;
        s.chord_segment[4 * m + 1] = ch * dy + ul * py;
        s.chord_segment[4 * m + 2] = ch * dx + ur * px;
        s.chord_segment[4 * m + 3] = ch * dy + ur * py;
        s.chord_length[m] = ur - ul;
    }
    TreeSides t = tree_sides(n_nodes, lower.data(), upper.data(), n_adj);
    for (index_t v = 0; v < n_nodes; ++v) {
        if (t.preorder_pos[v] < 0) throw SweepError("the level-set graph is not connected");
    }
    s.preorder_pos = std::move(t.preorder_pos);
    s.subtree_size = std::move(t.subtree_size);
    s.chord_far_node = std::move(t.far_node);
    s.chord_is_bridge = std::move(t.is_bridge);
    s.parent_edge = std::move(t.parent_edge);
    s.depth = std::move(t.depth);
    s.pre_parent.assign(n_nodes, -1);
    s.pre_edge.assign(n_nodes, -1);
    s.pre_size.assign(n_nodes, 0);
    for (index_t v = 0; v < n_nodes; ++v) {
        const index_t i = s.preorder_pos[v], m = s.parent_edge[v];
        s.pre_edge[i] = m;
        s.pre_size[i] = s.subtree_size[v];
        if (m >= 0) {
            s.pre_parent[i] = s.preorder_pos[s.adjacency[2 * m] == v ? s.adjacency[2 * m + 1]
                                                                     : s.adjacency[2 * m]];
        }
    }
    return s;
}

std::vector<index_t> locate(const Sweep& s, const double* points, index_t n_points) {
    std::vector<index_t> out(n_points, -1);
    const double dx = s.direction[0], dy = s.direction[1];
    const index_t n_levels = static_cast<index_t>(s.level.size());
    if (n_levels < 2) return out;
    for (index_t q = 0; q < n_points; ++q) {
        const double x = points[2 * q], y = points[2 * q + 1];
        const double h = x * dx + y * dy;
        const double u = -x * dy + y * dx;
        if (!(h >= s.level.front() && h <= s.level.back())) continue;
        index_t slab = std::upper_bound(s.level.begin(), s.level.end(), h) - s.level.begin() - 1;
        slab = std::min<index_t>(std::max<index_t>(slab, 0), n_levels - 2);
        const index_t b = s.cross_start[slab], e = s.cross_start[slab + 1];
        // Crossings are sorted by u within a slab and do not cross: binary search.
        index_t lo = 0, hi = e - b;
        while (lo < hi) {
            const index_t mid = (lo + hi) / 2;
            if (edge_u_at(s, s.cross_edge[b + mid], h, slab + 0.5) < u) lo = mid + 1;
            else hi = mid;
        }
        if (lo % 2 == 1) out[q] = s.node_start[slab] + lo / 2;
    }
    return out;
}

TreeSides tree_sides(index_t n_nodes, const index_t* lower, const index_t* upper,
                     index_t n_edges) {
    // Adjacency lists (CSR), neighbours in edge order.
    std::vector<index_t> start(n_nodes + 1, 0), nbr(2 * n_edges), eid(2 * n_edges);
    for (index_t m = 0; m < n_edges; ++m) {
        ++start[lower[m] + 1];
        ++start[upper[m] + 1];
    }
    for (index_t v = 0; v < n_nodes; ++v) start[v + 1] += start[v];
    {
        std::vector<index_t> fill(start.begin(), start.end() - 1);
        for (index_t m = 0; m < n_edges; ++m) {
            nbr[fill[lower[m]]] = upper[m];
            eid[fill[lower[m]]++] = m;
            nbr[fill[upper[m]]] = lower[m];
            eid[fill[upper[m]]++] = m;
        }
    }
    TreeSides t;
    t.preorder_pos.assign(n_nodes, -1);
    t.subtree_size.assign(n_nodes, 1);
    t.far_node.assign(n_edges, 0);
    t.is_bridge.assign(n_edges, 0);
    if (n_nodes == 0) return t;
    std::vector<index_t> parent_edge(n_nodes, -1), depth(n_nodes, 0), low(n_nodes), next(n_nodes);
    std::vector<index_t> stack;
    stack.reserve(n_nodes);
    index_t counter = 0;
    // Iterative depth-first search from node 0, with Tarjan's low-link for bridges.
    t.preorder_pos[0] = counter++;
    low[0] = 0;
    next[0] = start[0];
    stack.push_back(0);
    while (!stack.empty()) {
        const index_t v = stack.back();
        if (next[v] < start[v + 1]) {
            const index_t k = next[v]++;
            const index_t w = nbr[k], m = eid[k];
            if (m == parent_edge[v]) continue;
            if (t.preorder_pos[w] < 0) {
                parent_edge[w] = m;
                depth[w] = depth[v] + 1;
                t.preorder_pos[w] = counter++;
                low[w] = t.preorder_pos[w];
                next[w] = start[w];
                stack.push_back(w);
            } else {
                low[v] = std::min(low[v], t.preorder_pos[w]);
            }
        } else {
            stack.pop_back();
            if (!stack.empty()) {
                const index_t p = stack.back();
                t.subtree_size[p] += t.subtree_size[v];
                low[p] = std::min(low[p], low[v]);
                const index_t m = parent_edge[v];
                t.is_bridge[m] = low[v] > t.preorder_pos[p];
            }
        }
    }
    // Nodes not reached from node 0 keep preorder position -1 (the caller decides).
    for (index_t m = 0; m < n_edges; ++m) {
        // The far side of a tree adjacency is its child; of any other, its lower node.
        t.far_node[m] = parent_edge[upper[m]] == m ? upper[m] : lower[m];
    }
    t.parent_edge = std::move(parent_edge);
    t.depth = std::move(depth);
    return t;
}

}  // namespace cd
