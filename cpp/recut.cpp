// A cut tried in a new place between the two parts it separates (recut.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "depth.hpp"
#include "geometry.hpp"
#include "recut.hpp"

namespace cd {

namespace {

// The polygon's rings (outer first), each open.
struct Rings {
    std::vector<std::vector<XY>> rings;

    Rings(const double* coords, const index_t* offsets, index_t n_rings) {
        for (index_t r = 0; r < n_rings; ++r) {
            std::vector<XY>& ring = rings.emplace_back();
            for (index_t i = offsets[r]; i + 1 < offsets[r + 1]; ++i) {
                ring.push_back({coords[2 * i], coords[2 * i + 1]});
            }
        }
    }

    template <typename Edge>
    void each_edge(Edge&& edge) const {
        for (const auto& ring : rings) {
            for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) edge(ring[j], ring[i]);
        }
    }

    double distance(XY p) const {  // to the nearest boundary point
        double best = std::numeric_limits<double>::infinity();
        each_edge([&](XY a, XY b) { best = std::min(best, point_segment(p, a, b)); });
        return best;
    }

    bool inside(XY p) const {  // in the outer ring and in no hole (or on the boundary)
        bool in = false;
        for (const auto& ring : rings) in ^= in_ring(ring, p);
        return in;
    }
};

// Whether every point of the chord a-b lies within tol of the polygon: between the
// places where it meets the boundary, each stretch is inside, or so short that its
// ends (on the boundary) are near all of it, or near the boundary at its middle.
bool covers(const Rings& rings, XY a, XY b, double tol) {
    std::vector<double> at{0.0, 1.0};
    const double dx = b.x - a.x, dy = b.y - a.y;
    rings.each_edge([&](XY p, XY q) {
        const double ex = q.x - p.x, ey = q.y - p.y;
        const double den = dx * ey - dy * ex;
        if (den == 0) {  // parallel: where its ends project on the chord
            for (const XY e : {p, q}) {
                const double t = ((e.x - a.x) * dx + (e.y - a.y) * dy) / (dx * dx + dy * dy);
                if (t > 0 && t < 1) at.push_back(t);
            }
            return;
        }
        const double t = ((p.x - a.x) * ey - (p.y - a.y) * ex) / den;
        const double s = ((p.x - a.x) * dy - (p.y - a.y) * dx) / den;
        if (t > 0 && t < 1 && s >= 0 && s <= 1) at.push_back(t);
    });
    std::sort(at.begin(), at.end());
    const double length = norm(dx, dy);
    for (std::size_t i = 0; i + 1 < at.size(); ++i) {
        const double span = (at[i + 1] - at[i]) * length;
        if (span <= 2 * tol) continue;
        const double m = (at[i] + at[i + 1]) / 2;
        const XY mid{a.x + m * dx, a.y + m * dy};
        if (!rings.inside(mid) && rings.distance(mid) > tol) return false;
    }
    return true;
}

}  // namespace

std::optional<TwoPieces> split_in_two(const double* coords, const index_t* offsets,
                                      index_t n_rings, const double* a, const double* b,
                                      double snap, double extend, double tol, double spacing,
                                      index_t exact_hull_vertices) {
    const XY pa{a[0], a[1]}, pb{b[0], b[1]};
    if (norm(pb.x - pa.x, pb.y - pa.y) <= tol) return std::nullopt;
    const Rings rings(coords, offsets, n_rings);
    if (!covers(rings, pa, pb, tol)) return std::nullopt;
    for (const double f : {0.25, 0.5, 0.75}) {  // not along the boundary
        if (rings.distance({pa.x + f * (pb.x - pa.x), pa.y + f * (pb.y - pa.y)}) < tol) {
            return std::nullopt;
        }
    }
    const double chord[4] = {a[0], a[1], b[0], b[1]};
    TwoPieces out{split_faces(coords, offsets, n_rings, chord, 1, snap, extend), {}};
    if (out.faces.face_start.size() != 3) return std::nullopt;
    const FaceDepths d = face_depths(out.faces.node_xy.data(), out.faces.ring_node.data(),
                                     out.faces.ring_start.data(), out.faces.face_start.data(), 2,
                                     spacing, exact_hull_vertices);
    out.depth = d.depth;
    return out;
}

}  // namespace cd
