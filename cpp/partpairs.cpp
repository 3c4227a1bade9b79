// The verification's pairs of one deep part (partpairs.hpp): the part's ring prepared
// for sweeping, its sweeps' mutex pairs and its pocket pairs, in one call per part. The
// steps are those of src/convexdecomp/planar/shape.py and rounds.shape_mutex_pairs, in
// the same floating-point operations, so that the pairs are the same bit for bit.
#include "partpairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "band.hpp"
#include "geometry.hpp"

namespace cd {

namespace {

// Size of a ring's bounding box (its larger side).
double box_size(const std::vector<XY>& ring) {
    double x0 = ring[0].x, x1 = ring[0].x, y0 = ring[0].y, y1 = ring[0].y;
    for (const XY& p : ring) {
        x0 = std::min(x0, p.x);
        x1 = std::max(x1, p.x);
        y0 = std::min(y0, p.y);
        y1 = std::max(y1, p.y);
    }
    return std::max(x1 - x0, y1 - y0);
}

bool same(const XY& a, const XY& b) { return a.x == b.x && a.y == b.y; }

double squared(const XY& a, const XY& b) {
    const double dx = a.x - b.x, dy = a.y - b.y;
    return dx * dx + dy * dy;
}

// A closed ring without the points within `tolerance` of the point kept before them,
// as GEOS's RepeatedPointRemover edits a linear ring (shapely.remove_repeated_points):
// a ring of four points or fewer is kept, one left shorter gets its end back, and the
// end is always the original one (replacing a kept point within tolerance of it).
std::vector<XY> without_repeats(const std::vector<XY>& closed, double tolerance) {
    if (closed.size() <= 4) return closed;
    const double limit = tolerance * tolerance;
    std::vector<XY> out;
    out.reserve(closed.size());
    for (const XY& p : closed) {
        if (!out.empty() && (same(p, out.back()) || squared(p, out.back()) <= limit)) continue;
        out.push_back(p);
    }
    const XY end = closed.back();
    if (out.size() < 4) out.push_back(end);
    if (!same(end, out.back())) {
        if (squared(end, out.back()) <= limit) out.pop_back();
        out.push_back(end);
    }
    return out;
}

// Twice the signed area of a closed ring (positive counter-clockwise).
double signed_area2(const std::vector<XY>& closed) {
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < closed.size(); ++i) {
        sum += closed[i].x * closed[i + 1].y - closed[i + 1].x * closed[i].y;
    }
    return sum;
}

// The open ring started at its lowest vertex (the leftmost of those, the first of equals).
std::vector<XY> from_lowest(const std::vector<XY>& open) {
    std::size_t first = 0;
    for (std::size_t i = 1; i < open.size(); ++i) {
        const XY& p = open[i];
        const XY& q = open[first];
        if (p.y < q.y || (p.y == q.y && p.x < q.x)) first = i;
    }
    std::vector<XY> out(open.size());
    for (std::size_t i = 0; i < open.size(); ++i) out[i] = open[(first + i) % open.size()];
    return out;
}

// Each copy of a point the ring passes more than once moved `step` out of the polygon
// along its own corner's bisector (shape._opened_pinches).
std::vector<XY> opened_pinches(const std::vector<XY>& ring, double step) {
    const std::size_t n = ring.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return ring[a].x < ring[b].x || (ring[a].x == ring[b].x && ring[a].y < ring[b].y);
    });
    std::vector<std::uint8_t> copy(n, 0);
    for (std::size_t k = 1; k < n; ++k) {
        if (same(ring[order[k]], ring[order[k - 1]])) copy[order[k]] = copy[order[k - 1]] = 1;
    }
    std::vector<XY> out = ring;
    for (std::size_t v = 0; v < n; ++v) {
        if (!copy[v]) continue;
        const XY prev = ring[(v + n - 1) % n], next = ring[(v + 1) % n], at = ring[v];
        double ix = at.x - prev.x, iy = at.y - prev.y, ox = next.x - at.x, oy = next.y - at.y;
        const double in_norm = norm(ix, iy), out_norm = norm(ox, oy);
        ix /= in_norm;
        iy /= in_norm;
        ox /= out_norm;
        oy /= out_norm;
        double wx = -iy + -oy, wy = ix + ox;
        const double w = norm(wx, wy);
        if (w > 1e-12) {  // a spike (the boundary turns back on itself): along its edge
            wx /= std::max(w, 1e-300);
            wy /= std::max(w, 1e-300);
        } else {
            wx = ox;
            wy = oy;
        }
        out[v] = {at.x - step * wx, at.y - step * wy};
    }
    return out;
}

// The sweep for a direction, turned as PlanarShape.sweep turns it where ties break it.
bool sweep_turned(const std::vector<double>& xy, const std::vector<index_t>& edges, double dx,
                  double dy, Sweep& out) {
    for (int attempt = 0; attempt < 5; ++attempt) {
        try {
            out = build_sweep(xy.data(), static_cast<index_t>(xy.size() / 2), edges.data(),
                              static_cast<index_t>(edges.size() / 2), dx, dy);
            return true;
        } catch (const SweepError&) {
            // The C library's atan2, cos and sin, as PlanarShape.sweep takes them (math).
            const double angle = std::atan2(dy, dx) + 1e-9 * (attempt + 1);
            dx = std::cos(angle);
            dy = std::sin(angle);
        }
    }
    return false;
}

void append(std::vector<double>& to, const std::vector<double>& from) {
    to.insert(to.end(), from.begin(), from.end());
}

}  // namespace

DirectedPairs part_pairs(const double* closed, index_t n, const double* directions,
                         index_t n_dirs, const PartPairSettings& settings,
                         const std::function<void()>& check) {
    if (n_dirs <= 0) return DirectedPairs{};
    std::vector<XY> ring(n);
    for (index_t i = 0; i < n; ++i) ring[i] = {closed[2 * i], closed[2 * i + 1]};
    const double size = box_size(ring);
    ring = without_repeats(ring, 1e-9 * size);
    if (signed_area2(ring) < 0) std::reverse(ring.begin(), ring.end());
    ring.pop_back();  // open
    // A sliver left with fewer than three corners or an edge of no length (GEOS keeps a
    // ring's first four points) has no pairs: such an edge has no bisector to open along.
    if (ring.size() < 3) return DirectedPairs{};
    for (std::size_t i = 0; i < ring.size(); ++i) {
        if (same(ring[i], ring[(i + 1) % ring.size()])) return DirectedPairs{};
    }
    ring = from_lowest(ring);
    double far = 0.0;
    for (const XY& p : ring) far = std::max(far, std::max(std::fabs(p.x), std::fabs(p.y)));
    const double ulp = std::nextafter(far, std::numeric_limits<double>::infinity()) - far;
    const std::vector<XY> swept = opened_pinches(ring, std::max(1e-9 * size, 16 * ulp));
    const std::size_t m = ring.size();
    const std::vector<double> xy = flat(swept);
    std::vector<index_t> edges(2 * m);
    for (std::size_t i = 0; i < m; ++i) {
        edges[2 * i] = static_cast<index_t>(i);
        edges[2 * i + 1] = static_cast<index_t>((i + 1) % m);
    }
    DirectedPairs out;
    Sweep sweep;
    for (index_t k = 0; k < n_dirs; ++k) {
        check();
        if (!sweep_turned(xy, edges, directions[2 * k], directions[2 * k + 1], sweep)) {
            return DirectedPairs{};  // as a SweepError out of the part's shape
        }
        const PointPairs p = sweep_mutex_pairs(sweep, settings.eps, settings.margin);
        append(out.a, p.a);
        append(out.b, p.b);
        append(out.window, p.window);
        out.direction.insert(out.direction.end(), p.a.size() / 2, k);
    }
    // The pocket pairs, from the ring as it is (not opened).
    const std::vector<double> open = flat(ring);
    const DirectedPairs pockets =
        directed_pocket_pairs(open.data(), static_cast<index_t>(m), directions, n_dirs,
                              settings.eps, settings.pocket_factor, settings.pocket);
    append(out.a, pockets.a);
    append(out.b, pockets.b);
    append(out.window, pockets.window);
    out.direction.insert(out.direction.end(), pockets.direction.begin(), pockets.direction.end());
    return out;
}

}  // namespace cd
