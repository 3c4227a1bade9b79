// Parts as rings: containment, area and distance (parts.hpp).
#include "parts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry.hpp"

namespace cd {

namespace {

struct Box {
    double x0, y0, x1, y1;
    bool holds(XY p) const { return x0 <= p.x && p.x <= x1 && y0 <= p.y && p.y <= y1; }
};

std::vector<XY> ring_points(const PartRings& parts, index_t r) {
    std::vector<XY> ring;
    for (index_t i = parts.ring_start[r]; i < parts.ring_start[r + 1]; ++i) {
        ring.push_back({parts.xy[2 * i], parts.xy[2 * i + 1]});
    }
    return ring;
}

// GEOS's Area::ofRingSigned: the shoelace with x taken from the first vertex's.
double ring_area(const PartRings& parts, index_t r) {
    const index_t first = parts.ring_start[r], n = parts.ring_start[r + 1] - first;
    if (n < 3) return 0.0;
    const double* p = parts.xy + 2 * first;
    const double x0 = p[0];
    double sum = 0.0;
    for (index_t i = 1; i < n - 1; ++i) {
        sum += (p[2 * i] - x0) * (p[2 * (i - 1) + 1] - p[2 * (i + 1) + 1]);
    }
    return sum / 2.0;
}

}  // namespace

std::vector<index_t> locate_in_parts(const PartRings& parts, const double* points,
                                     index_t n_points) {
    std::vector<std::vector<std::vector<XY>>> rings(parts.n_parts);
    std::vector<Box> boxes(parts.n_parts);
    for (index_t p = 0; p < parts.n_parts; ++p) {
        for (index_t r = parts.part_start[p]; r < parts.part_start[p + 1]; ++r) {
            rings[p].push_back(ring_points(parts, r));
        }
        Box b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
              -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
        // A part taken away (no rings) keeps the empty box: it holds nothing.
        if (!rings[p].empty()) {
            for (const XY& q : rings[p][0]) {
                b = {std::min(b.x0, q.x), std::min(b.y0, q.y), std::max(b.x1, q.x),
                     std::max(b.y1, q.y)};
            }
        }
        boxes[p] = b;
    }
    std::vector<index_t> out(n_points, -1);
    for (index_t i = 0; i < n_points; ++i) {
        const XY q{points[2 * i], points[2 * i + 1]};
        for (index_t p = 0; p < parts.n_parts && out[i] < 0; ++p) {
            if (!boxes[p].holds(q) || !strictly_in_ring(rings[p][0], q)) continue;
            // in a hole or on its boundary: not in the part's interior
            const bool in_hole = std::any_of(rings[p].begin() + 1, rings[p].end(),
                                             [&](const std::vector<XY>& h) { return in_ring(h, q); });
            if (!in_hole) out[i] = p;
        }
    }
    return out;
}

std::vector<double> part_areas(const PartRings& parts) {
    std::vector<double> out(parts.n_parts, 0.0);
    for (index_t p = 0; p < parts.n_parts; ++p) {
        for (index_t r = parts.part_start[p]; r < parts.part_start[p + 1]; ++r) {
            const double a = std::fabs(ring_area(parts, r));
            out[p] = r == parts.part_start[p] ? a : out[p] - a;
        }
    }
    return out;
}

std::vector<double> segment_distances(const double* points, index_t n_points,
                                      const double* segments, index_t n_segments) {
    std::vector<double> out(n_points, std::numeric_limits<double>::infinity());
    for (index_t i = 0; i < n_points; ++i) {
        const XY q{points[2 * i], points[2 * i + 1]};
        for (index_t k = 0; k < n_segments; ++k) {
            const double* s = segments + 4 * k;
            out[i] = std::min(out[i], point_segment(q, {s[0], s[1]}, {s[2], s[3]}));
        }
    }
    return out;
}

FlatParts::FlatParts(const std::vector<PartRingList>& parts) {
    for (const PartRingList& part : parts) {
        for (const std::vector<double>& ring : part) {
            xy.insert(xy.end(), ring.begin(), ring.end());
            ring_start.push_back(static_cast<index_t>(xy.size() / 2));
        }
        part_start.push_back(static_cast<index_t>(ring_start.size()) - 1);
    }
}

std::vector<index_t> cut_owners(const std::vector<PartRingList>& parts,
                                const std::vector<double>& segments, double offset) {
    // The midpoint plus and minus `offset` times the unit normal (a zero-length cut's
    // normal stays zero: both points are its midpoint).
    const index_t k_cuts = static_cast<index_t>(segments.size() / 4);
    std::vector<double> sides(4 * k_cuts);
    for (index_t k = 0; k < k_cuts; ++k) {
        const double* s = segments.data() + 4 * k;
        const double mx = (s[0] + s[2]) / 2.0, my = (s[1] + s[3]) / 2.0;
        double nx = -(s[3] - s[1]), ny = s[2] - s[0];
        const double n = std::max(norm(nx, ny), 1e-300);
        nx /= n;
        ny /= n;
        sides[4 * k] = mx + offset * nx;
        sides[4 * k + 1] = my + offset * ny;
        sides[4 * k + 2] = mx - offset * nx;
        sides[4 * k + 3] = my - offset * ny;
    }
    return locate_in_parts(FlatParts(parts).rings(), sides.data(), 2 * k_cuts);
}

bool cut_is_held(const std::vector<double>& segments, index_t k, double tol,
                 const std::vector<std::uint8_t>* counted) {
    const index_t n_ends = static_cast<index_t>(segments.size() / 2);
    const XY a{segments[4 * k], segments[4 * k + 1]}, b{segments[4 * k + 2], segments[4 * k + 3]};
    for (index_t e = 0; e < n_ends; ++e) {
        if (e / 2 == k || (counted && !(*counted)[e / 2])) continue;
        const XY p{segments[2 * e], segments[2 * e + 1]};
        if (!(point_segment(p, a, b) < tol)) continue;
        const double own = std::min(norm(p.x - a.x, p.y - a.y), norm(p.x - b.x, p.y - b.y));
        if (!(own < tol)) return true;
    }
    return false;
}

void place_cut(std::vector<double>& segments, std::vector<double>& lengths,
               std::vector<double>& directions, index_t k, double ax, double ay, double bx,
               double by) {
    double* s = segments.data() + 4 * k;
    s[0] = ax, s[1] = ay, s[2] = bx, s[3] = by;
    lengths[k] = norm(bx - ax, by - ay);
    const double length = std::max(lengths[k], 1e-300);
    directions[2 * k] = -((by - ay) / length);
    directions[2 * k + 1] = (bx - ax) / length;
}

std::vector<PartRingList> face_parts(const Faces& faces) {
    std::vector<PartRingList> out;
    for (std::size_t f = 0; f + 1 < faces.face_start.size(); ++f) {
        PartRingList& part = out.emplace_back();
        for (index_t r = faces.face_start[f]; r < faces.face_start[f + 1]; ++r) {
            std::vector<double>& ring = part.emplace_back();
            for (index_t i = faces.ring_start[r]; i < faces.ring_start[r + 1]; ++i) {
                const index_t node = faces.ring_node[i];
                ring.push_back(faces.node_xy[2 * node]);
                ring.push_back(faces.node_xy[2 * node + 1]);
            }
        }
    }
    return out;
}

}  // namespace cd
