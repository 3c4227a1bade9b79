// Depth of boundary samples below the convex hull: for a point inside a convex polygon,
// the distance to its boundary is the smallest distance to its edge lines.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "depth.hpp"
#include "predicates.hpp"

namespace cd {

namespace {

// The edge lines of a closed hull ring: a point's distance to line k, the same expression
// in every scan (the full one and the deepest sample's), so both give the same depths.
struct HullLines {
    std::vector<double> ax, ay, nx, ny;

    HullLines(const double* ring, index_t n_ring)
        : ax(n_ring - 1), ay(n_ring - 1), nx(n_ring - 1), ny(n_ring - 1) {
        for (index_t k = 0; k + 1 < n_ring; ++k) {
            const double ex = ring[2 * (k + 1)] - ring[2 * k];
            const double ey = ring[2 * (k + 1) + 1] - ring[2 * k + 1];
            const double norm = std::hypot(ex, ey);
            ax[k] = ring[2 * k];
            ay[k] = ring[2 * k + 1];
            nx[k] = norm > 0 ? ey / norm : 0.0;
            ny[k] = norm > 0 ? -ex / norm : 0.0;
        }
    }
    index_t size() const { return static_cast<index_t>(ax.size()); }
    double distance(index_t k, double x, double y) const {
        return std::fabs((x - ax[k]) * nx[k] + (y - ay[k]) * ny[k]);
    }
};

}  // namespace

HullDepths hull_depths(const double* points, index_t n_points, const double* ring,
                       index_t n_ring) {
    // ring: the hull's closed ring (n_ring points, the last equal to the first).
    const HullLines lines(ring, n_ring);
    const index_t k_edges = lines.size();
    HullDepths out;
    out.depth.resize(n_points);
    out.edge.resize(n_points);
    for (index_t p = 0; p < n_points; ++p) {
        const double x = points[2 * p], y = points[2 * p + 1];
        double best = std::numeric_limits<double>::infinity();
        index_t at = 0;
        for (index_t k = 0; k < k_edges; ++k) {
            const double d = lines.distance(k, x, y);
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

std::vector<double> convex_hull_ring(const double* points, index_t n) {
    std::vector<index_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    auto x = [&](index_t i) { return points[2 * i]; };
    auto y = [&](index_t i) { return points[2 * i + 1]; };
    std::sort(order.begin(), order.end(), [&](index_t a, index_t b) {
        return x(a) < x(b) || (x(a) == x(b) && y(a) < y(b));
    });
    order.erase(std::unique(order.begin(), order.end(), [&](index_t a, index_t b) {
        return x(a) == x(b) && y(a) == y(b);
    }), order.end());
    const index_t m = static_cast<index_t>(order.size());
    std::vector<index_t> chain(2 * m + 1);
    index_t k = 0;
    // Counter-clockwise: the lower chain left to right, then the upper right to left;
    // a point that does not turn left is dropped (collinear vertices too).
    for (index_t i = 0; i < m; ++i) {
        const index_t p = order[i];
        while (k >= 2 && orient2d(x(chain[k - 2]), y(chain[k - 2]), x(chain[k - 1]),
                                  y(chain[k - 1]), x(p), y(p)) <= 0) --k;
        chain[k++] = p;
    }
    for (index_t i = m - 2, lower = k + 1; i >= 0; --i) {
        const index_t p = order[i];
        while (k >= lower && orient2d(x(chain[k - 2]), y(chain[k - 2]), x(chain[k - 1]),
                                      y(chain[k - 1]), x(p), y(p)) <= 0) --k;
        chain[k++] = p;
    }
    if (k > 1) --k;  // the last is the first again
    chain.resize(k);
    // Clockwise from the lowest (then leftmost) vertex, closed.
    index_t start = 0;
    for (index_t i = 1; i < k; ++i) {
        const index_t a = chain[i], b = chain[start];
        if (y(a) < y(b) || (y(a) == y(b) && x(a) < x(b))) start = i;
    }
    std::vector<double> ring;
    ring.reserve(2 * (k + 1));
    for (index_t i = 0; i <= k; ++i) {
        const index_t p = chain[((start - i) % k + k) % k];
        ring.push_back(x(p));
        ring.push_back(y(p));
    }
    return ring;
}

std::vector<double> segmentize_rings(const double* coords, const index_t* offsets,
                                     index_t n_rings, double spacing) {
    std::vector<double> out;
    out.reserve(2 * offsets[n_rings]);
    for (index_t r = 0; r < n_rings; ++r) {
        for (index_t i = offsets[r]; i < offsets[r + 1]; ++i) {
            const double x0 = coords[2 * i], y0 = coords[2 * i + 1];
            if (i > offsets[r]) {
                const double px = coords[2 * (i - 1)], py = coords[2 * (i - 1) + 1];
                const double length = std::sqrt((x0 - px) * (x0 - px) + (y0 - py) * (y0 - py));
                if (length > spacing) {
                    const double pieces = std::ceil(length / spacing);
                    const double step = length / pieces;
                    for (index_t j = 1; j < static_cast<index_t>(pieces); ++j) {
                        const double f = (j * step) / length;
                        out.push_back(px + f * (x0 - px));
                        out.push_back(py + f * (y0 - py));
                    }
                }
            }
            out.push_back(x0);
            out.push_back(y0);
        }
    }
    return out;
}

namespace {

// Douglas-Peucker on a closed ring (first point == last), as GEOS simplifies a ring with
// preserve_topology off: the ring as one line from its first point to itself.
void douglas_peucker(const std::vector<double>& ring, index_t lo, index_t hi, double tol,
                     std::vector<std::uint8_t>& keep) {
    if (hi <= lo + 1) return;
    const double ax = ring[2 * lo], ay = ring[2 * lo + 1];
    const double bx = ring[2 * hi], by = ring[2 * hi + 1];
    const double ex = bx - ax, ey = by - ay, ee = ex * ex + ey * ey;
    double far = -1.0;
    index_t at = lo;
    for (index_t i = lo + 1; i < hi; ++i) {
        const double px = ring[2 * i] - ax, py = ring[2 * i + 1] - ay;
        double t = ee > 0 ? (px * ex + py * ey) / ee : 0.0;
        t = std::min(1.0, std::max(0.0, t));
        const double d = std::hypot(px - t * ex, py - t * ey);
        if (d > far) {
            far = d;
            at = i;
        }
    }
    if (far <= tol) return;
    keep[at] = 1;
    douglas_peucker(ring, lo, at, tol, keep);
    douglas_peucker(ring, at, hi, tol, keep);
}

}  // namespace

namespace {

// The hull a boundary is measured against: its outer ring's, or where that has more than
// `exact_hull_vertices` vertices, its Douglas-Peucker simplification by spacing / 4 (a
// convex polygon inside it), whose slack is then added to every depth. Nothing where the
// hull has no area.
struct MeasureHull {
    std::vector<double> ring;
    index_t n_ring;
    double slack;
};

std::optional<MeasureHull> measure_hull(const double* coords, const index_t* offsets,
                                        double spacing, index_t exact_hull_vertices) {
    std::vector<double> ring = convex_hull_ring(coords + 2 * offsets[0], offsets[1] - offsets[0]);
    index_t n_ring = static_cast<index_t>(ring.size() / 2);
    if (n_ring < 4) return std::nullopt;  // no area: nothing is below its hull
    double slack = 0.0;
    if (n_ring > exact_hull_vertices) {
        slack = spacing / 4;
        std::vector<std::uint8_t> keep(n_ring, 0);
        keep[0] = keep[n_ring - 1] = 1;
        douglas_peucker(ring, 0, n_ring - 1, slack, keep);
        std::vector<double> kept;
        for (index_t i = 0; i < n_ring; ++i) {
            if (keep[i]) {
                kept.push_back(ring[2 * i]);
                kept.push_back(ring[2 * i + 1]);
            }
        }
        ring = std::move(kept);
        n_ring = static_cast<index_t>(ring.size() / 2);
    }
    return MeasureHull{std::move(ring), n_ring, slack};
}

// Unit normal of hull edge k (pointing out of the hull's clockwise ring).
void edge_normal(const std::vector<double>& ring, index_t k, double* normal) {
    const double ex = ring[2 * (k + 1)] - ring[2 * k];
    const double ey = ring[2 * (k + 1) + 1] - ring[2 * k + 1];
    const double norm = std::sqrt(ex * ex + ey * ey);
    normal[0] = ey / norm;
    normal[1] = -ex / norm;
}

}  // namespace

BoundaryDepths boundary_depths(const double* coords, const index_t* offsets, index_t n_rings,
                               double spacing, index_t exact_hull_vertices) {
    BoundaryDepths out;
    const std::optional<MeasureHull> hull = measure_hull(coords, offsets, spacing,
                                                         exact_hull_vertices);
    if (!hull) return out;
    out.points = segmentize_rings(coords, offsets, n_rings, spacing);
    const index_t n_points = static_cast<index_t>(out.points.size() / 2);
    HullDepths d = hull_depths(out.points.data(), n_points, hull->ring.data(), hull->n_ring);
    out.depth = std::move(d.depth);
    out.edge = std::move(d.edge);
    out.normal.resize(2 * n_points);
    for (index_t p = 0; p < n_points; ++p) {
        out.depth[p] += hull->slack;
        edge_normal(hull->ring, out.edge[p], &out.normal[2 * p]);
    }
    return out;
}

std::optional<DeepestSample> deepest_sample(const double* coords, const index_t* offsets,
                                            index_t n_rings, double spacing,
                                            index_t exact_hull_vertices) {
    const std::optional<MeasureHull> hull = measure_hull(coords, offsets, spacing,
                                                         exact_hull_vertices);
    if (!hull) return std::nullopt;
    const std::vector<double> points = segmentize_rings(coords, offsets, n_rings, spacing);
    const index_t n_points = static_cast<index_t>(points.size() / 2);
    const HullLines lines(hull->ring.data(), hull->n_ring);
    const index_t k_edges = lines.size();
    const double slack = hull->slack;
    // Sample p's depth is fl(min_k d_k(p) + slack), and the answer the first sample of the
    // largest (boundary_depths' maximum). Rounding is monotone, so once one edge puts p at
    // or below the deepest sample before it, or below the depth of some sample, p is not
    // the answer, and the rest of its edges need not be looked at. A lower bound comes
    // first, from every 16th sample measured in full; a sample's scan starts at the edge
    // that settled the sample before it (neighbours are mostly near one edge). A sample
    // that survives was measured over every edge in order: its depth and its edge (the
    // first of equals) are the full scan's.
    auto full = [&](index_t p, index_t& at) {
        const double x = points[2 * p], y = points[2 * p + 1];
        double best = std::numeric_limits<double>::infinity();
        at = 0;
        for (index_t k = 0; k < k_edges; ++k) {
            const double d = lines.distance(k, x, y);
            if (d < best) {
                best = d;
                at = k;
            }
        }
        return best + slack;
    };
    double floor = -std::numeric_limits<double>::infinity();
    for (index_t p = 0; p < n_points; p += 16) {
        index_t at;
        floor = std::max(floor, full(p, at));
    }
    double deepest = -std::numeric_limits<double>::infinity();
    index_t deepest_at = -1, deepest_edge = 0, hint = 0;
    auto settled = [&](double depth) { return depth < floor || depth <= deepest; };
    for (index_t p = 0; p < n_points; ++p) {
        const double x = points[2 * p], y = points[2 * p + 1];
        if (settled(lines.distance(hint, x, y) + slack)) continue;
        double best = std::numeric_limits<double>::infinity();
        index_t at = 0;
        bool out = false;
        for (index_t k = 0; k < k_edges; ++k) {
            const double d = lines.distance(k, x, y);
            if (d < best) {
                best = d;
                at = k;
                if (settled(best + slack)) {
                    out = true;
                    break;
                }
            }
        }
        hint = at;
        if (out) continue;
        deepest = best + slack;
        deepest_at = p;
        deepest_edge = at;
    }
    DeepestSample found;
    found.depth = deepest;
    found.point[0] = points[2 * deepest_at];
    found.point[1] = points[2 * deepest_at + 1];
    edge_normal(hull->ring, deepest_edge, found.normal);
    return found;
}

ChainPairs chain_pairs(const double* chain, index_t n, double eps, index_t max_span) {
    ChainPairs out;
    for (index_t s = 0; s + 2 < n; ++s) {
        const double sx = chain[2 * s], sy = chain[2 * s + 1];
        for (index_t t = s + 2; t < n && t - s <= max_span; ++t) {
            const double ex = chain[2 * t] - sx, ey = chain[2 * t + 1] - sy;
            // |cross| / length is the distance to the segment's line; compare unscaled,
            // against eps * hypot (what decides). The square root of the squares is
            // within a few units in the last place of hypot, and much faster: the scan
            // keeps the farthest vertex (the first of equals) above a bound just below it,
            // and hypot itself settles only a near tie (for coordinates whose squares
            // neither underflow nor overflow, below 1e154).
            const double squares = ex * ex + ey * ey;
            if (squares == 0) continue;
            const double rough = eps * std::sqrt(squares);
            double far = rough * (1 - 1e-12);
            index_t at = -1;
            for (index_t k = s + 1; k < t; ++k) {
                const double c = std::fabs((chain[2 * k] - sx) * ey - (chain[2 * k + 1] - sy) * ex);
                if (c > far) {
                    far = c;
                    at = k;
                }
            }
            const bool strays =
                at >= 0 && (far > rough * (1 + 1e-12) || far > eps * std::hypot(ex, ey));
            if (strays) {
                out.start.push_back(s);
                out.partner.push_back(t);
                out.deepest.push_back(at);
                break;
            }
        }
    }
    return out;
}

FaceDepths face_depths(const double* xy, const index_t* ring_node, const index_t* ring_start,
                       const index_t* face_start, index_t n_faces, double spacing,
                       index_t exact_hull_vertices) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    FaceDepths out;
    out.depth.assign(n_faces, 0.0);
    out.point.assign(2 * n_faces, nan);
    out.normal.assign(2 * n_faces, nan);
    std::vector<double> coords;
    std::vector<index_t> offsets;
    for (index_t f = 0; f < n_faces; ++f) {
        coords.clear();
        offsets.assign(1, 0);
        for (index_t r = face_start[f]; r < face_start[f + 1]; ++r) {
            for (index_t i = ring_start[r]; i < ring_start[r + 1]; ++i) {
                coords.push_back(xy[2 * ring_node[i]]);
                coords.push_back(xy[2 * ring_node[i] + 1]);
            }
            offsets.push_back(static_cast<index_t>(coords.size() / 2));
        }
        const std::optional<DeepestSample> d =
            deepest_sample(coords.data(), offsets.data(), face_start[f + 1] - face_start[f],
                           spacing, exact_hull_vertices);
        if (!d) continue;
        out.depth[f] = d->depth;
        for (int i = 0; i < 2; ++i) {
            out.point[2 * f + i] = d->point[i];
            out.normal[2 * f + i] = d->normal[i];
        }
    }
    return out;
}

}  // namespace cd
