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

CriticalLevels critical_levels(const double* node_lo, const double* node_hi, index_t n_nodes,
                               const index_t* adjacency, index_t n_adj, double eps,
                               double margin) {
    CriticalLevels out;
    if (n_nodes == 0) return out;
    std::vector<index_t> ups(n_nodes, 0), downs(n_nodes, 0);
    for (index_t m = 0; m < n_adj; ++m) {
        ++ups[adjacency[2 * m]];
        ++downs[adjacency[2 * m + 1]];
    }
    const double offset = eps * (1.0 + margin);
    std::vector<double> split_h, merge_h;
    for (index_t v = 0; v < n_nodes; ++v) {
        if (ups[v] >= 2) split_h.push_back(node_hi[v]);
    }
    for (index_t v = 0; v < n_nodes; ++v) {
        if (downs[v] >= 2) merge_h.push_back(node_lo[v]);
    }
    std::vector<double> level, low, high;
    for (double h : split_h) {
        level.push_back(h + offset);
        low.push_back(h);
        high.push_back(h + offset);
    }
    for (double h : merge_h) {
        level.push_back(h - offset);
        low.push_back(h - offset);
        high.push_back(h);
    }
    if (n_adj >= n_nodes && !split_h.empty() && !merge_h.empty()) {
        // Many splits and merges (pixel or voxel noise) make many nearly equal middles:
        // one level per eps / 4 of height, with the union of their windows; the first of
        // each in row-major order of (split, merge) gives the level.
        struct Middle {
            double key, mid, split, merge;
            std::size_t order;
        };
        std::vector<Middle> middles;
        for (double sh : split_h) {
            for (double mh : merge_h) {
                if (mh - sh > 2 * offset) {
                    const double mid = 0.5 * (mh + sh);
                    middles.push_back({std::nearbyint(mid / (eps / 4)), mid, sh, mh,
                                       middles.size()});
                }
            }
        }
        std::stable_sort(middles.begin(), middles.end(),
                         [](const Middle& a, const Middle& b) { return a.key < b.key; });
        for (std::size_t i = 0; i < middles.size();) {
            std::size_t j = i;
            double lo = INFINITY, hi = -INFINITY;
            for (; j < middles.size() && middles[j].key == middles[i].key; ++j) {
                lo = std::min(lo, middles[j].split);
                hi = std::max(hi, middles[j].merge);
            }
            level.push_back(middles[i].mid);  // the first in row-major order (stable)
            low.push_back(lo);
            high.push_back(hi);
            i = j;
        }
    }
    double bottom = INFINITY, top = -INFINITY;
    for (index_t v = 0; v < n_nodes; ++v) {
        bottom = std::min(bottom, node_lo[v]);
        top = std::max(top, node_hi[v]);
    }
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < level.size(); ++i) {
        if (level[i] > bottom && level[i] < top) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (level[a] != level[b]) return level[a] < level[b];
        if (low[a] != low[b]) return low[a] < low[b];
        return high[a] < high[b];
    });
    for (std::size_t i : order) {
        out.level.push_back(level[i]);
        out.window.push_back(low[i]);
        out.window.push_back(high[i]);
    }
    return out;
}

PointPairs sweep_mutex_pairs(const Sweep& s, double eps, double margin) {
    PointPairs out;
    const index_t n_nodes = static_cast<index_t>(s.node_slab.size());
    const index_t n_adj = static_cast<index_t>(s.chord_level.size());
    std::vector<double> node_lo(n_nodes), node_hi(n_nodes), chord_h(n_adj);
    for (index_t v = 0; v < n_nodes; ++v) {
        node_lo[v] = s.level[s.node_slab[v]];
        node_hi[v] = s.level[s.node_slab[v] + 1];
    }
    for (index_t m = 0; m < n_adj; ++m) chord_h[m] = s.level[s.chord_level[m]];
    const CriticalLevels levels = critical_levels(node_lo.data(), node_hi.data(), n_nodes,
                                                  s.adjacency.data(), n_adj, eps, margin);
    const index_t n_levels = static_cast<index_t>(levels.level.size());
    if (n_levels == 0) return out;
    const BandPairs pairs = band_pairs(node_lo.data(), node_hi.data(), n_nodes, chord_h.data(),
                                       s.adjacency.data(), n_adj, levels.level.data(),
                                       n_levels, eps);
    const std::size_t k = pairs.a.size();
    if (k == 0) return out;
    // One point per (level, node) entry that takes part in a pair, entries in key order.
    std::vector<index_t> keys(2 * k);
    for (std::size_t p = 0; p < k; ++p) {
        keys[p] = pairs.level[p] * n_nodes + pairs.a[p];
        keys[k + p] = pairs.level[p] * n_nodes + pairs.b[p];
    }
    std::vector<index_t> used(keys);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    const double dx = s.direction[0], dy = s.direction[1];
    std::vector<double> px(used.size()), py(used.size()), along(used.size());
    std::vector<index_t> at(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) {
        const index_t node = used[i] % n_nodes;
        at[i] = used[i] / n_nodes;
        const double h = levels.level[at[i]];
        const double pos = static_cast<double>(s.node_slab[node]) + 0.5;
        const double u = (edge_u_at(s, s.node_left[node], h, pos) +
                          edge_u_at(s, s.node_right[node], h, pos)) / 2;
        px[i] = h * dx + u * -dy;
        py[i] = h * dy + u * dx;
        along[i] = px[i] * -dy + py[i] * dx;  // position along the level line
    }
    // Rank of each entry among its level's entries by position (numpy's lexsort order).
    std::vector<std::size_t> order(used.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (at[a] != at[b]) return at[a] < at[b];
        return along[a] < along[b];
    });
    std::vector<index_t> rank(used.size());
    for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<index_t>(r);
    auto entry = [&](index_t key) {
        return static_cast<std::size_t>(std::lower_bound(used.begin(), used.end(), key) - used.begin());
    };
    for (std::size_t p = 0; p < k; ++p) {
        const std::size_t ea = entry(keys[p]), eb = entry(keys[k + p]);
        const index_t gap = rank[ea] - rank[eb];
        if (gap != 1 && gap != -1) continue;
        out.a.insert(out.a.end(), {px[ea], py[ea]});
        out.b.insert(out.b.end(), {px[eb], py[eb]});
        out.window.insert(out.window.end(), {levels.window[2 * pairs.level[p]],
                                             levels.window[2 * pairs.level[p] + 1]});
    }
    return out;
}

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
