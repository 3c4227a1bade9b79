// Epsilon-mutex node pairs of a Reeb structure (any backend: planar trapezoids or cell
// slabs): two nodes that both cross a level L are mutex when they lie in different
// connected components of the structure clipped to the open band (L - eps, L + eps).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "band.hpp"

namespace cd {

namespace {

index_t find(std::vector<index_t>& parent, index_t v) {
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];  // path halving
        v = parent[v];
    }
    return v;
}

}  // namespace

BandPairs band_pairs(const double* node_lo, const double* node_hi, index_t n_nodes,
                     const double* chord_h, const index_t* adjacency, index_t n_adj,
                     const double* levels, index_t n_levels, double eps) {
    BandPairs out;
    if (n_nodes == 0 || n_levels == 0) return out;
    std::vector<index_t> by_height(n_adj), by_low(n_nodes);
    std::iota(by_height.begin(), by_height.end(), 0);
    std::iota(by_low.begin(), by_low.end(), 0);
    std::stable_sort(by_height.begin(), by_height.end(),
                     [&](index_t a, index_t b) { return chord_h[a] < chord_h[b]; });
    std::stable_sort(by_low.begin(), by_low.end(),
                     [&](index_t a, index_t b) { return node_lo[a] < node_lo[b]; });
    std::vector<double> sorted_h(n_adj), sorted_lo(n_nodes);
    for (index_t i = 0; i < n_adj; ++i) sorted_h[i] = chord_h[by_height[i]];
    for (index_t i = 0; i < n_nodes; ++i) sorted_lo[i] = node_lo[by_low[i]];
    double longest = 0.0;
    for (index_t v = 0; v < n_nodes; ++v) longest = std::max(longest, node_hi[v] - node_lo[v]);

    std::vector<index_t> parent(n_nodes);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<index_t> touched, crossing, label;
    for (index_t i = 0; i < n_levels; ++i) {
        const double level = levels[i];
        // Only what the band holds is visited: the adjacencies inside it (sorted by
        // height) and the nodes crossing its level (sorted by their lower height).
        const auto first = std::upper_bound(sorted_h.begin(), sorted_h.end(), level - eps);
        const auto last = std::lower_bound(sorted_h.begin(), sorted_h.end(), level + eps);
        touched.clear();
        for (auto it = first; it < last; ++it) {
            const index_t m = by_height[it - sorted_h.begin()];
            const index_t a = adjacency[2 * m], b = adjacency[2 * m + 1];
            touched.push_back(a);
            touched.push_back(b);
            const index_t ra = find(parent, a), rb = find(parent, b);
            if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
        const auto lo = std::lower_bound(sorted_lo.begin(), sorted_lo.end(), level - longest);
        const auto hi = std::lower_bound(sorted_lo.begin(), sorted_lo.end(), level);
        crossing.clear();
        label.clear();
        for (auto it = lo; it < hi; ++it) {
            const index_t v = by_low[it - sorted_lo.begin()];
            if (node_hi[v] > level) {
                crossing.push_back(v);
                label.push_back(find(parent, v));
            }
        }
        for (std::size_t j = 0; j < crossing.size(); ++j) {
            for (std::size_t k = j + 1; k < crossing.size(); ++k) {
                if (label[j] != label[k]) {
                    out.level.push_back(i);
                    out.a.push_back(crossing[j]);
                    out.b.push_back(crossing[k]);
                }
            }
        }
        for (index_t v : touched) parent[v] = v;
    }
    return out;
}

double directional_concavity(const double* node_lo, const double* node_hi, index_t n_nodes,
                             const index_t* adjacency, index_t n_adj) {
    // For a split at the top of node e (two or more adjacencies above it), the branches
    // are the components, among the nodes wholly above its height, of e's upper
    // neighbours; the split's concavity is the second-highest branch top minus the
    // height. Merges the same way downwards.
    std::vector<index_t> ups(n_nodes, 0), downs(n_nodes, 0), parent(n_nodes);
    for (index_t m = 0; m < n_adj; ++m) {
        ++ups[adjacency[2 * m]];
        ++downs[adjacency[2 * m + 1]];
    }
    double worst = 0.0;
    std::vector<index_t> roots;
    std::vector<double> extreme(n_nodes);
    for (int side = 0; side < 2; ++side) {
        const std::vector<index_t>& count = side == 0 ? ups : downs;
        for (index_t event = 0; event < n_nodes; ++event) {
            if (count[event] < 2) continue;
            const double h = side == 0 ? node_hi[event] : node_lo[event];
            auto keep = [&](index_t v) {
                return v != event && (side == 0 ? node_lo[v] >= h : node_hi[v] <= h);
            };
            std::iota(parent.begin(), parent.end(), 0);
            for (index_t m = 0; m < n_adj; ++m) {
                const index_t a = adjacency[2 * m], b = adjacency[2 * m + 1];
                if (!keep(a) || !keep(b)) continue;
                const index_t ra = find(parent, a), rb = find(parent, b);
                if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
            }
            // The reach of every component: its highest top (lowest bottom for merges).
            for (index_t v = 0; v < n_nodes; ++v) {
                extreme[v] = side == 0 ? -std::numeric_limits<double>::infinity()
                                       : std::numeric_limits<double>::infinity();
            }
            for (index_t v = 0; v < n_nodes; ++v) {
                if (!keep(v)) continue;
                const index_t r = find(parent, v);
                extreme[r] = side == 0 ? std::max(extreme[r], node_hi[v])
                                       : std::min(extreme[r], node_lo[v]);
            }
            roots.clear();
            for (index_t m = 0; m < n_adj; ++m) {
                const index_t end = adjacency[2 * m + side], other = adjacency[2 * m + 1 - side];
                if (end == event && keep(other)) roots.push_back(find(parent, other));
            }
            std::sort(roots.begin(), roots.end());
            roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
            if (roots.size() < 2) continue;
            std::vector<double> reach;
            for (index_t r : roots) reach.push_back(extreme[r]);
            std::sort(reach.begin(), reach.end());
            const double second = side == 0 ? reach[reach.size() - 2] : reach[1];
            worst = std::max(worst, std::fabs(second - h));
        }
    }
    return worst;
}

}  // namespace cd
