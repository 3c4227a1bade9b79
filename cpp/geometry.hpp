// Points in the plane and the exact tests on them that the planar core's files share.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "predicates.hpp"

namespace cd {

struct XY {
    double x, y;
};

// +1 when c lies left of the directed line a -> b, -1 right, 0 on it (exact).
inline int orient(const XY& a, const XY& b, const XY& c) {
    return orient2d(a.x, a.y, b.x, b.y, c.x, c.y);
}

// Whether p lies in the box spanned by a and b (for a p on the line ab: on the segment).
inline bool in_box(const XY& a, const XY& b, const XY& p) {
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
           p.y <= std::max(a.y, b.y);
}

inline double norm(double x, double y) { return std::sqrt(x * x + y * y); }

// Points as the flat (n, 2) array of doubles the core's functions take.
inline std::vector<double> flat(const std::vector<XY>& points) {
    std::vector<double> out;
    out.reserve(2 * points.size());
    for (const XY& p : points) {
        out.push_back(p.x);
        out.push_back(p.y);
    }
    return out;
}

// Distance from p to the segment ab (GEOS's point-segment distance).
inline double point_segment(XY p, XY a, XY b) {
    const double ex = b.x - a.x, ey = b.y - a.y, ee = ex * ex + ey * ey;
    if (ee == 0) return norm(p.x - a.x, p.y - a.y);
    const double t = ((p.x - a.x) * ex + (p.y - a.y) * ey) / ee;
    if (t <= 0) return norm(p.x - a.x, p.y - a.y);
    if (t >= 1) return norm(p.x - b.x, p.y - b.y);
    return std::fabs(((a.y - p.y) * ex - (a.x - p.x) * ey) / ee) * std::sqrt(ee);
}

// Whether the closed segments pq and ab share a point (exact orientations).
inline bool segments_meet(XY p, XY q, XY a, XY b) {
    const int o1 = orient(p, q, a), o2 = orient(p, q, b);
    const int o3 = orient(a, b, p), o4 = orient(a, b, q);
    if (o1 * o2 < 0 && o3 * o4 < 0) return true;
    return (o1 == 0 && in_box(p, q, a)) || (o2 == 0 && in_box(p, q, b)) ||
           (o3 == 0 && in_box(a, b, p)) || (o4 == 0 && in_box(a, b, q));
}

// Whether p lies inside the ring (crossing number; a point on it counts as inside).
inline bool in_ring(const std::vector<XY>& ring, XY p) {
    bool inside = false;
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const XY a = ring[j], b = ring[i];
        if ((a.y > p.y) != (b.y > p.y)) {
            const int o = orient(a, b, p);
            if (o == 0) return true;
            if ((o > 0) == (b.y > a.y)) inside = !inside;
        } else if (a.y == p.y && b.y == p.y &&
                   std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x)) {
            return true;
        }
    }
    return inside;
}

// Strictly inside the ring (shapely.contains_xy): inside and on no edge.
inline bool strictly_in_ring(const std::vector<XY>& ring, XY p) {
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const XY a = ring[j], b = ring[i];
        if (in_box(a, b, p) && orient(a, b, p) == 0) return false;  // the cheap test first
    }
    return in_ring(ring, p);
}

// A ring as a closed line measured by length (GEOS's length-indexed line).
struct LengthIndexedRing {
    std::vector<XY> ring;       // closed: the first point again at the end
    std::vector<double> start;  // length at each vertex
    std::vector<double> span;   // length of the edge from each vertex
    double length = 0.0;

    explicit LengthIndexedRing(const std::vector<XY>& open) : ring(open) {
        ring.push_back(open.front());
        start.assign(ring.size(), 0.0);
        span.assign(ring.size(), 0.0);
        for (std::size_t i = 1; i < ring.size(); ++i) {
            span[i - 1] = norm(ring[i].x - ring[i - 1].x, ring[i].y - ring[i - 1].y);
            start[i] = start[i - 1] + span[i - 1];
        }
        length = start.back();
    }

    // The length along the ring to the point on it nearest p (the first nearest segment,
    // as GEOS's line_locate_point).
    double locate(XY p) const {
        double best = std::numeric_limits<double>::infinity(), at = 0.0;
        for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
            const XY a = ring[i], b = ring[i + 1];
            const double d = point_segment(p, a, b);
            if (d < best) {
                best = d;
                const double ex = b.x - a.x, ey = b.y - a.y, ee = ex * ex + ey * ey;
                double t = ee > 0 ? ((p.x - a.x) * ex + (p.y - a.y) * ey) / ee : 0.0;
                t = std::min(1.0, std::max(0.0, t));
                at = t <= 0 ? start[i] : start[i] + t * span[i];
            }
        }
        return at;
    }

    // The point at length `along` (0 <= along <= length).
    XY at(double along) const {
        std::size_t i = std::upper_bound(start.begin(), start.end(), along) - start.begin();
        i = std::min(std::max<std::size_t>(i, 1), ring.size() - 1);
        const XY a = ring[i - 1], b = ring[i];
        const double t = span[i - 1] > 0 ? (along - start[i - 1]) / span[i - 1] : 0.0;
        if (t <= 0) return a;
        if (t >= 1) return b;
        return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    }
};

}  // namespace cd
