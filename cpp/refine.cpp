// Cut refinement (refine.hpp). Every step is the one planar/refine.py describes, in the
// order it gives: the same floating-point expressions as the numpy it replaced (a cut's
// place decides the parts).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry.hpp"
#include "nearest.hpp"
#include "parts.hpp"
#include "recut.hpp"
#include "refine.hpp"
#include "slide.hpp"

namespace cd {

namespace {

XY point_at(const std::vector<double>& flat_xy, index_t i) {
    return {flat_xy[2 * i], flat_xy[2 * i + 1]};
}

// The edges of a closed ring, (n - 1, 2, 2).
std::vector<double> ring_segments(const std::vector<double>& ring) {
    std::vector<double> out;
    const std::size_t n = ring.size() / 2;
    out.reserve(4 * (n - 1));
    for (std::size_t i = 0; i + 1 < n; ++i) {
        out.insert(out.end(), {ring[2 * i], ring[2 * i + 1], ring[2 * i + 2], ring[2 * i + 3]});
    }
    return out;
}

}  // namespace

Refined refine_cuts(std::vector<PartRingList> parts, std::vector<double> depths,
                    std::vector<double> segments, std::vector<double> lengths,
                    std::vector<double> directions, const RefineBoundary& boundary,
                    const RefineSettings& settings) {
    Refined out;
    const index_t k_cuts = static_cast<index_t>(lengths.size());
    if (k_cuts > 0) {
        const double tol = 1e-6 * settings.scale;
        std::vector<double> edge_segments(4 * boundary.n_edges);
        for (index_t e = 0; e < boundary.n_edges; ++e) {
            for (int end = 0; end < 2; ++end) {
                const index_t v = boundary.edges[2 * e + end];
                edge_segments[4 * e + 2 * end] = boundary.vertices[2 * v];
                edge_segments[4 * e + 2 * end + 1] = boundary.vertices[2 * v + 1];
            }
        }
        const std::vector<double> to_boundary = segment_distances(
            segments.data(), 2 * k_cuts, edge_segments.data(), boundary.n_edges);
        std::vector<bool> held(k_cuts);
        for (index_t k = 0; k < k_cuts; ++k) held[k] = cut_is_held(segments, k, tol);
        const NearestPoints tree(boundary.vertices, boundary.n_vertices);
        std::vector<XY> extreme_points;
        for (index_t i = 0; i < boundary.n_extremes; ++i) {
            const index_t v = boundary.extremes[i];
            extreme_points.push_back({boundary.vertices[2 * v], boundary.vertices[2 * v + 1]});
        }
        // k of the boundary at a point: its nearest vertex's, if that is within tol.
        auto end_concavity = [&](XY p) {
            double distance;
            index_t nearest;
            tree.query(&p.x, 1, &distance, &nearest);
            return distance <= tol ? boundary.concavity[nearest] : 0.0;
        };
        std::vector<index_t> order(k_cuts);
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](index_t i, index_t j) { return lengths[i] > lengths[j]; });
        std::vector<index_t> owner = cut_owners(parts, segments, 1e-6 * settings.scale);
        for (const index_t k : order) {
            const index_t a = owner[2 * k], b = owner[2 * k + 1];
            if (held[k] || a < 0 || b < 0 || a == b ||
                !(to_boundary[2 * k] < tol || to_boundary[2 * k + 1] < tol)) {
                continue;
            }
            const std::optional<std::vector<double>> joined = join_parts(parts[a], parts[b]);
            if (!joined) continue;
            // The union's ring as GEOS's union returns it (clockwise), which the pieces
            // are measured and noded on.
            std::vector<double> union_ring(joined->size());
            for (std::size_t i = 0, n = joined->size() / 2; i < n; ++i) {
                union_ring[2 * i] = (*joined)[2 * (n - 1 - i)];
                union_ring[2 * i + 1] = (*joined)[2 * (n - 1 - i) + 1];
            }
            const std::vector<double> union_edges = ring_segments(*joined);
            const index_t n_union_edges = static_cast<index_t>(union_edges.size() / 4);
            const XY p = point_at(segments, 2 * k), q = point_at(segments, 2 * k + 1);
            const double reach = std::max(settings.slide_fraction * lengths[k], settings.eps_abs);
            // Each end's options: where it is, then the extremes within reach of it
            // (nearer it than the other end) on the union's boundary.
            std::vector<XY> options[2];
            for (int end = 0; end < 2; ++end) {
                const XY here = end == 0 ? p : q, other = end == 0 ? q : p;
                options[end].push_back(here);
                if (!(to_boundary[2 * k + end] < tol)) continue;
                for (const XY& v : extreme_points) {
                    const double to_end = norm(v.x - here.x, v.y - here.y);
                    if (!(to_end <= reach && to_end < norm(v.x - other.x, v.y - other.y))) continue;
                    const double on = segment_distances(&v.x, 1, union_edges.data(),
                                                        n_union_edges)[0];
                    if (on < tol) options[end].push_back(v);
                }
            }
            // Every pair of options, the first end's slowest, priced by the minima cost.
            std::vector<XY> pairs_p, pairs_q;
            std::vector<double> scores;
            for (const XY& u : options[0]) {
                for (const XY& w : options[1]) {
                    pairs_p.push_back(u);
                    pairs_q.push_back(w);
                    const double mean = (end_concavity(u) + end_concavity(w)) / 2.0;
                    scores.push_back(norm(w.x - u.x, w.y - u.y) *
                                     (1.0 - settings.minima_strength * mean));
                }
            }
            const double now = scores[0];  // the cut as it is
            std::vector<index_t> by_score(scores.size());
            std::iota(by_score.begin(), by_score.end(), 0);
            std::stable_sort(by_score.begin(), by_score.end(),
                             [&](index_t i, index_t j) { return scores[i] < scores[j]; });
            const index_t ring_offsets[2] = {0, static_cast<index_t>(union_ring.size() / 2)};
            for (const index_t i : by_score) {
                if (scores[i] >= now * (1 - settings.gain)) break;
                const XY pa = pairs_p[i], pb = pairs_q[i];
                const std::optional<TwoPieces> split = split_in_two(
                    union_ring.data(), ring_offsets, 1, &pa.x, &pb.x,
                    settings.snap * settings.scale, settings.extend * settings.scale, tol,
                    settings.spacing, settings.exact_hull_vertices);
                if (!split) continue;
                ++out.tried;
                if (std::max(split->depth[0], split->depth[1]) > settings.limit) continue;
                std::vector<PartRingList> pieces = face_parts(split->faces);
                parts[a] = std::move(pieces[0]);
                parts[b] = std::move(pieces[1]);
                depths[a] = split->depth[0];
                depths[b] = split->depth[1];
                out.shift = std::max({out.shift, norm(pa.x - p.x, pa.y - p.y),
                                      norm(pb.x - q.x, pb.y - q.y)});
                place_cut(segments, lengths, directions, k, pa.x, pa.y, pb.x, pb.y);
                ++out.moved;
                owner = cut_owners(parts, segments, 1e-6 * settings.scale);
                break;
            }
        }
    }
    out.parts = std::move(parts);
    out.depths = std::move(depths);
    out.segments = std::move(segments);
    out.lengths = std::move(lengths);
    out.directions = std::move(directions);
    return out;
}

}  // namespace cd
