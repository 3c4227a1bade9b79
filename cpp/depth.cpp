// Depth of boundary samples below the convex hull: for a point inside a convex polygon,
// the distance to its boundary is the smallest distance to its edge lines.
#include <cmath>
#include <limits>

#include "depth.hpp"

namespace cd {

HullDepths hull_depths(const double* points, index_t n_points, const double* ring,
                       index_t n_ring) {
    // ring: the hull's closed ring (n_ring points, the last equal to the first).
    const index_t k_edges = n_ring - 1;
    std::vector<double> ax(k_edges), ay(k_edges), nx(k_edges), ny(k_edges);
    for (index_t k = 0; k < k_edges; ++k) {
        const double ex = ring[2 * (k + 1)] - ring[2 * k];
        const double ey = ring[2 * (k + 1) + 1] - ring[2 * k + 1];
        const double norm = std::hypot(ex, ey);
        ax[k] = ring[2 * k];
        ay[k] = ring[2 * k + 1];
        nx[k] = norm > 0 ? ey / norm : 0.0;
        ny[k] = norm > 0 ? -ex / norm : 0.0;
    }
    HullDepths out;
    out.depth.resize(n_points);
    out.edge.resize(n_points);
    for (index_t p = 0; p < n_points; ++p) {
        const double x = points[2 * p], y = points[2 * p + 1];
        double best = std::numeric_limits<double>::infinity();
        index_t at = 0;
        for (index_t k = 0; k < k_edges; ++k) {
            const double d = std::fabs((x - ax[k]) * nx[k] + (y - ay[k]) * ny[k]);
            if (d < best) {  // the first of equals, as numpy's argmin
                best = d;
                at = k;
            }
        }
        out.depth[p] = best;
        out.edge[p] = at;
    }
    return out;
}

ChainPairs chain_pairs(const double* chain, index_t n, double eps, index_t max_span) {
    ChainPairs out;
    for (index_t s = 0; s + 2 < n; ++s) {
        const double sx = chain[2 * s], sy = chain[2 * s + 1];
        for (index_t t = s + 2; t < n && t - s <= max_span; ++t) {
            const double ex = chain[2 * t] - sx, ey = chain[2 * t + 1] - sy;
            const double length = std::hypot(ex, ey);
            if (length == 0) continue;
            // |cross| / length is the distance to the segment's line; compare unscaled.
            const double limit = eps * length;
            double far = limit;
            index_t at = -1;
            for (index_t k = s + 1; k < t; ++k) {
                const double c = std::fabs((chain[2 * k] - sx) * ey - (chain[2 * k + 1] - sy) * ex);
                if (c > far) {
                    far = c;
                    at = k;
                }
            }
            if (at >= 0) {
                out.start.push_back(s);
                out.partner.push_back(t);
                out.deepest.push_back(at);
                break;
            }
        }
    }
    return out;
}

}  // namespace cd
