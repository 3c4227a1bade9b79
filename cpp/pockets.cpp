// Mutex pairs along a polygon's pockets: for each sample x of a pocket, the first point y
// further on such that the chain from x to y strays more than eps from the segment xy
// while that segment runs outside the polygon (src/convexdecomp/planar/pockets.py).
// Every step is the one the Python stage took through shapely (GEOS), in the same
// floating-point operations where a rounding can decide a pair.
#include "pockets.hpp"

#include <algorithm>
#include <cmath>

#include "depth.hpp"
#include "geometry.hpp"

namespace cd {

namespace {

// Whether the segment pq comes within `reach` of the polygon (shapely.dwithin).
bool near_polygon(const std::vector<XY>& ring, XY p, XY q, double reach) {
    if (in_ring(ring, p) || in_ring(ring, q)) return true;
    const double x0 = std::min(p.x, q.x) - reach, x1 = std::max(p.x, q.x) + reach;
    const double y0 = std::min(p.y, q.y) - reach, y1 = std::max(p.y, q.y) + reach;
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const XY a = ring[j], b = ring[i];
        if (std::max(a.x, b.x) < x0 || std::min(a.x, b.x) > x1 || std::max(a.y, b.y) < y0 ||
            std::min(a.y, b.y) > y1) {
            continue;
        }
        if (segments_meet(p, q, a, b)) return true;
        const double d = std::min(std::min(point_segment(p, a, b), point_segment(q, a, b)),
                                  std::min(point_segment(a, p, q), point_segment(b, p, q)));
        if (d <= reach) return true;
    }
    return false;
}

double wrap(double value, double length) {  // numpy's mod: the result has length's sign
    const double r = std::fmod(value, length);
    return r < 0 ? r + length : r;
}

// The pair end p on the boundary moved along it by `toward` * slide, then a hair into
// the polygon, to the left of the boundary's direction there.
XY inset(const LengthIndexedRing& boundary, XY p, double eps, double toward,
            const PocketSettings& s) {
    const double along = wrap(boundary.locate(p) + toward * s.slide * eps, boundary.length);
    const XY on = boundary.at(along);
    const double step = 1e-3 * eps;
    const XY ahead = boundary.at(wrap(along + step, boundary.length));
    const XY behind = boundary.at(wrap(along - step, boundary.length));
    double tx = ahead.x - behind.x, ty = ahead.y - behind.y;
    const double t = std::max(norm(tx, ty), 1e-300);
    tx /= t;
    ty /= t;
    return {on.x + s.inset * eps * -ty, on.y + s.inset * eps * tx};
}

// The first point on the edge chain[partner - 1] -> chain[partner] at which the chain
// from chain[start] strays more than eps from the segment (bisection).
XY exact_end(const std::vector<XY>& chain, index_t start, index_t partner, double eps,
                index_t bisections) {
    const XY x = chain[start], q0 = chain[partner - 1], q1 = chain[partner];
    double lo = 0.0, hi = 1.0;
    for (index_t step = 0; step < bisections; ++step) {
        const double mid = (lo + hi) / 2;
        const double yx = q0.x + mid * (q1.x - q0.x), yy = q0.y + mid * (q1.y - q0.y);
        const double ex = yx - x.x, ey = yy - x.y;
        double far = -INFINITY;
        for (index_t k = start + 1; k < partner; ++k) {
            far = std::max(far, std::fabs((chain[k].x - x.x) * ey - (chain[k].y - x.y) * ex));
        }
        if (far > eps * norm(ex, ey)) hi = mid;
        else lo = mid;
    }
    return {q0.x + hi * (q1.x - q0.x), q0.y + hi * (q1.y - q0.y)};
}

}  // namespace

PocketPairs pocket_pairs(const double* coords, index_t n, double eps, double factor,
                         const PocketSettings& s) {
    PocketPairs out;
    std::vector<XY> polygon(n);
    for (index_t i = 0; i < n; ++i) polygon[i] = {coords[2 * i], coords[2 * i + 1]};
    std::vector<double> closed(coords, coords + 2 * n);
    closed.push_back(coords[0]);
    closed.push_back(coords[1]);
    const index_t offsets[2] = {0, n + 1};
    std::vector<double> samples = segmentize_rings(closed.data(), offsets, 1, s.start_spacing * eps);
    samples.resize(samples.size() - 2);  // not closed
    const index_t m = static_cast<index_t>(samples.size() / 2);
    const std::vector<double> hull = convex_hull_ring(coords, n);
    if (m < 4 || hull.size() < 8) return out;
    const HullDepths depth = hull_depths(samples.data(), m, hull.data(),
                                         static_cast<index_t>(hull.size() / 2));
    index_t first = -1;
    for (index_t i = 0; i < m && first < 0; ++i) {
        if (depth.depth[i] <= 1e-9 * eps) first = i;
    }
    if (first < 0) return out;
    // Read the ring from a hull vertex, so that no pocket wraps around its end.
    std::vector<XY> ring(m + 1);
    std::vector<double> deep(m + 1);
    for (index_t i = 0; i <= m; ++i) {
        const index_t k = (first + i) % m;
        ring[i] = {samples[2 * k], samples[2 * k + 1]};
        deep[i] = depth.depth[k];
    }
    std::vector<index_t> hull_at;
    for (index_t i = 0; i <= m; ++i) {
        if (i == m || deep[i] <= 1e-9 * eps) hull_at.push_back(i);
    }
    const LengthIndexedRing boundary(polygon);
    const double bound = factor * eps;
    for (std::size_t h = 0; h + 1 < hull_at.size(); ++h) {
        const index_t lo = hull_at[h], hi = hull_at[h + 1];
        if (hi - lo < 3) continue;
        if (*std::max_element(deep.begin() + lo, deep.begin() + hi) <= eps) continue;
        const std::vector<XY> chain(ring.begin() + lo, ring.begin() + hi + 1);
        const ChainPairs pairs = chain_pairs(flat(chain).data(), static_cast<index_t>(chain.size()),
                                             bound * (1 + 1e-6), s.max_span);
        for (std::size_t k = 0; k < pairs.start.size(); ++k) {
            const XY a = chain[pairs.start[k]];
            const XY b = exact_end(chain, pairs.start[k], pairs.partner[k], bound, s.bisections);
            // The segment must run outside the polygon, not within a hair of it. Its ends
            // are boundary samples a rounding to either side, so they are pulled in first.
            const double length = std::max(norm(b.x - a.x, b.y - a.y), 1e-300);
            const double f = std::min(1e-3 * eps / length, 0.01);
            const double sx = (b.x - a.x) * f, sy = (b.y - a.y) * f;
            if (near_polygon(polygon, {a.x + sx, a.y + sy}, {b.x - sx, b.y - sy}, 1e-9 * eps)) {
                continue;
            }
            const XY ia = inset(boundary, a, eps, 1.0, s);
            const XY ib = inset(boundary, b, eps, -1.0, s);
            if (!strictly_in_ring(polygon, ia) || !strictly_in_ring(polygon, ib)) continue;
            const XY bottom = chain[pairs.deepest[k]];
            out.a.insert(out.a.end(), {ia.x, ia.y});
            out.b.insert(out.b.end(), {ib.x, ib.y});
            out.bottom.insert(out.bottom.end(), {bottom.x, bottom.y});
        }
    }
    return out;
}

DirectedPairs directed_pocket_pairs(const double* ring, index_t n, const double* directions,
                                    index_t n_dirs, double eps, double factor,
                                    const PocketSettings& settings) {
    DirectedPairs out;
    if (n_dirs <= 0) return out;  // no direction to give a pair (the binding refuses it)
    const PocketPairs pockets = pocket_pairs(ring, n, eps, factor, settings);
    for (std::size_t p = 0; p < pockets.a.size() / 2; ++p) {
        const double ax = pockets.a[2 * p], ay = pockets.a[2 * p + 1];
        const double bx = pockets.b[2 * p], by = pockets.b[2 * p + 1];
        const double nx = ay - by, ny = bx - ax;
        index_t best = 0;
        double best_along = -1.0;
        for (index_t k = 0; k < n_dirs; ++k) {
            const double along = std::fabs(nx * directions[2 * k] + ny * directions[2 * k + 1]);
            if (along > best_along) {
                best_along = along;
                best = k;
            }
        }
        const double dx = directions[2 * best], dy = directions[2 * best + 1];
        const double h[3] = {ax * dx + ay * dy, bx * dx + by * dy,
                             pockets.bottom[2 * p] * dx + pockets.bottom[2 * p + 1] * dy};
        const double lo = std::min({h[0], h[1], h[2]}), hi = std::max({h[0], h[1], h[2]});
        const double span = hi - lo;
        out.a.insert(out.a.end(), {ax, ay});
        out.b.insert(out.b.end(), {bx, by});
        out.window.insert(out.window.end(), {lo - span, hi + span});
        out.direction.push_back(best);
    }
    return out;
}

}  // namespace cd
