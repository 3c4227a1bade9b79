// The join of parts across cuts (merge.hpp), step for step as planar/merging.py had it.
#include "merge.hpp"

#include <algorithm>
#include <numeric>
#include <set>
#include <tuple>

#include "slide.hpp"

namespace cd {

namespace {

// Disjoint sets, each named by its smallest member (planar/unionfind.py).
struct Sets {
    std::vector<index_t> root;
    explicit Sets(index_t n) : root(n) { std::iota(root.begin(), root.end(), 0); }
    index_t find(index_t i) {
        while (root[i] != i) {
            root[i] = root[root[i]];
            i = root[i];
        }
        return i;
    }
};

}  // namespace

Merged merge_parts(std::vector<PartRingList> parts, std::vector<double> depths,
                   const std::vector<double>& segments, const std::vector<double>& lengths,
                   const std::vector<double>& limits, double offset, double spacing,
                   index_t exact_hull_vertices) {
    Merged out;
    const index_t k_cuts = static_cast<index_t>(lengths.size());
    const index_t n_parts = static_cast<index_t>(parts.size());
    if (k_cuts == 0 || n_parts < 2) {
        out.parts = std::move(parts);
        out.depths = std::move(depths);
        return out;
    }
    const std::vector<index_t> owner = cut_owners(parts, segments, offset);
    Sets sets(n_parts);
    std::vector<index_t> version(n_parts, 0);
    // A pair of parts (as they were: their versions) that failed across a limit.
    std::set<std::tuple<index_t, index_t, index_t, index_t, double>> failed;
    std::vector<index_t> order(k_cuts);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](index_t i, index_t j) { return lengths[i] > lengths[j]; });
    for (bool changed = true; changed;) {
        changed = false;
        for (const index_t k : order) {
            if (owner[2 * k] < 0 || owner[2 * k + 1] < 0) continue;
            index_t a = sets.find(owner[2 * k]), b = sets.find(owner[2 * k + 1]);
            if (a == b) continue;
            if (b < a) std::swap(a, b);
            const auto key = std::make_tuple(a, b, version[a], version[b], limits[k]);
            if (failed.count(key)) continue;
            std::optional<std::vector<double>> joined = join_parts(parts[a], parts[b]);
            const double depth =
                joined ? clockwise_depth(*joined, spacing, exact_hull_vertices) : 0.0;
            if (!joined || depth > limits[k]) {
                failed.insert(key);
                continue;
            }
            parts[a] = {std::move(*joined)};
            depths[a] = depth;
            sets.root[b] = a;  // a, the smaller, names the joined part
            ++version[a];
            ++out.joined;
            changed = true;
        }
    }
    std::vector<index_t> keep;
    std::vector<PartRingList> kept;
    for (index_t i = 0; i < n_parts; ++i) {
        if (sets.find(i) == i) {
            keep.push_back(i);
            kept.push_back(std::move(parts[i]));
        }
    }
    const std::vector<double> areas = part_areas(FlatParts(kept).rings());
    std::vector<index_t> by_area(keep.size());
    std::iota(by_area.begin(), by_area.end(), 0);
    std::stable_sort(by_area.begin(), by_area.end(),
                     [&](index_t i, index_t j) { return areas[i] > areas[j]; });
    for (const index_t i : by_area) {
        out.parts.push_back(std::move(kept[i]));
        out.depths.push_back(depths[keep[i]]);
    }
    return out;
}

}  // namespace cd
